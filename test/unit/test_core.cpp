#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/core/registry.h"
#include "quadplan/core/rng.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/core/types.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/ecs/ecs.h"

using namespace quadplan;

TEST(Rng, SameSeedSameSequence) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform01();
    EXPECT_EQ(x, b.uniform01());
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
  EXPECT_NE(a.next(), c.next());
  for (int i = 0; i < 1000; ++i) {
    const auto k = a.integer(-3, 3);
    EXPECT_GE(k, -3);
    EXPECT_LE(k, 3);
  }
}

TEST(StopCondition, DeadlineAndCancel) {
  StopCondition none;
  EXPECT_FALSE(none.shouldStop());
  EXPECT_TRUE(std::isinf(none.remaining()));
  StopCondition past = StopCondition::afterSeconds(-1.0);
  EXPECT_TRUE(past.expired());
  StopCondition s = StopCondition::afterSeconds(100.0);
  StopCondition copy = s;
  EXPECT_FALSE(s.shouldStop());
  copy.cancel();
  EXPECT_TRUE(s.cancelled());
}

TEST(Polytope, HalfspacesAreUnitNormals) {
  Polytope p = Polytope::fromBox({Vec3(0, 0, 0), Vec3(1, 2, 3)});
  EXPECT_TRUE(p.contains(Vec3(0.5, 1, 1)));
  EXPECT_FALSE(p.contains(Vec3(1.5, 1, 1)));
  EXPECT_TRUE(p.addHalfspace(Vec3(2, 0, 0), 1.0));  // x <= 0.5 after normalisation
  EXPECT_NEAR(p.A.row(p.numFaces() - 1).norm(), 1.0, 1e-15);
  EXPECT_NEAR(p.violation(Vec3(0.7, 1, 1)), 0.2, 1e-12);
  EXPECT_FALSE(p.addHalfspace(Vec3::Zero(), 1.0));
}

TEST(Trajectory, EvaluateAndJerkIntegral) {
  // One cubic piece x(t) = t^3 over 2 s: jerk = 6, integral of jerk^2 = 72.
  Trajectory::Coeffs c = Trajectory::Coeffs::Zero(3, 4);
  c(0, 3) = 1.0;
  Trajectory traj({2.0}, {c});
  EXPECT_NEAR(traj.evaluate(1.5).x(), 3.375, 1e-12);
  EXPECT_NEAR(traj.evaluate(1.5, 1).x(), 6.75, 1e-12);
  EXPECT_NEAR(traj.evaluate(1.5, 3).x(), 6.0, 1e-12);
  EXPECT_NEAR(traj.integralSquaredDerivative(3), 72.0, 1e-9);
  EXPECT_NEAR(traj.evaluate(10.0).x(), 8.0, 1e-12);  // clamped
}

namespace {
struct Dummy {
  virtual ~Dummy() = default;
  virtual int value() const = 0;
};
struct One : Dummy {
  int value() const override { return 1; }
};
}  // namespace

TEST(Registry, CreatesByNameAndListsSorted) {
  Registry<Dummy> r;
  r.add("zeta", [] { return std::make_unique<One>(); });
  r.add("alpha", [] { return std::make_unique<One>(); });
  EXPECT_EQ(r.names(), (std::vector<std::string>{"alpha", "zeta"}));
  EXPECT_EQ(r.create("alpha")->value(), 1);
  EXPECT_EQ(r.create("nope"), nullptr);
}

TEST(YamlParams, ReadsNestedRejectsUnknownKeys) {
  EcsParams p;
  std::string err;
  ASSERT_TRUE(readYaml(YAML::Load("{robot_radius: 0.3, grid: {resolution: 0.2, origin: [1, 2, 3]}}"),
                       &p, &err))
      << err;
  EXPECT_DOUBLE_EQ(p.robot_radius, 0.3);
  EXPECT_DOUBLE_EQ(p.grid.resolution, 0.2);
  EXPECT_EQ(p.grid.origin, Vec3(1, 2, 3));
  EXPECT_FALSE(readYaml(YAML::Load("{robot_radiuss: 0.3}"), &p, &err));
  EXPECT_NE(err.find("robot_radiuss"), std::string::npos);
  EXPECT_FALSE(readYaml(YAML::Load("{grid: {origin: [1, 2]}}"), &p, &err));
  EXPECT_FALSE(readYaml(YAML::Load("{robot_radius: abc}"), &p, &err));
  // Round trip through toYaml.
  EcsParams q;
  ASSERT_TRUE(readYaml(YAML::Load(toYaml(p)), &q, &err)) << err;
  EXPECT_EQ(q.grid.origin, p.grid.origin);
}
