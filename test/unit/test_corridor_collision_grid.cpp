// The corridor keeps to the voxels the check calls free: a back-end trajectory inside the
// corridor must pass the post-check's map test (the collision grid of the robot radius).
// Regression of an RRT* path on a generated obstacle map (seed 834541950) whose corridor let
// GCOPTER's trajectory 8 mm into a collision voxel past a convex corner of an inflated obstacle,
// so every GCOPTER attempt failed the post-check ("map: 4 samples in collision").
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "quadplan/backend/backend.h"
#include "quadplan/corridor/corridor_generator.h"
#include "quadplan/corridor/polytope_utils.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/frontend/time_parametrization.h"
#include "quadplan/mapgen/mapgen.h"
#include "test_util.h"

using namespace quadplan;

namespace {

// The RRT* path of `plan --frontend rrt_star --seed 1829562078` on that map, dumped once (RRT*
// is anytime under a CPU budget, so its path varies run to run).
const std::vector<Vec3> kRrtStarPath = {
    {-6.35, -3.65, 4.45},
    {-5.807471968463477, -2.90888698883633, 4.6726341173306984},
    {-5.357232790671812, -2.4337848105564435, 4.732108840430248},
    {-3.475779887468719, -1.0717918949779177, 4.840087533546331},
    {-2.845761017762959, 0.0818195863252012, 4.640464654468681},
    {-2.6824573304021113, 0.49464671912215064, 4.548870226640905},
    {-2.6057432736807256, 0.8315468949296729, 4.543132491543442},
    {-2.244037896187896, 1.4934267392961633, 4.66809364208303},
    {-1.935564290113701, 2.0041634807488187, 4.893923170631978},
    {-1.58594719304175, 2.090796072335622, 4.907986077466309},
    {-1.48802069203823, 2.102250926508477, 4.917222887835518},
    {-0.6178179475456114, 2.117875682010486, 4.908349349055326},
    {0.7727676415522542, 1.967706662863542, 4.870768886135722},
    {2.1017520947620607, 1.4133010338540366, 4.930550676536168},
    {2.477622752337737, 1.361059046970321, 4.903173663757997},
    {2.8550040030927124, 1.373508871876651, 4.8680077265555015},
    {5.155673675552666, 2.0358763126460486, 4.9006717286569685},
    {5.601064752743511, 2.2228651808112043, 4.900489689194514},
    {5.8526288726214, 2.305531929080278, 4.696792566800344},
    {6.454089163735059, 2.3488673436766163, 3.941228940775842},
    {6.612353260205094, 2.326616320472227, 3.7263040849922295},
    {6.966297461677528, 2.615358949787762, 2.8705647509623398},
    {6.9641019686359265, 2.9311514970356614, 2.4147767850053516},
    {7.09601241050564, 2.915458136217863, 1.7675918480308184},
    {7.098135130899206, 3.037484516319685, 1.4756388287374773}};

struct Fixture {
  PipelineConfig cfg;
  PlanningMap map;
  Path timed;
  Corridor corridor;
};

// Map, timed path and corridor as the pipeline's stages make them (default configuration).
const Fixture& fixture() {
  static const std::unique_ptr<Fixture> f = [] {
    auto fx = std::make_unique<Fixture>();
    auto gm = generateMap("obstacles", 834541950, MapGenParams(), nullptr,
                          productMapGenHooks(MapGenParams()));
    testing_util::requireOk(gm, "map");
    if (!gm.value.start.pos.isApprox(kRrtStarPath.front(), 1e-9))
      throw std::runtime_error("the generator's start moved: the dumped path no longer applies");
    fx->cfg.pipeline.grid = gm.value.box;
    auto pm = buildPlanningMap(gm.value.points, fx->cfg.pipeline, fx->cfg.vehicle.radius);
    testing_util::requireOk(pm, "planning map");
    fx->map = pm.value;
    Path geo;
    geo.positions = kRrtStarPath;
    State start, goal;
    start.pos = kRrtStarPath.front();
    goal.pos = gm.value.goal.pos;
    auto timed = timeParametrize(geo, fx->cfg.pipeline.limits, fx->cfg.time_param, start, goal);
    testing_util::requireOk(timed, "time parametrisation");
    fx->timed = timed.value;
    auto gen = corridorRegistry().create(fx->cfg.pipeline.corridor);
    auto corridor = runCorridorStage(*gen, fx->timed, fx->map, fx->cfg);
    testing_util::requireOk(corridor, "corridor");
    fx->corridor = corridor.value;
    return fx;
  }();
  return *f;
}

}  // namespace

// The premise of the corridor's rule: at the default inflation (0.3 m >= (1 + sqrt 3) x 0.1 m)
// every voxel of the collision grid is an interior voxel of the planning grid (itself and its
// six neighbours occupied; neighbours beyond the box count as occupied, as in the corridor).
TEST(CorridorCollisionGrid, CollisionVoxelsAreInteriorInThePlanningGrid) {
  const Fixture& f = fixture();
  const VoxelGrid& C = *f.map.collision;
  const VoxelGrid& I = *f.map.inflated;
  ASSERT_EQ(C.dims(), I.dims());
  const Vec3i steps[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  int64_t marked = 0, not_interior = 0;
  for (int64_t i = 0; i < C.numVoxels(); ++i) {
    if (!C.occupiedLinear(i)) continue;
    ++marked;
    const Vec3i v = C.unlinear(i);
    bool interior = I.occupied(v);
    for (const Vec3i& d : steps) {
      const Vec3i w = v + d;
      interior = interior && (!I.inBounds(w) || I.occupied(w));
    }
    not_interior += !interior;
  }
  EXPECT_GT(marked, 0);
  EXPECT_EQ(not_interior, 0);
}

TEST(CorridorCollisionGrid, NoPolytopeMeetsAVoxelTheCheckCallsOccupied) {
  const Fixture& f = fixture();
  const VoxelGrid& C = *f.map.collision;
  const double h = 0.5 * C.resolution();
  std::vector<Vec3> occupied;
  for (int64_t i = 0; i < C.numVoxels(); ++i)
    if (C.occupiedLinear(i)) occupied.push_back(C.center(C.unlinear(i)));
  ASSERT_FALSE(f.corridor.polytopes.empty());
  for (size_t k = 0; k < f.corridor.size(); ++k) {
    const Polytope& P = f.corridor.polytopes[k];
    for (const Vec3& c : occupied) {
      if (P.violation(c) > 2.0 * h) continue;  // the cube (half-diagonal sqrt(3) h) is outside
      const Polytope cube = Polytope::fromBox({c - Vec3::Constant(h), c + Vec3::Constant(h)});
      const ChebyshevBall ball = chebyshevCenter(intersect(P, cube), h, c);
      ASSERT_TRUE(ball.ok);
      EXPECT_LE(ball.radius, 1e-6) << "polytope " << k << " reaches " << ball.radius
                                   << " m into collision voxel " << c.transpose();
    }
  }
}

TEST(CorridorCollisionGrid, GcopterPassesThePostCheckOnTheRrtStarPath) {
  const Fixture& f = fixture();
  auto backend = backEndRegistry().create("gcopter");
  ASSERT_TRUE(backend);
  auto traj = runBackEndStage(backend.get(), f.timed, f.corridor, f.map, f.cfg);
  ASSERT_TRUE(traj.ok()) << traj.message;
  const TrajectoryCheckReport check = runValidationStage(traj.value, f.timed, f.map, f.cfg);
  EXPECT_TRUE(check.ok) << check.message;
}
