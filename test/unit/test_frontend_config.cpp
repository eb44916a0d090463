// config/pipeline.yaml's planner sections mirror the parameter structs exactly.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "quadplan/core/yaml_params.h"
#include "quadplan/corridor/corridor_generator.h"
#include "quadplan/corridor/ellipsoid_decomposition.h"
#include "quadplan/frontend/astar.h"
#include "quadplan/frontend/rrt_star.h"
#include "quadplan/frontend/time_parametrization.h"

using namespace quadplan;

namespace {
const std::string kDir = std::string(QP_SOURCE_DIR) + "/config/";

// Loads a section, then checks that it lists every key of the struct (a complete mirror).
template <class P>
void expectMirror(const std::string& file, const std::string& section) {
  auto r = loadYamlFile<P>(kDir + file, section);
  ASSERT_TRUE(r.ok()) << r.message;
  const YAML::Node node = YAML::LoadFile(kDir + file)[section];
  for (const ParamInfo& info : describeParams(P()))
    EXPECT_TRUE(node[info.name]) << file << ": section " << section << " lacks " << info.name;
  // The file's values are the struct defaults.
  EXPECT_EQ(toYaml(r.value), toYaml(P())) << file << ": " << section;
}
}  // namespace

TEST(FrontEndConfig, FilesMirrorTheStructs) {
  expectMirror<GridSearchParams>("pipeline.yaml", "astar");
  expectMirror<GridSearchParams>("pipeline.yaml", "jps");
  expectMirror<RrtStarParams>("pipeline.yaml", "rrt_star");
  expectMirror<TimeParamParams>("pipeline.yaml", "time_parametrization");
  expectMirror<EllipsoidDecompositionParams>("pipeline.yaml", "ellipsoid");
}

TEST(FrontEndConfig, SectionsConfigureTheRegisteredObjects) {
  const YAML::Node fe = YAML::LoadFile(kDir + "pipeline.yaml");
  for (const char* name : {"astar", "jps", "rrt_star"}) {
    auto p = frontEndRegistry().create(name);
    ASSERT_TRUE(p) << name;
    YAML::Emitter out;
    out << fe[name];
    EXPECT_EQ(p->configure(out.c_str()), "") << name;
  }
  const YAML::Node co = YAML::LoadFile(kDir + "pipeline.yaml");
  auto g = corridorRegistry().create("ellipsoid");
  ASSERT_TRUE(g);
  YAML::Emitter out;
  out << co["ellipsoid"];
  EXPECT_EQ(g->configure(out.c_str()), "");
}

TEST(FrontEndConfig, RangesAreValidatedAndReadBack) {
  // The range stated in visit() is what validate() enforces (checkRanges), with a message
  // naming the key and the range.
  RrtStarParams p;
  p.time_budget = -1.0;
  EXPECT_NE(p.validate().find("time_budget must be (0, 3600]"), std::string::npos)
      << p.validate();
  p.time_budget = 0.2;
  p.max_iterations = 20000000;  // above the 1e7 bound on iterations
  EXPECT_NE(p.validate().find("max_iterations"), std::string::npos);
  for (const ParamInfo& i : describeParams(RrtStarParams()))
    if (i.name == "goal_bias") {
      EXPECT_TRUE(i.range.bounded);
      EXPECT_EQ(i.range.min, 0.0);
      EXPECT_EQ(i.range.max, 1.0);
      EXPECT_EQ(i.type, "number");
    }
  // What a planner runs with is read back after configure().
  auto rrt = frontEndRegistry().create("rrt_star");
  ASSERT_EQ(rrt->configure("time_budget: 0.7\nrange: 1.5"), "");
  const YAML::Node back = YAML::Load(rrt->paramsYaml());
  EXPECT_EQ(back["time_budget"].as<double>(), 0.7);
  EXPECT_EQ(back["range"].as<double>(), 1.5);
  EXPECT_EQ(back["goal_bias"].as<double>(), 0.05);
  EXPECT_NE(rrt->configure("time_budget: -1"), "");
  EXPECT_EQ(YAML::Load(rrt->paramsYaml())["time_budget"].as<double>(), 0.7);  // unchanged
}
