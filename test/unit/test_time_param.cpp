#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/frontend/time_parametrization.h"

using namespace quadplan;

namespace {
Path polyline(std::vector<Vec3> pts) {
  Path p;
  p.positions = std::move(pts);
  return p;
}
}  // namespace

TEST(TimeParam, StraightLineMatchesClosedForm) {
  DynamicLimits lim;  // 3 m/s, 2 m/s^2
  auto r = timeParametrize(polyline({Vec3(0, 0, 1), Vec3(10, 0, 1)}), lim);
  ASSERT_TRUE(r.ok()) << r.message;
  // T = max(1.875 * 10 / 3, sqrt(5.7735 * 10 / 2)) = max(6.25, 5.373) = 6.25 s.
  EXPECT_NEAR(r.value.times.back(), 6.25, 1e-12);
  const Trajectory t = timedPathToTrajectory(r.value);
  // Minimum-jerk closed form at the midpoint: position 5, speed 1.875 * 10 / 6.25 = 3.
  EXPECT_NEAR(t.evaluate(3.125).x(), 5.0, 1e-9);
  EXPECT_NEAR(t.evaluate(3.125, 1).x(), 3.0, 1e-9);
}

TEST(TimeParam, LimitsRespectedStartsAndEndsAtRest) {
  DynamicLimits lim;
  const Path path = polyline({Vec3(0, 0, 1), Vec3(0.3, 0, 1), Vec3(2, 1.5, 1.5), Vec3(2, 1.5, 4),
                              Vec3(-3, 0, 2)});
  auto r = timeParametrize(path, lim);
  ASSERT_TRUE(r.ok());
  const Path& p = r.value;
  ASSERT_EQ(p.size(), path.size());
  for (size_t i = 1; i < p.size(); ++i) EXPECT_GT(p.times[i], p.times[i - 1]);
  const Trajectory t = timedPathToTrajectory(p);
  double vmax = 0, amax = 0;
  for (double s = 0; s <= t.duration(); s += 1e-3) {
    vmax = std::max(vmax, t.evaluate(s, 1).norm());
    amax = std::max(amax, t.evaluate(s, 2).norm());
  }
  EXPECT_LE(vmax, lim.v_max + 1e-9);
  EXPECT_LE(amax, lim.a_max + 1e-6);
  EXPECT_NEAR(t.evaluate(0, 1).norm(), 0.0, 1e-12);
  EXPECT_NEAR(t.evaluate(t.duration(), 1).norm(), 0.0, 1e-9);
  // The trajectory passes through every vertex at its time stamp.
  for (size_t i = 0; i < p.size(); ++i)
    EXPECT_NEAR((t.evaluate(p.times[i]) - p.positions[i]).norm(), 0.0, 1e-9);
  double jmax = 0;
  for (double s = 0; s <= t.duration(); s += 1e-3) jmax = std::max(jmax, t.evaluate(s, 3).norm());
  EXPECT_LE(jmax, TimeParamParams().max_jerk + 1e-6);
  // The short first segment is jerk-limited: T = cbrt(60 * 0.3 / 10).
  EXPECT_NEAR(p.times[1], std::cbrt(60.0 * 0.3 / 10.0), 1e-12);
}

TEST(TimeParam, EdgeCasesAndBadInput) {
  DynamicLimits lim;
  auto one = timeParametrize(polyline({Vec3(1, 2, 3)}), lim);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one.value.times, std::vector<double>{0.0});
  EXPECT_TRUE(timedPathToTrajectory(one.value).empty());
  auto dup = timeParametrize(polyline({Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)}), lim);
  ASSERT_TRUE(dup.ok());
  EXPECT_EQ(dup.value.size(), 2u);
  EXPECT_EQ(timeParametrize(Path(), lim).status, Status::kInvalidInput);
  EXPECT_EQ(timeParametrize(polyline({Vec3(NAN, 0, 0)}), lim).status, Status::kInvalidInput);
  lim.v_max = 0;
  EXPECT_EQ(timeParametrize(polyline({Vec3(0, 0, 0), Vec3(1, 0, 0)}), lim).status,
            Status::kInvalidInput);
}

// A moving start (and goal) state: the end segments start/end in those states and are stretched
// until speed, acceleration and jerk stay within the limits; the interior keeps its timing.
TEST(TimeParam, MovingBoundaryStatesWithinLimits) {
  DynamicLimits lim;
  const Path p = polyline({Vec3(0, 0, 1), Vec3(4, 0, 1), Vec3(4, 3, 1), Vec3(8, 3, 1)});
  State start, goal;
  start.vel = Vec3(-1.5, 1.0, 0.0);  // initially moving away from the first vertex
  start.acc = Vec3(0.0, -0.5, 0.0);
  goal.vel = Vec3(1.0, 0.0, 0.0);
  auto rest = timeParametrize(p, lim);
  auto moving = timeParametrize(p, lim, TimeParamParams(), start, goal);
  ASSERT_TRUE(rest.ok() && moving.ok()) << moving.message;
  const Trajectory t = timedPathToTrajectory(moving.value);
  EXPECT_LT((t.evaluate(0, 1) - start.vel).norm(), 1e-12);
  EXPECT_LT((t.evaluate(0, 2) - start.acc).norm(), 1e-12);
  EXPECT_LT((t.evaluate(t.duration(), 1) - goal.vel).norm(), 1e-9);
  double vmax = 0, amax = 0, jmax = 0;
  for (double s = 0; s <= t.duration(); s += 1e-3) {
    vmax = std::max(vmax, t.evaluate(s, 1).norm());
    amax = std::max(amax, t.evaluate(s, 2).norm());
    jmax = std::max(jmax, t.evaluate(s, 3).norm());
  }
  // Sampled at 64 points per piece while building: allow a small excess between samples.
  EXPECT_LE(vmax, lim.v_max * 1.01);
  EXPECT_LE(amax, lim.a_max * 1.01);
  EXPECT_LE(jmax, TimeParamParams().max_jerk * 1.01);
  // The middle segment (rest to rest) keeps its duration.
  EXPECT_NEAR(moving.value.times[2] - moving.value.times[1], rest.value.times[2] - rest.value.times[1],
              1e-12);
  EXPECT_GT(moving.value.times[1], rest.value.times[1]);  // the turn-around takes longer
  start.vel = Vec3(3.5, 0, 0);
  EXPECT_EQ(timeParametrize(p, lim, TimeParamParams(), start).status, Status::kInvalidInput);
}
