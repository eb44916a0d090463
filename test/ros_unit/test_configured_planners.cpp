// The planner nodes' cache of configured planners: one instance per name and configuration,
// refusals never kept, and a kept corridor generator answers as a fresh one (the front-end
// and back-end contract suites check the same for every registered planner).
#include <gtest/gtest.h>

#include "quadplan/backend/backend.h"
#include "quadplan/corridor/corridor_generator.h"
#include "quadplan/ros/configured_planners.h"

using namespace quadplan;

TEST(ConfiguredPlanners, KeepsOneInstancePerConfiguration) {
  ConfiguredPlanners<BackEnd> cache;
  auto a = cache.take(backEndRegistry(), "gcopter", "{}", "h1");
  ASSERT_TRUE(a.planner);
  EXPECT_EQ(a.error, "");
  EXPECT_EQ(a.params, a.planner->paramsYaml());
  const BackEnd* first = a.planner.get();
  cache.give("gcopter", "h1", std::move(a));

  auto b = cache.take(backEndRegistry(), "gcopter", "{}", "h1");
  EXPECT_EQ(b.planner.get(), first);  // the kept instance, not reconfigured
  // While it is out, a concurrent request gets its own instance.
  auto c = cache.take(backEndRegistry(), "gcopter", "{}", "h1");
  ASSERT_TRUE(c.planner);
  EXPECT_NE(c.planner.get(), first);
  cache.give("gcopter", "h1", std::move(b));

  // Another configuration: configured anew from its YAML.
  auto d = cache.take(backEndRegistry(), "gcopter", "{max_iterations: 17}", "h2");
  ASSERT_TRUE(d.planner);
  EXPECT_NE(d.planner.get(), first);
  EXPECT_NE(d.params.find("max_iterations: 17"), std::string::npos) << d.params;
}

TEST(ConfiguredPlanners, RefusalsAndUnknownNamesAreNotKept) {
  ConfiguredPlanners<BackEnd> cache;
  auto bad = cache.take(backEndRegistry(), "gcopter", "{no_such_parameter: 1}", "h");
  EXPECT_FALSE(bad.planner);
  EXPECT_NE(bad.error, "");
  cache.give("gcopter", "h", std::move(bad));
  auto again = cache.take(backEndRegistry(), "gcopter", "{no_such_parameter: 1}", "h");
  EXPECT_FALSE(again.planner);
  EXPECT_NE(again.error, "");  // refused again, not served from the cache

  auto unknown = cache.take(backEndRegistry(), "no_such_backend", "{}", "h");
  EXPECT_FALSE(unknown.planner);
  EXPECT_EQ(unknown.error, "");
}

TEST(ConfiguredPlanners, KeptCorridorGeneratorAnswersAsAFreshOne) {
  GridSpec s;
  s.origin = Vec3::Zero();
  s.size = Vec3(6, 4, 2);
  s.resolution = 0.1;
  VoxelGrid map = VoxelGrid::create(s).value;
  for (int j = 0; j < 25; ++j)
    for (int k = 0; k < 20; ++k) map.setOccupied(Vec3i(30, j, k));  // wall with a gap
  Path path, other;
  path.positions = {Vec3(1, 1, 1), Vec3(3, 3.2, 1), Vec3(5, 1, 1)};
  other.positions = {Vec3(4.5, 3.0, 1.2), Vec3(1.5, 2.9, 0.8)};
  auto fresh = corridorRegistry().create("ellipsoid");
  auto kept = corridorRegistry().create("ellipsoid");
  ASSERT_TRUE(fresh && kept);
  const auto first = kept->generate(other, map, StopCondition());
  ASSERT_TRUE(first.ok()) << first.message;
  const auto a = fresh->generate(path, map, StopCondition());
  const auto b = kept->generate(path, map, StopCondition());
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  ASSERT_EQ(a.value.size(), b.value.size());
  for (size_t i = 0; i < a.value.size(); ++i) {
    EXPECT_EQ(a.value.polytopes[i].A, b.value.polytopes[i].A) << i;
    EXPECT_EQ(a.value.polytopes[i].b, b.value.polytopes[i].b) << i;
  }
}
