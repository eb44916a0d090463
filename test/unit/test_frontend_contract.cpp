// Contract every registered front-end must satisfy (parameterised over frontEndRegistry()).
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "quadplan/core/rng.h"
#include "quadplan/frontend/frontend.h"
#include "quadplan/map/path_utils.h"
#include "test_util.h"

using namespace quadplan;

namespace {

// Planner-specific settings for reproducible and quick runs; unknown planners use defaults.
std::string reproducibleConfig(const std::string& name) {
  if (name == "rrt_star") return "{max_iterations: 1500, time_budget: 30.0}";
  if (name == "sst") return "{max_iterations: 8000, time_budget: 30.0}";
  return "";
}

std::shared_ptr<VoxelGrid> makeMap(const Vec3& size, double res) {
  GridSpec s;
  s.origin = Vec3::Zero();
  s.size = size;
  s.resolution = res;
  auto g = VoxelGrid::create(s);
  testing_util::requireOk(g);
  return std::make_shared<VoxelGrid>(g.value);
}

Problem makeProblem(std::shared_ptr<VoxelGrid> map, const Vec3& start, const Vec3& goal,
                    double tol = 0.5, uint64_t seed = 1) {
  Problem p;
  p.map = std::move(map);
  p.start.pos = start;
  p.goal.pos = goal;
  p.goal_tolerance = tol;
  p.seed = seed;
  return p;
}

// Wall across x = 3 m with a 0.8 m square hole, plus a few pillars: forces a real detour.
std::shared_ptr<VoxelGrid> obstacleMap() {
  auto m = makeMap(Vec3(6, 4, 3), 0.1);
  for (int j = 0; j < m->dims().y(); ++j)
    for (int k = 0; k < m->dims().z(); ++k) {
      const bool hole = j >= 26 && j < 34 && k >= 16 && k < 24;
      if (!hole)
        for (int i = 29; i < 31; ++i) m->setOccupied(Vec3i(i, j, k));
    }
  Rng rng(11);
  for (int n = 0; n < 6; ++n) {
    const int ci = static_cast<int>(rng.integer(5, 25)), cj = static_cast<int>(rng.integer(3, 37));
    for (int i = ci - 2; i <= ci + 2; ++i)
      for (int j = cj - 2; j <= cj + 2; ++j)
        for (int k = 0; k < m->dims().z(); ++k)
          if (m->inBounds(Vec3i(i, j, k))) m->setOccupied(Vec3i(i, j, k));
  }
  for (const Vec3i& c : {m->toIndex(Vec3(0.5, 0.5, 1.5)), m->toIndex(Vec3(5.5, 3.5, 1.5))})
    m->setOccupied(c, false);
  return m;
}

// Independent check: samples every resolution / 10 along the path on the inflated grid.
void expectValidPath(const Problem& p, const Result<Path>& r) {
  ASSERT_TRUE(r.ok()) << toString(r.status) << ": " << r.message;
  const Path& path = r.value;
  ASSERT_GE(path.size(), 1u);
  for (const Vec3& q : path.positions) ASSERT_TRUE(q.allFinite());
  EXPECT_EQ(path.positions.front(), p.start.pos);
  EXPECT_LE((path.positions.back() - p.goal.pos).norm(), p.goal_tolerance + 1e-9);
  EXPECT_EQ(firstCollidingSegmentDense(path, *p.map, p.map->resolution() / 10), -1);
  EXPECT_TRUE(r.stats.count("time"));
}

class FrontEndContract : public ::testing::TestWithParam<std::string> {
 protected:
  // Reproducible: planner-specific iteration limits instead of time budgets.
  std::unique_ptr<FrontEnd> make(bool reproducible = true) {
    auto fe = frontEndRegistry().create(GetParam());
    EXPECT_TRUE(fe) << GetParam();
    if (fe) {
      EXPECT_EQ(fe->name(), GetParam());
      if (reproducible) {
        EXPECT_EQ(fe->configure(reproducibleConfig(GetParam())), "");
      }
    }
    return fe;
  }
};

}  // namespace

TEST_P(FrontEndContract, OpenSpaceSucceeds) {
  auto fe = make();
  const Problem p =
      makeProblem(makeMap(Vec3(6, 4, 3), 0.1), Vec3(0.5, 0.5, 1.0), Vec3(5.5, 3.5, 2.0));
  expectValidPath(p, fe->plan(p, StopCondition::afterSeconds(5.0)));
}

TEST_P(FrontEndContract, ObstaclesSucceedCollisionFree) {
  auto fe = make();
  const Problem p = makeProblem(obstacleMap(), Vec3(0.5, 0.5, 1.5), Vec3(5.5, 3.5, 1.5));
  expectValidPath(p, fe->plan(p, StopCondition::afterSeconds(5.0)));
}

TEST_P(FrontEndContract, StartAtGoal) {
  auto fe = make();
  const Problem p =
      makeProblem(makeMap(Vec3(3, 3, 2), 0.1), Vec3(1.52, 1.47, 1.01), Vec3(1.52, 1.47, 1.01));
  expectValidPath(p, fe->plan(p, StopCondition::afterSeconds(5.0)));
  const Problem q =
      makeProblem(makeMap(Vec3(3, 3, 2), 0.1), Vec3(1.52, 1.47, 1.01), Vec3(1.62, 1.47, 1.01));
  expectValidPath(q, fe->plan(q, StopCondition::afterSeconds(5.0)));
}

TEST_P(FrontEndContract, StartOrGoalInCollision) {
  auto fe = make();
  auto map = makeMap(Vec3(4, 4, 2), 0.1);
  map->setOccupied(map->toIndex(Vec3(0.5, 0.5, 1.0)));
  map->setOccupied(map->toIndex(Vec3(3.5, 3.5, 1.0)));
  auto r = fe->plan(makeProblem(map, Vec3(0.5, 0.5, 1.0), Vec3(2.0, 2.0, 1.0)), StopCondition());
  EXPECT_EQ(r.status, Status::kStartInCollision) << r.message;
  EXPECT_FALSE(r.message.empty());
  r = fe->plan(makeProblem(map, Vec3(2.0, 2.0, 1.0), Vec3(3.5, 3.5, 1.0)), StopCondition());
  EXPECT_EQ(r.status, Status::kGoalInCollision) << r.message;
}

TEST_P(FrontEndContract, OutOfBounds) {
  auto fe = make();
  auto map = makeMap(Vec3(4, 4, 2), 0.1);
  auto r = fe->plan(makeProblem(map, Vec3(-0.5, 1, 1), Vec3(2, 2, 1)), StopCondition());
  EXPECT_EQ(r.status, Status::kOutOfBounds);
  r = fe->plan(makeProblem(map, Vec3(1, 1, 1), Vec3(2, 2, 2.5)), StopCondition());
  EXPECT_EQ(r.status, Status::kOutOfBounds);
  r = fe->plan(makeProblem(map, Vec3(1, NAN, 1), Vec3(2, 2, 1)), StopCondition());
  EXPECT_EQ(r.status, Status::kInvalidInput);
  Problem no_map = makeProblem(map, Vec3(1, 1, 1), Vec3(2, 2, 1));
  no_map.map.reset();
  EXPECT_EQ(fe->plan(no_map, StopCondition()).status, Status::kInvalidInput);
}

TEST_P(FrontEndContract, EnclosedGoalFailsWithinBudget) {
  auto fe = make(false);  // default (time) budgets
  auto map = makeMap(Vec3(4, 4, 3), 0.1);
  const Vec3i c = map->toIndex(Vec3(3.0, 3.0, 1.5));
  for (int dz = -5; dz <= 5; ++dz)
    for (int dy = -5; dy <= 5; ++dy)
      for (int dx = -5; dx <= 5; ++dx)
        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) >= 3)
          map->setOccupied(c + Vec3i(dx, dy, dz));
  const Problem p = makeProblem(map, Vec3(0.5, 0.5, 1.0), map->center(c), 0.2);
  const double budget = 0.5;
  Stopwatch watch;
  auto r = fe->plan(p, StopCondition::afterSeconds(budget));
  const double elapsed = watch.seconds();
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.status == Status::kNoSolution || r.status == Status::kTimeout)
      << toString(r.status);
  EXPECT_LT(elapsed, 5 * budget);
}

TEST_P(FrontEndContract, DeadlineHonoured) {
  auto fe = make(false);  // default (time) budgets
  // Paper-size box with voxel noise and an enclosed goal: exhausting it takes seconds.
  GridSpec s;
  auto map = std::make_shared<VoxelGrid>(VoxelGrid::create(s).value);
  Rng rng(5);
  for (int64_t i = 0; i < map->numVoxels(); ++i)
    if (rng.bernoulli(0.15)) map->setOccupied(map->unlinear(i));
  const Vec3 goal(9.05, 4.05, 2.05);
  const Vec3i c = map->toIndex(goal);
  for (int dz = -3; dz <= 3; ++dz)
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx)
        map->setOccupied(c + Vec3i(dx, dy, dz),
                         std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) >= 2);
  map->setOccupied(map->toIndex(Vec3(-9.05, -4.05, 2.05)), false);
  const Problem p = makeProblem(map, Vec3(-9.05, -4.05, 2.05), goal, 0.1);
  const double budget = 0.1;
  Stopwatch watch;
  auto r = fe->plan(p, StopCondition::afterSeconds(budget));
  const double elapsed = watch.seconds();
  EXPECT_FALSE(r.ok());
  EXPECT_LT(elapsed, 10 * budget) << toString(r.status);
  // A cancelled stop condition is honoured too.
  StopCondition cancelled;
  cancelled.cancel();
  r = fe->plan(p, cancelled);
  EXPECT_TRUE(r.status == Status::kCancelled || r.status == Status::kNoSolution)
      << toString(r.status);
}

TEST_P(FrontEndContract, SameSeedSamePath) {
  const Problem p = makeProblem(obstacleMap(), Vec3(0.5, 0.5, 1.5), Vec3(5.5, 3.5, 1.5), 0.5, 42);
  auto a = make();
  auto b = make();
  auto ra = a->plan(p, StopCondition());
  auto rb = b->plan(p, StopCondition());
  // A reused instance answers as a fresh one, also after another problem: the planner nodes
  // keep their configured front-end between requests (ConfiguredPlanners).
  const Problem other =
      makeProblem(obstacleMap(), Vec3(5.5, 3.5, 1.5), Vec3(0.5, 0.5, 1.5), 0.5, 7);
  ASSERT_TRUE(a->plan(other, StopCondition()).ok());
  auto ra2 = a->plan(p, StopCondition());
  ASSERT_TRUE(ra.ok()) << ra.message;
  ASSERT_TRUE(rb.ok()) << rb.message;
  ASSERT_TRUE(ra2.ok()) << ra2.message;
  EXPECT_EQ(ra.value.positions, rb.value.positions);
  EXPECT_EQ(ra.value.positions, ra2.value.positions);
}

TEST_P(FrontEndContract, ConfigureRejectsUnknownKeys) {
  auto fe = make();
  EXPECT_EQ(fe->configure(""), "");
  EXPECT_NE(fe->configure("{no_such_parameter: 1}"), "");
  EXPECT_NE(fe->configure("{unbalanced: [1, 2}"), "");
}

INSTANTIATE_TEST_SUITE_P(AllFrontEnds, FrontEndContract,
                         ::testing::ValuesIn(frontEndRegistry().names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });
