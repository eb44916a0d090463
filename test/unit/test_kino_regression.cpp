// Regression: every kinodynamic front-end (and rrt_star) succeeds with its DEFAULT parameters
// on a small generated maze and a small generated obstacle map (the product's generators and
// planning map), deterministically: no deadline, only the planners' own iteration caps (the
// sampling planners get max_iterations, everything else stays default). The returned path is
// checked independently (kino_test::expectFeasible; SST's end is not at rest).
#include <gtest/gtest.h>

#include "kino_test_util.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/frontend/frontend.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;

namespace {

// bench_kinodynamic's obstacle map `index` (its seed and default generator) and its planning
// map under cfg: the maps the regression tests below failed on.
struct BenchObstacleMap {
  uint64_t seed = 0;
  GeneratedMap gen;
  PlanningMap planning;
};
BenchObstacleMap benchObstacleMap(int index, const PipelineConfig& cfg) {
  BenchObstacleMap b;
  b.seed = 7919ull * static_cast<uint64_t>(index) + 1;
  MapGenParams mp;
  auto gm = generateMap("obstacles", b.seed, mp, nullptr, productMapGenHooks(mp));
  EXPECT_TRUE(gm.ok()) << gm.message;
  if (!gm.ok()) return b;
  b.gen = gm.value;
  auto pm = buildPlanningMap(b.gen.points, cfg.pipeline, cfg.vehicle.radius);
  EXPECT_TRUE(pm.ok()) << pm.message;
  if (pm.ok()) b.planning = pm.value;
  return b;
}


// 8 x 4 x 2 m maze of 2 m cells (4 x 2) and an 8 x 4 x 3 m obstacle map, paper voxels.
GeneratedMap smallMap(const std::string& type, uint64_t seed) {
  MapGenParams mp;
  mp.box.origin = Vec3(0, 0, 0);
  mp.box.size = type == "maze" ? Vec3(8, 4, 2) : Vec3(8, 4, 3);
  mp.maze.cells_x = 4;
  mp.maze.cells_y = 2;
  mp.maze.p = 0.0;  // a perfect maze: one corridor system, dead ends included
  mp.maze.start = Vec3(1, 1, 1);
  mp.maze.goal = Vec3(7, 3, 1);
  mp.start_goal.z = {0.5, 2.5};
  mp.start_goal.min_separation_ratio = 0.6;
  mp.obstacles.total_occupancy = {0.08, 0.08};
  auto m = generateMap(type, seed, mp, nullptr, productMapGenHooks(mp));
  EXPECT_TRUE(m.ok()) << m.message;
  return m.value;
}

class KinoRegression : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(KinoRegression, DefaultParametersSucceed) {
  const auto& [name, type] = GetParam();
  // Fixed map seeds on which all four planners succeeded when this test was written (a
  // regression guard, not a success rate: bench_kinodynamic measures that).
  const GeneratedMap gm = smallMap(type, type == "maze" ? 3 : 4);
  ASSERT_FALSE(gm.points.empty());
  PipelineConfig cfg;
  auto pm = buildPlanningMap(gm.points, cfg.pipeline, cfg.vehicle.radius);
  ASSERT_TRUE(pm.ok()) << pm.message;
  const Problem p = frontEndProblem(pm.value, gm.start, gm.goal, 11, cfg);
  auto plan = [&]() {
    auto fe = frontEndRegistry().create(name);
    // Iteration caps instead of the time budget (reproducible); defaults otherwise.
    std::string yaml;
    if (name == "sst") yaml = "{max_iterations: 30000, time_budget: 60}";
    if (name == "rrt_star") yaml = "{max_iterations: 8000, time_budget: 60}";
    EXPECT_EQ(fe->configure(yaml), "");
    return fe->plan(p, StopCondition());
  };
  auto r = plan();
  ASSERT_TRUE(r.ok()) << name << " on " << type << ": " << r.message;
  if (name == "sst" || name == "rrt_star") {
    ASSERT_TRUE(r.value.timed() || name == "rrt_star");
    EXPECT_LE((r.value.positions.back() - p.goal.pos).norm(), p.goal_tolerance + 1e-9);
    EXPECT_EQ(firstCollidingSegmentDense(r.value, *p.map, p.map->resolution() / 10), -1);
  } else {
    kino_test::expectFeasible(p, r.value);
  }
  auto again = plan();
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value.positions, r.value.positions) << "deterministic";
}

INSTANTIATE_TEST_SUITE_P(Planners, KinoRegression,
                         ::testing::Combine(::testing::Values("mpl", "sst", "dispersion",
                                                              "rrt_star"),
                                            ::testing::Values("maze", "obstacles")),
                         [](const auto& info) {
                           return std::get<0>(info.param) + "_" + std::get<1>(info.param);
                         });

// Issue #12, rrt_star on obstacle maps: on every generated obstacle map where RRT* timed out
// (7 of 50), every route start -> goal passes free voxels next to an occupied one, i.e. a
// passage one or two voxels (0.1-0.2 m) wide on the inflated map, often the one-voxel layer
// under the box ceiling (bench_kinodynamic --diagnose); JPS's path through it passes the exact
// segment check, so it is no corner-cutting artefact. Uniform free-space samples almost never
// land in such a passage. The same situation in miniature: a wall whose only opening is a
// one-voxel tunnel. Same iteration cap, uniform sampling fails, the default (most of the samples
// near the exact voxel route) passes, collision-free at resolution / 10.
std::shared_ptr<VoxelGrid> tunnelMap() {
  auto m = kino_test::emptyMap(Vec3(6, 3, 2));
  for (int i = 29; i < 32; ++i)
    for (int j = 0; j < m->dims().y(); ++j)
      for (int k = 0; k < m->dims().z(); ++k)
        if (j != 7 || k != 12) m->setOccupied(Vec3i(i, j, k));
  return m;
}

TEST(KinoRegressionNarrow, RrtStarPassesAOneVoxelTunnel) {
  Problem p;
  p.map = tunnelMap();
  p.start.pos = Vec3(1.0, 2.0, 0.6);
  p.goal.pos = Vec3(5.0, 2.2, 1.5);
  p.goal_tolerance = 0.5;
  p.seed = 5;
  auto plan = [&](const std::string& yaml) { return kino_test::planWith("rrt_star", p, yaml); };
  const std::string cap = "max_iterations: 3000, time_budget: 60";
  const auto uniform = plan("{" + cap + ", guide_bias: 0}");
  EXPECT_FALSE(uniform.ok()) << "the tunnel should be hard for uniform sampling";
  const auto guided = plan("{" + cap + "}");
  ASSERT_TRUE(guided.ok()) << guided.message;
  EXPECT_LE((guided.value.positions.back() - p.goal.pos).norm(), p.goal_tolerance + 1e-9);
  EXPECT_EQ(firstCollidingSegmentDense(guided.value, *p.map, p.map->resolution() / 10), -1);
  // The path goes through the tunnel (the wall has no other opening).
  bool through = false;
  for (size_t k = 0; k + 1 < guided.value.size(); ++k) {
    const Vec3 a = guided.value.positions[k], b = guided.value.positions[k + 1];
    if ((a.x() - 3.05) * (b.x() - 3.05) <= 0) {
      const Vec3 c = a + (3.05 - a.x()) / (b.x() - a.x()) * (b - a);
      through = through || (c.y() >= 0.7 && c.y() <= 0.8 && c.z() >= 1.2 && c.z() <= 1.3);
    }
  }
  EXPECT_TRUE(through);
}

// mpl's route bound: a wall whose free voxels touch across it only along edges (a checkerboard
// of two layers), closed for every exact segment check, open for the coarse guide (a cell is
// free if any of its voxels is). With the exact voxel route the start is known to be cut off
// before any expansion; with the coarse guide alone the lattice is searched until the limit.
TEST(KinoRegressionNarrow, MplRouteBoundDropsCutOffStarts) {
  auto m = kino_test::emptyMap(Vec3(6, 3, 2));
  for (int j = 0; j < m->dims().y(); ++j)
    for (int k = 0; k < m->dims().z(); ++k) {
      m->setOccupied(Vec3i(29, j, k), j % 2 == 1);
      m->setOccupied(Vec3i(30, j, k), j % 2 == 0);
    }
  Problem p;
  p.map = m;
  p.start.pos = Vec3(1.0, 1.5, 1.0);
  p.goal.pos = Vec3(5.0, 1.5, 1.0);
  p.goal_tolerance = 0.5;
  auto plan = [&](const std::string& yaml) { return kino_test::planWith("mpl", p, yaml); };
  const auto route = plan("{}");  // the default
  ASSERT_FALSE(route.ok());
  EXPECT_EQ(route.status, Status::kNoSolution);
  EXPECT_EQ(route.stats.at("expansions"), 0.0) << route.message;
  const auto coarse = plan("{route_heuristic: false, max_expansions: 300}");
  ASSERT_FALSE(coarse.ok());
  EXPECT_GT(coarse.stats.at("expansions"), 0.0) << coarse.message;
}

// The exact voxel route is one pass over the map: at 5 cm voxels (8x the voxels) it took the
// whole 0.2 s budget, and RRT* and MPL timed out before sampling or expanding anything. Under a
// deadline the route gets route_budget_share of the remaining time; past it the planners go on
// without it (uniform sampling; no route bound) instead of failing.
TEST(KinoRegressionNarrow, RouteSearchPastItsBudgetShareIsSkippedNotFatal) {
  Problem p;
  p.map = tunnelMap();
  p.start.pos = Vec3(1.0, 2.0, 0.6);
  p.goal.pos = Vec3(5.0, 2.2, 1.5);
  p.goal_tolerance = 0.5;
  p.seed = 5;
  const StopCondition deadline = StopCondition::afterSeconds(600.0);
  auto plan = [&](const std::string& name, const std::string& yaml) {
    return kino_test::planWith(name, p, yaml, deadline);
  };
  const std::string cap = "max_iterations: 3000, time_budget: 600";
  const auto shared = plan("rrt_star", "{" + cap + "}");
  ASSERT_TRUE(shared.ok()) << shared.message;
  EXPECT_GT(shared.stats.at("guide_route_voxels"), 0.0);
  // Share 0: the route search stops at once; RRT* samples uniformly (and, as uniform sampling,
  // misses the tunnel within the cap) rather than timing out before its first sample.
  const auto skipped = plan("rrt_star", "{" + cap + ", route_budget_share: 0}");
  EXPECT_EQ(skipped.stats.at("guide_route_voxels"), 0.0);
  EXPECT_GT(skipped.stats.at("samples"), 0.0) << skipped.message;
  EXPECT_NE(skipped.status, Status::kTimeout) << skipped.message;
  // MPL without its route bound still searches (and finds the tunnel here).
  const auto mpl = plan("mpl", "{route_budget_share: 0, max_expansions: 2000}");
  EXPECT_GT(mpl.stats.at("expansions"), 0.0) << mpl.message;
  EXPECT_NE(mpl.status, Status::kTimeout) << mpl.message;
}

// sst on obstacle maps (issue #12): timeouts with 60-1500 tree vertices after 8-30 k
// iterations, since random accelerations held 0.1-1.5 s almost never stay in the 0.1-0.3 m
// free shells the routes pass (often the one-voxel slab under the box top). In miniature: a
// block filling the box up to one voxel below the top, so the only way over it is a 2 m long
// one-voxel slab. Same iteration cap: random controls only (steer_prob 0) fail, the default
// (steering controls along the exact voxel route) passes; the path is an exact double
// integrator within the limits and collision-free at resolution / 10.
// A 6 x 3 x 2 m box whose middle third (x in [2, 4)) is filled up to one voxel below the top.
std::shared_ptr<VoxelGrid> slabMap() {
  auto m = kino_test::emptyMap(Vec3(6, 3, 2));
  for (int i = 20; i < 40; ++i)
    for (int j = 0; j < m->dims().y(); ++j)
      for (int k = 0; k + 1 < m->dims().z(); ++k) m->setOccupied(Vec3i(i, j, k));
  return m;
}

TEST(KinoRegressionNarrow, SstSteersThroughAOneVoxelSlab) {
  auto m = slabMap();
  Problem p;
  p.map = m;
  p.start.pos = Vec3(1.0, 1.5, 1.0);
  p.goal.pos = Vec3(5.0, 1.5, 1.0);
  p.goal_tolerance = 0.5;
  p.seed = 3;
  auto plan = [&](const std::string& yaml) { return kino_test::planWith("sst", p, yaml); };
  const std::string cap = "max_iterations: 20000, time_budget: 60";
  const auto random_only = plan("{" + cap + ", steer_prob: 0}");
  EXPECT_FALSE(random_only.ok()) << "the slab should be out of reach of random controls";
  const auto steered = plan("{" + cap + "}");
  ASSERT_TRUE(steered.ok()) << steered.message;
  EXPECT_GT(steered.stats.at("steer_controls"), 0.0);
  const Path& path = steered.value;
  EXPECT_EQ(path.positions.front(), p.start.pos);
  EXPECT_LE((path.positions.back() - p.goal.pos).norm(), p.goal_tolerance + 1e-9);
  bool over = false;
  for (size_t k = 0; k < path.size(); ++k) {
    EXPECT_LE(path.velocities[k].norm(), p.limits.v_max + 1e-9) << k;
    EXPECT_LE(path.accelerations[k].norm(), p.limits.a_max + 1e-9) << k;
    over = over || (path.positions[k].x() > 2.5 && path.positions[k].x() < 3.5);
    if (k == 0) continue;
    // Constant acceleration between knots: exact closed form.
    const double dt = path.times[k] - path.times[k - 1];
    const Vec3 a = path.accelerations[k - 1];
    EXPECT_LT((path.positions[k - 1] + path.velocities[k - 1] * dt + 0.5 * dt * dt * a -
               path.positions[k]).norm(), 1e-9) << k;
    EXPECT_LT((path.velocities[k - 1] + a * dt - path.velocities[k]).norm(), 1e-9) << k;
  }
  EXPECT_TRUE(over);
  EXPECT_EQ(firstCollidingSegmentDense(path, *p.map, p.map->resolution() / 10), -1);
}

// dispersion on obstacle maps (issue #12): "graph exhausted" after 1-30 expansions, the 1 m
// tiled graph's vertex copies almost never lying in the 0.1-0.3 m free shells the routes pass.
// On the slab map the graph alone is exhausted (route_hops 0); the default falls back to route
// nodes and passes through the slab, ending at rest, feasible and collision-free.
TEST(KinoRegressionNarrow, DispersionRouteNodesPassAOneVoxelSlab) {
  Problem p;
  p.map = slabMap();
  p.start.pos = Vec3(1.0, 1.5, 1.0);
  p.goal.pos = Vec3(5.0, 1.5, 1.0);
  p.goal_tolerance = 0.5;
  auto plan = [&](const std::string& yaml) { return kino_test::planWith("dispersion", p, yaml); };
  const auto graph_only = plan("{route_hops: 0}");
  ASSERT_FALSE(graph_only.ok());
  EXPECT_EQ(graph_only.status, Status::kNoSolution) << graph_only.message;
  const auto routed = plan("{}");
  ASSERT_TRUE(routed.ok()) << routed.message;
  EXPECT_EQ(routed.stats.at("route_fallback"), 1.0);
  EXPECT_GT(routed.stats.at("route_connections"), 0.0);
  kino_test::expectFeasible(p, routed.value);
  bool over = false;
  for (const Vec3& q : routed.value.positions) over = over || (q.x() > 2.5 && q.x() < 3.5);
  EXPECT_TRUE(over);
}

}  // namespace

namespace {

// mpl on obstacle maps (issue #12): time-outs of both lattices (1 s, then 0.5 s primitives)
// with 1-9 k expansions in the 0.1-0.3 m free shells the routes pass: a lattice spaced by its
// primitives' displacements rarely threads a passage one or two voxels wide. The bench's
// obstacle map 1 (its seed, default generator and pipeline, no deadline): the lattices alone
// (route_hops 0) exhaust 8000 expansions each; the default goes on to the route stage after
// 3000 + 1000 and reaches the goal at rest, feasible and collision-free at resolution / 10.
TEST(KinoRegressionNarrow, MplRouteStageReachesTheGoalThroughObstacleMapShells) {
  PipelineConfig cfg;
  const BenchObstacleMap b = benchObstacleMap(1, cfg);
  ASSERT_TRUE(b.planning.inflated);
  const Problem p = frontEndProblem(b.planning, b.gen.start, b.gen.goal, 0, cfg);
  auto plan = [&](const std::string& yaml) { return kino_test::planWith("mpl", p, yaml); };
  const auto lattice_only = plan("{route_hops: 0, max_expansions: 8000, primary_expansions: 0}");
  ASSERT_FALSE(lattice_only.ok());
  EXPECT_EQ(lattice_only.status, Status::kNoSolution) << lattice_only.message;
  const auto routed = plan("{}");
  ASSERT_TRUE(routed.ok()) << routed.message;
  EXPECT_EQ(routed.stats.at("route_stage"), 1.0);
  EXPECT_GT(routed.stats.at("route_moves"), 0.0);
  kino_test::expectFeasible(p, routed.value);
}

// The route stage from a moving start (jerk inputs: p, v, a continuous): it first comes to
// rest, then follows the route; the start state is honoured and the path stays feasible.
TEST(KinoRegressionNarrow, MplRouteStageFromAMovingStartWithJerkInputs) {
  Problem p;
  p.map = slabMap();
  p.start.pos = Vec3(1.0, 1.5, 1.0);
  p.start.vel = Vec3(0.5, 0.2, 0.0);
  p.start.acc = Vec3(0.0, 0.3, 0.0);
  p.goal.pos = Vec3(5.0, 1.5, 1.0);
  p.goal_tolerance = 0.5;
  const auto r = kino_test::planWith("mpl", p, "{control: jerk, fallback_expansions: 1, primary_expansions: 1}");
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.stats.at("route_stage"), 1.0);
  EXPECT_LT((r.value.velocities.front() - p.start.vel).norm(), 1e-9);
  EXPECT_LT((r.value.accelerations.front() - p.start.acc).norm(), 1e-9);
  EXPECT_GT(r.stats.at("route_moves"), 0.0);
  kino_test::expectFeasible(p, r.value);
  bool over = false;
  for (const Vec3& q : r.value.positions) over = over || (q.x() > 2.5 && q.x() < 3.5 && q.z() >= 1.9);
  EXPECT_TRUE(over) << "over the block through the one-voxel slab";
}

}  // namespace

namespace {

// rrt_star on obstacle maps (issue #12, second pass): with half of the samples near the exact
// voxel route, RRT* still timed out on 2 of 50 maps (4 of 200 runs on 100 maps), each time at a
// passage one or two voxels wide within 2 m of the goal. A tree crosses such a passage about one
// voxel per sample that lands just ahead of its frontier there, and samples spread evenly over a
// 250-300 voxel route put only a few percent there. guide_narrow_weight weighs route voxels by
// their blocked neighbours. The bench's obstacle map 33 (its seed, default generator and
// pipeline), 3000 iterations: evenly along the route fails, the default passes, collision-free
// at resolution / 10.
TEST(KinoRegressionNarrow, RrtStarRouteSamplesFavourPassages) {
  PipelineConfig cfg;
  cfg.pipeline.frontend_timeout = 600;  // the iteration cap ends the runs
  cfg.pipeline.goal_margin = 0.0;       // the full 1 m region of the runs that showed it
  const BenchObstacleMap b = benchObstacleMap(33, cfg);
  ASSERT_TRUE(b.planning.inflated);
  const GeneratedMap& gm = b.gen;
  auto plan = [&](const std::string& yaml) {
    auto fe = frontEndRegistry().create("rrt_star");
    EXPECT_EQ(fe->configure(yaml), "");
    return runFrontEndStage(*fe, b.planning, gm.start, gm.goal, b.seed, cfg);
  };
  // The sampling parameters of the runs that showed it (range 2 m, guide_bias 0.5).
  const std::string cap =
      "max_iterations: 3000, time_budget: 600, range: 2.0, guide_bias: 0.5, goal_threshold: 0";
  const auto even = plan("{" + cap + ", guide_narrow_weight: 0}");
  EXPECT_FALSE(even.ok()) << "the passage at the goal should be hard for evenly spread samples";
  const auto weighted = plan("{" + cap + ", guide_narrow_weight: 0.1}");
  ASSERT_TRUE(weighted.ok()) << weighted.message;
  EXPECT_GT(weighted.stats.at("guide_narrow_share"), 0.0);
  const Path& path = weighted.value;
  EXPECT_EQ(path.positions.front(), gm.start.pos);
  EXPECT_LE((path.positions.back() - gm.goal.pos).norm(), cfg.pipeline.goal_tolerance + 1e-9);
  EXPECT_EQ(firstCollidingSegmentDense(path, *b.planning.inflated,
                                       b.planning.inflated->resolution() / 10),
            -1);
}

}  // namespace
