// RRT* (OMPL) specifics: seeding, iteration limit, anytime statistics, goal handling.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "quadplan/map/path_utils.h"
#include "quadplan/frontend/rrt_star.h"

using namespace quadplan;

namespace {
// 6 x 4 x 2 m box, wall at x = 3 m with a 0.6 m gap near y = 3.5 m.
Problem wallProblem(uint64_t seed) {
  GridSpec s;
  s.origin = Vec3::Zero();
  s.size = Vec3(6, 4, 2);
  s.resolution = 0.1;
  auto g = std::make_shared<VoxelGrid>(VoxelGrid::create(s).value);
  for (int j = 0; j < 32; ++j)
    for (int k = 0; k < 20; ++k) g->setOccupied(Vec3i(30, j, k));
  for (int j = 38; j < 40; ++j)
    for (int k = 0; k < 20; ++k) g->setOccupied(Vec3i(30, j, k));
  Problem p;
  p.map = g;
  p.start.pos = Vec3(0.5, 0.5, 1.0);
  p.goal.pos = Vec3(5.5, 0.5, 1.0);
  p.goal_tolerance = 0.3;
  p.seed = seed;
  return p;
}
}  // namespace

TEST(RrtStar, IterationLimitIsExactAndReproducible) {
  RrtStarFrontEnd a, b;
  ASSERT_EQ(a.configure("{max_iterations: 2000, time_budget: 30}"), "");
  b.setParams(a.params());
  const Problem p = wallProblem(3);
  auto ra = a.plan(p, StopCondition());
  auto rb = b.plan(p, StopCondition());
  ASSERT_TRUE(ra.ok()) << ra.message;
  ASSERT_TRUE(rb.ok()) << rb.message;
  EXPECT_EQ(ra.stats["samples"], 2000.0);
  EXPECT_EQ(ra.value.positions, rb.value.positions);
  EXPECT_EQ(ra.stats["planner_cost"], rb.stats["planner_cost"]);
  EXPECT_EQ(ra.stats["expansions"], rb.stats["expansions"]);
  // Another seed explores differently.
  auto rc = a.plan(wallProblem(4), StopCondition());
  ASSERT_TRUE(rc.ok());
  EXPECT_NE(ra.stats["planner_cost"], rc.stats["planner_cost"]);
}

TEST(RrtStar, AnytimeStatsAndGoalConnection) {
  RrtStarFrontEnd fe;
  ASSERT_EQ(fe.configure("{max_iterations: 3000, time_budget: 30}"), "");
  const Problem p = wallProblem(9);
  auto r = fe.plan(p, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(r.stats.count("first_solution_time"));
  EXPECT_LE(r.stats["first_solution_time"], r.stats["time"]);
  EXPECT_GT(r.stats["collision_checks"], 0.0);
  EXPECT_GT(r.stats["expansions"], 10.0);
  // Through the gap: longer than the straight line, and ends exactly at the goal.
  EXPECT_GT(r.stats["cost"], 2 * std::hypot(2.5, 2.7) - 0.1);  // via the gap edge (3.0, 3.2)
  EXPECT_EQ(r.value.positions.back(), p.goal.pos);
  EXPECT_EQ(firstCollidingSegmentDense(r.value, *p.map, 0.01), -1);
  // Simplification never lengthens the planner's path.
  EXPECT_LE(r.stats["cost"], r.stats["planner_cost"] + (p.goal_tolerance + 1e-9));
}

TEST(RrtStar, GoalThresholdWithoutConnection) {
  RrtStarFrontEnd fe;
  ASSERT_EQ(fe.configure("{max_iterations: 2000, time_budget: 30, connect_goal: false, "
                         "goal_threshold: 0.2, simplify: false}"),
            "");
  const Problem p = wallProblem(5);
  auto r = fe.plan(p, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LE((r.value.positions.back() - p.goal.pos).norm(), 0.2);
  EXPECT_NEAR(r.stats["cost"], r.stats["planner_cost"], 1e-9);
}

TEST(RrtStar, TimeBudgetBoundsTheRun) {
  RrtStarFrontEnd fe;
  ASSERT_EQ(fe.configure("{time_budget: 0.05}"), "");
  Stopwatch w;
  auto r = fe.plan(wallProblem(1), StopCondition());
  EXPECT_LT(w.seconds(), 1.0);  // generous: 20x the budget
  EXPECT_TRUE(r.ok() || r.status == Status::kTimeout);
}

TEST(RrtStar, ValidatesParameters) {
  RrtStarFrontEnd fe;
  EXPECT_NE(fe.configure("{goal_bias: 1.5}"), "");
  EXPECT_NE(fe.configure("{time_budget: 0}"), "");
  EXPECT_NE(fe.configure("{rewire_factor: 0.5}"), "");
  EXPECT_NE(fe.configure("{max_iterations: -3}"), "");
  EXPECT_EQ(fe.configure("{range: 1.5, k_nearest: false}"), "");
  EXPECT_EQ(fe.params().range, 1.5);
  EXPECT_FALSE(fe.params().k_nearest);
}
