// SST (OMPL control) specifics: exact propagation, dynamic feasibility, collision checks,
// seeding, moving start, minimum-time objective.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "quadplan/frontend/sst.h"
#include "quadplan/map/path_utils.h"

using namespace quadplan;

namespace {

// 6 x 4 x 2 m box, wall at x = 3 m with a 0.8 m gap near y = 3.4 m.
Problem wallProblem(uint64_t seed) {
  GridSpec s;
  s.origin = Vec3::Zero();
  s.size = Vec3(6, 4, 2);
  s.resolution = 0.1;
  auto g = std::make_shared<VoxelGrid>(VoxelGrid::create(s).value);
  for (int j = 0; j < 30; ++j)
    for (int k = 0; k < 20; ++k) g->setOccupied(Vec3i(30, j, k));
  for (int j = 38; j < 40; ++j)
    for (int k = 0; k < 20; ++k) g->setOccupied(Vec3i(30, j, k));
  Problem p;
  p.map = g;
  p.start.pos = Vec3(0.5, 0.5, 1.0);
  p.goal.pos = Vec3(5.5, 0.5, 1.0);
  p.goal_tolerance = 0.5;
  p.seed = seed;
  return p;
}

Result<Path> planCapped(const Problem& p, int64_t iterations, const std::string& extra = "") {
  SstFrontEnd fe;
  // Uniform sampling (guide_bias 0): the iteration caps below were calibrated on it. No early
  // stop: these runs use every capped iteration.
  const std::string yaml = "{max_iterations: " + std::to_string(iterations) +
                           ", time_budget: 60, guide_bias: 0, converge_iterations: 0" +
                           (extra.empty() ? "" : ", " + extra) + "}";
  EXPECT_EQ(fe.configure(yaml), "");
  return fe.plan(p, StopCondition());
}

// The returned knots are consistent with ẍ = a held constant from each knot to the next,
// integrated numerically (RK4 on (p, v), 200 sub-steps per interval).
void expectDoubleIntegratorConsistent(const Path& path) {
  ASSERT_TRUE(path.timed());
  ASSERT_EQ(path.velocities.size(), path.size());
  ASSERT_EQ(path.accelerations.size(), path.size());
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double dt = path.times[i + 1] - path.times[i];
    ASSERT_GT(dt, 0.0) << i;
    Vec3 q = path.positions[i], v = path.velocities[i];
    const Vec3 a = path.accelerations[i];
    const int n = 200;
    const double h = dt / n;
    for (int k = 0; k < n; ++k) {  // RK4 of (q' = v, v' = a)
      const Vec3 k1q = v, k1v = a;
      const Vec3 k2q = v + 0.5 * h * k1v, k2v = a;
      const Vec3 k3q = v + 0.5 * h * k2v, k3v = a;
      const Vec3 k4q = v + h * k3v, k4v = a;
      q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    ASSERT_LT((q - path.positions[i + 1]).norm(), 1e-9) << "knot " << i;
    ASSERT_LT((v - path.velocities[i + 1]).norm(), 1e-9) << "knot " << i;
  }
}

}  // namespace

TEST(Sst, ClosedFormPropagationMatchesNumericIntegration) {
  const Vec3 p0(1, -2, 0.5), v0(0.7, -1.2, 0.3), a(1.5, -0.4, 0.9);
  const double T = 1.3;
  Vec3 p, v;
  doubleIntegrator(p0, v0, a, T, &p, &v);
  // Explicit Euler converges to the exact solution at O(h): 1e6 steps -> ~1e-6.
  Vec3 q = p0, w = v0;
  const int n = 1000000;
  const double h = T / n;
  for (int k = 0; k < n; ++k) {
    q += h * w;
    w += h * a;
  }
  EXPECT_LT((q - p).norm(), 2e-6);
  EXPECT_LT((w - v).norm(), 1e-9);
  // Not a trivial identity: a different acceleration lands elsewhere.
  Vec3 p2, v2;
  doubleIntegrator(p0, v0, a + Vec3(0.1, 0, 0), T, &p2, &v2);
  EXPECT_GT((p2 - p).norm(), 0.05);
}

TEST(Sst, PathIsDynamicallyFeasibleAndConsistent) {
  bool saturated_xy = false;
  for (uint64_t seed : {1, 2, 3}) {
    const Problem p = wallProblem(seed);
    auto r = planCapped(p, 8000);
    ASSERT_TRUE(r.ok()) << r.message;
    const Path& path = r.value;
    expectDoubleIntegratorConsistent(path);
    EXPECT_EQ(path.positions.front(), p.start.pos);
    EXPECT_EQ(path.velocities.front(), p.start.vel);
    EXPECT_EQ(path.times.front(), 0.0);
    EXPECT_LE((path.positions.back() - p.goal.pos).norm(), p.goal_tolerance);
    for (size_t i = 0; i < path.size(); ++i) {
      EXPECT_LE(path.velocities[i].norm(), p.limits.v_max + 1e-9) << i;
      EXPECT_LE(path.accelerations[i].norm(), p.limits.a_max + 1e-12) << i;
      EXPECT_LE(std::abs(path.accelerations[i].z()), 2.0 + 1e-12);
      saturated_xy |= std::abs(path.accelerations[i].x()) > 1.0;
    }
    EXPECT_NEAR(r.stats["duration"], path.times.back(), 1e-9);
    EXPECT_NEAR(r.stats["planner_cost"], r.stats["duration"], 1e-9);  // minimum-time objective
    EXPECT_GT(r.stats["expansions"], 10.0);
    EXPECT_EQ(r.stats["samples"], 8000.0);
  }
  EXPECT_TRUE(saturated_xy);  // the control set is not trivially small
}

TEST(Sst, PerAxisBoundsHoldWhenTheNormLimitIsLoose) {
  Problem p = wallProblem(4);
  p.limits.a_max = 10.0;  // the per-axis control bounds bind instead
  auto r = planCapped(p, 8000, "accel_xy: 1.5, accel_z: 0.5");
  ASSERT_TRUE(r.ok()) << r.message;
  for (const Vec3& a : r.value.accelerations) {
    EXPECT_LE(std::abs(a.x()), 1.5);
    EXPECT_LE(std::abs(a.y()), 1.5);
    EXPECT_LE(std::abs(a.z()), 0.5);
  }
}

TEST(Sst, CollisionFreeUnderAnIndependentFinerCheck) {
  for (uint64_t seed : {5, 6}) {
    const Problem p = wallProblem(seed);
    auto r = planCapped(p, 8000);
    ASSERT_TRUE(r.ok()) << r.message;
    const Path& path = r.value;
    // The polyline at res / 20, and the exact curve between knots at 1 mm.
    EXPECT_EQ(firstCollidingSegmentDense(path, *p.map, p.map->resolution() / 20), -1);
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      const double dt = path.times[i + 1] - path.times[i];
      const double len = (path.positions[i + 1] - path.positions[i]).norm();
      // Knots are at most half a voxel apart (check_spacing 0.5).
      EXPECT_LE(len, 0.5 * p.map->resolution() + 1e-9);
      const int n = std::max(1, static_cast<int>(std::ceil(len / 1e-3)));
      for (int k = 0; k <= n; ++k) {
        Vec3 q, v;
        doubleIntegrator(path.positions[i], path.velocities[i], path.accelerations[i],
                         dt * k / n, &q, &v);
        ASSERT_FALSE(p.map->pointCollides(q)) << "knot " << i << " sub " << k;
      }
    }
    // Through the gap: the wall is not crossed elsewhere.
    bool through_gap = false;
    for (const Vec3& q : path.positions)
      through_gap |= std::abs(q.x() - 3.05) < 0.05 && q.y() >= 3.0 && q.y() <= 3.8;
    EXPECT_TRUE(through_gap);
  }
}

TEST(Sst, DeterministicBySeedWithIterationCap) {
  const Problem p = wallProblem(11);
  auto a = planCapped(p, 5000);
  auto b = planCapped(p, 5000);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_EQ(a.value.positions, b.value.positions);
  EXPECT_EQ(a.value.times, b.value.times);
  EXPECT_EQ(a.stats["expansions"], b.stats["expansions"]);
  auto c = planCapped(wallProblem(12), 5000);
  ASSERT_TRUE(c.ok()) << c.message;
  EXPECT_NE(a.value.positions, c.value.positions);
}

TEST(Sst, AnytimeMinimumTimeImprovesWithIterations) {
  // Same seed: the longer run repeats the shorter one and continues, so its best trajectory
  // is at least as fast.
  const Problem p = wallProblem(13);
  auto short_run = planCapped(p, 8000);
  auto long_run = planCapped(p, 24000);
  ASSERT_TRUE(short_run.ok()) << short_run.message;
  ASSERT_TRUE(long_run.ok()) << long_run.message;
  EXPECT_LE(long_run.stats["duration"], short_run.stats["duration"] + 1e-12);
}

TEST(Sst, ConvergenceStopIsEarlyAndReproducibleWithoutACap) {
  // The default early stop: no iteration cap and a budget that does not bind, so the stop is
  // the convergence window alone, counted in iterations: the same seed gives the same path.
  auto plan = [](uint64_t seed) {
    SstFrontEnd fe;
    EXPECT_EQ(fe.configure("{time_budget: 60, guide_bias: 0, converge_iterations: 2000}"), "");
    return fe.plan(wallProblem(seed), StopCondition());
  };
  auto a = plan(13), b = plan(13);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_EQ(a.stats["converged"], 1.0);
  EXPECT_GE(a.stats["solutions"], 1.0);
  EXPECT_GE(a.stats["samples"], 2000.0);  // at least one window after the first solution
  EXPECT_LT(a.stats["samples"], 1e6);
  EXPECT_GT(a.stats["first_solution_time"], 0.0);
  EXPECT_EQ(a.value.positions, b.value.positions);
  EXPECT_EQ(a.value.times, b.value.times);
  EXPECT_EQ(a.stats["samples"], b.stats["samples"]);
  // The window restarts on every improvement: a longer one runs at least as many iterations
  // and, repeating the same iterations first, ends no slower.
  SstFrontEnd fe;
  ASSERT_EQ(fe.configure("{time_budget: 60, guide_bias: 0, converge_iterations: 8000}"), "");
  auto c = fe.plan(wallProblem(13), StopCondition());
  ASSERT_TRUE(c.ok()) << c.message;
  EXPECT_GE(c.stats["samples"], a.stats["samples"] + 6000.0);
  EXPECT_LE(c.stats["duration"], a.stats["duration"] + 1e-12);
}

TEST(Sst, PlansFromAMovingStart) {
  Problem p = wallProblem(7);
  p.start.vel = Vec3(2.0, 1.0, 0.5);  // moving towards the wall
  auto r = planCapped(p, 8000);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value.positions.front(), p.start.pos);
  EXPECT_EQ(r.value.velocities.front(), p.start.vel);
  expectDoubleIntegratorConsistent(r.value);
  // The first knot continues the start velocity (no jump): the next one lies ahead of it.
  EXPECT_GT((r.value.positions[1] - p.start.pos).dot(p.start.vel), 0.0);
  // A start faster than v_max is refused.
  p.start.vel = Vec3(3.5, 0, 0);
  EXPECT_EQ(planCapped(p, 100).status, Status::kInvalidInput);
}

TEST(Sst, GoalSpeedCondition) {
  const Problem p = wallProblem(8);
  auto r = planCapped(p, 15000, "goal_max_speed: 0.8");
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LE(r.value.velocities.back().norm(), 0.8);
  EXPECT_LE((r.value.positions.back() - p.goal.pos).norm(), p.goal_tolerance);
}

TEST(Sst, BudgetOnTheCallersClock) {
  SstFrontEnd fe;
  ASSERT_EQ(fe.configure("{time_budget: 0.05}"), "");
  Problem p = wallProblem(9);
  auto r = fe.plan(p, StopCondition::afterSeconds(10.0, BudgetClock::kThreadCpu));
  EXPECT_TRUE(r.ok() || r.status == Status::kTimeout) << r.message;
  EXPECT_LT(r.stats["cpu_time"], 0.5);  // the 0.05 s planner budget on the CPU clock
}

TEST(Sst, ValidatesParameters) {
  SstFrontEnd fe;
  EXPECT_NE(fe.configure("{min_steps: 5, max_steps: 2}"), "");
  EXPECT_NE(fe.configure("{accel_xy: 0}"), "");
  EXPECT_NE(fe.configure("{goal_bias: 2}"), "");
  EXPECT_NE(fe.configure("{check_spacing: 1.5}"), "");
  // The steering law must not overshoot within a step; without steering tau is unused.
  EXPECT_NE(fe.configure("{steer_tau: 0.05}"), "");
  EXPECT_NE(fe.configure("{steer_prob: 1.5}"), "");
  EXPECT_EQ(fe.configure("{steer_tau: 0.05, steer_prob: 0}"), "");
  EXPECT_EQ(fe.configure("{selection_radius: 1.5, pruning_radius: 0.4}"), "");
  EXPECT_EQ(fe.params().selection_radius, 1.5);
}
