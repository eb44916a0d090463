// "mpl" front-end: feasibility under an independent check, heuristic bound, determinism,
// moving start states, both input orders.
#include <gtest/gtest.h>

#include "kino_test_util.h"
#include "quadplan/frontend/mpl.h"
#include "quadplan/frontend/primitives.h"

using namespace quadplan;
using kino_test::expectFeasible;

namespace {
Problem wallProblem() {
  Problem p;
  p.map = kino_test::wallMap();
  p.start.pos = Vec3(1.0, 1.0, 1.5);
  p.goal.pos = Vec3(7.0, 3.0, 1.5);
  p.goal_tolerance = 0.5;
  return p;
}
}  // namespace

TEST(Mpl, AccelerationPrimitivesFeasibleThroughTheGap) {
  MplFrontEnd fe;
  const Problem p = wallProblem();
  auto r = fe.plan(p, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  expectFeasible(p, r.value);
  EXPECT_GT(r.stats.at("expansions"), 0);
  // Lazy A*: every expansion but the root's was reached by one checked primitive.
  EXPECT_GE(r.stats.at("primitives_checked"), r.stats.at("expansions") - 1);
  // The search cost is at least rho * duration and the heuristic bounds it from below.
  const double T = r.stats.at("duration");
  EXPECT_GE(r.stats.at("cost"), fe.params().rho * T - 1e-6);
  const double h = minTimeToGoal(p.start, p.goal.pos, p.goal_tolerance, Vec3::Constant(3),
                                 Vec3::Constant(2), 3.0);
  EXPECT_LE(h, T);
  // Output spacing: at most output_dt between samples.
  for (size_t k = 1; k < r.value.size(); ++k)
    EXPECT_LE(r.value.times[k] - r.value.times[k - 1], fe.params().output_dt + 1e-9);
}

TEST(Mpl, JerkPrimitivesFeasible) {
  MplFrontEnd fe;
  ASSERT_EQ(fe.configure("{control: jerk}"), "");
  Problem p;
  p.map = kino_test::emptyMap(Vec3(8, 4, 3));
  p.start.pos = Vec3(1, 1, 1.5);
  p.goal.pos = Vec3(6, 3, 1.5);
  p.goal_tolerance = 0.5;
  auto r = fe.plan(p, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  expectFeasible(p, r.value);
  // Jerk inputs: acceleration is continuous, |da| <= u dt between samples (u = 2 on x, y).
  const Path& path = r.value;
  for (size_t k = 1; k < path.size(); ++k) {
    const double dt = path.times[k] - path.times[k - 1];
    // The terminal quintic's jerk is not bounded by u; only the primitives are checked here.
    if (path.times[k] > path.times.back() - 4.0 - 1e-9) break;
    EXPECT_LE((path.accelerations[k] - path.accelerations[k - 1]).cwiseAbs().maxCoeff(),
              2.0 * dt + 1e-9)
        << k;
  }
}

TEST(Mpl, MovingStartStateIsHonoured) {
  for (const char* control : {"acceleration", "jerk"}) {
    MplFrontEnd fe;
    ASSERT_EQ(fe.configure(std::string("{control: ") + control + "}"), "");
    // Jerk primitives (u = 2 m/s^3 for 1 s) form a coarse lattice: an open box for them.
    Problem p = wallProblem();
    if (std::string(control) == "jerk") {
      p.map = kino_test::emptyMap(Vec3(10, 6, 3));
      p.goal.pos = Vec3(8, 4, 1.5);
    }
    p.start.vel = Vec3(1.2, 0.7, 0.0);
    p.start.acc = Vec3(0.5, 0.0, 0.2);
    auto r = fe.plan(p, StopCondition());
    ASSERT_TRUE(r.ok()) << control << ": " << r.message;
    expectFeasible(p, r.value);
    EXPECT_EQ(r.value.velocities[0], p.start.vel);
    EXPECT_EQ(r.value.accelerations[0], p.start.acc);
    // The first primitive starts from the start velocity: the second sample agrees with it.
    const double dt = r.value.times[1];
    EXPECT_LE((r.value.velocities[1] - p.start.vel).norm(), 2.0 * dt + 1e-9) << control;
    if (std::string(control) == "jerk") {
      EXPECT_LE((r.value.accelerations[1] - p.start.acc).cwiseAbs().maxCoeff(), 2.0 * dt + 1e-9);
    }
  }
}

TEST(Mpl, DeterministicAndReusable) {
  const Problem p = wallProblem();
  MplFrontEnd a, b;
  auto ra = a.plan(p, StopCondition());
  auto rb = b.plan(p, StopCondition());
  auto ra2 = a.plan(p, StopCondition());
  ASSERT_TRUE(ra.ok() && rb.ok() && ra2.ok());
  EXPECT_EQ(ra.value.positions, rb.value.positions);
  EXPECT_EQ(ra.value.times, rb.value.times);
  EXPECT_EQ(ra.value.positions, ra2.value.positions);
  EXPECT_EQ(ra.stats.at("expansions"), rb.stats.at("expansions"));
}

TEST(Mpl, ExpansionLimitAndBadStart) {
  MplFrontEnd fe;
  ASSERT_EQ(fe.configure("{max_expansions: 3}"), "");
  Problem p = wallProblem();
  auto r = fe.plan(p, StopCondition());
  EXPECT_EQ(r.status, Status::kNoSolution);
  EXPECT_NE(r.message.find("expansion limit"), std::string::npos) << r.message;
  EXPECT_EQ(r.stats.at("expansions"), 4);
  p.start.vel = Vec3(5, 0, 0);  // above v_max
  EXPECT_EQ(fe.plan(p, StopCondition()).status, Status::kInvalidInput);
}

TEST(Mpl, ParametersValidated) {
  MplFrontEnd fe;
  EXPECT_NE(fe.configure("{control: snap}"), "");
  EXPECT_NE(fe.configure("{primitive_duration: 0}"), "");
  EXPECT_NE(fe.configure("{stop_durations: [2, 1]}"), "");
  EXPECT_NE(fe.configure("{heuristic_weight: 0.5}"), "");
  EXPECT_EQ(fe.configure("{input_levels: 2, u_z: 0.5, rho: 100}"), "");
  EXPECT_EQ(fe.params().input_levels, 2);
}

// Obstacle maps (issue #12): MPL timed out inside the primary 1 s lattice, so the shorter
// fallback lattice was never searched. After primary_expansions expansions the fallback lattice
// takes over (stat primitive_duration), and its path is as feasible as the primary one's.
TEST(Mpl, FallbackLatticeAfterPrimaryExpansions) {
  const Problem p = wallProblem();
  MplFrontEnd fe;
  ASSERT_EQ(fe.configure("{primary_expansions: 0}"), "");
  const auto primary = fe.plan(p, StopCondition());
  ASSERT_TRUE(primary.ok()) << primary.message;
  EXPECT_EQ(primary.stats.at("primitive_duration"), fe.params().primitive_duration);
  ASSERT_GT(primary.stats.at("expansions"), 3);
  ASSERT_EQ(fe.configure("{primary_expansions: 2}"), "");
  const auto capped = fe.plan(p, StopCondition());
  ASSERT_TRUE(capped.ok()) << capped.message;
  EXPECT_EQ(capped.stats.at("primitive_duration"), fe.params().fallback_duration);
  expectFeasible(p, capped.value);
}
