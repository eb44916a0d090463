// Time parametrisation: closed-form trapezoid, limits, rest at both ends, corners.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/core/rng.h"
#include "quadplan/frontend/time_parametrization.h"

using namespace quadplan;

namespace {
Path poly(std::initializer_list<Vec3> pts) {
  Path p;
  p.positions = pts;
  return p;
}

DynamicLimits limits(double v, double a) {
  DynamicLimits l;
  l.v_max = v;
  l.a_max = a;
  return l;
}

double distanceToPolyline(const Path& poly, const Vec3& q) {
  double best = (q - poly.positions.front()).norm();
  for (size_t i = 0; i + 1 < poly.size(); ++i) {
    const Vec3 a = poly.positions[i], d = poly.positions[i + 1] - a;
    const double t = std::clamp((q - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * d - q).norm());
  }
  return best;
}

// Dense checks shared by the tests: rest at both ends, limits, monotone time, on the path,
// speed derivative bounded by a_max, trajectory export identical.
void checkProfile(const Path& path, const DynamicLimits& lim, const SpeedProfile& prof) {
  const double T = prof.duration();
  const State s0 = prof.stateAt(0.0), s1 = prof.stateAt(T);
  EXPECT_EQ(s0.vel.norm(), 0.0);
  EXPECT_EQ(s1.vel.norm(), 0.0);
  EXPECT_LT((s0.pos - path.positions.front()).norm(), 1e-12);
  EXPECT_LT((s1.pos - path.positions.back()).norm(), 1e-12);
  const Trajectory traj = prof.toTrajectory();
  EXPECT_NEAR(traj.duration(), T, 1e-12);
  const double dt = 1e-3;
  double prev_speed = 0.0;
  for (double t = 0.0; t <= T; t += dt) {
    const State s = prof.stateAt(t);
    const double speed = s.vel.norm();
    ASSERT_LE(speed, lim.v_max + 1e-9) << t;
    ASSERT_LE(s.acc.norm(), lim.a_max + 1e-9) << t;
    ASSERT_LE(std::abs(speed - prev_speed), lim.a_max * dt + 1e-9) << t;
    ASSERT_LT(distanceToPolyline(path, s.pos), 1e-9) << t;
    ASSERT_LT((traj.evaluate(t) - s.pos).norm(), 1e-9) << t;
    prev_speed = speed;
  }
}
}  // namespace

TEST(TimeParam, StraightLineMatchesClosedFormTrapezoid) {
  const DynamicLimits lim = limits(3.0, 2.0);
  // Long: accelerate 1.5 s over 2.25 m, cruise, brake: T = L / v + v / a.
  auto prof = SpeedProfile::build(poly({Vec3(0, 0, 0), Vec3(10, 0, 0)}), lim);
  ASSERT_TRUE(prof.ok());
  EXPECT_NEAR(prof.value.duration(), 10.0 / 3.0 + 3.0 / 2.0, 1e-12);
  EXPECT_NEAR(prof.value.stateAt(0.75).pos.x(), 0.5 * 2.0 * 0.75 * 0.75, 1e-12);
  EXPECT_NEAR(prof.value.stateAt(2.0).vel.x(), 3.0, 1e-12);
  EXPECT_NEAR(prof.value.timeAtArclength(2.25), 1.5, 1e-12);
  checkProfile(poly({Vec3(0, 0, 0), Vec3(10, 0, 0)}), lim, prof.value);
  // Short: triangle, T = 2 sqrt(L / a), peak sqrt(a L).
  auto tri = SpeedProfile::build(poly({Vec3(0, 0, 0), Vec3(0, 1, 0)}), lim);
  ASSERT_TRUE(tri.ok());
  EXPECT_NEAR(tri.value.duration(), 2 * std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(tri.value.stateAt(std::sqrt(0.5)).vel.norm(), std::sqrt(2.0), 1e-12);
  // Collinear interior points change nothing.
  auto col =
      SpeedProfile::build(poly({Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(4, 0, 0), Vec3(10, 0, 0)}), lim);
  ASSERT_TRUE(col.ok());
  EXPECT_NEAR(col.value.duration(), prof.value.duration(), 1e-12);
}

TEST(TimeParam, StopModeRestsAtCorners) {
  const DynamicLimits lim = limits(3.0, 2.0);
  TimeParametrizationParams params;
  params.corner_mode = "stop";
  const Path path = poly({Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 1, 0), Vec3(4, 1, 5)});
  auto prof = SpeedProfile::build(path, lim, params);
  ASSERT_TRUE(prof.ok());
  for (double v : prof.value.vertexSpeeds()) EXPECT_EQ(v, 0.0);
  // Sum of independent rest-to-rest segments.
  auto seg = [&](double L) { return L >= 9.0 / 2.0 ? L / 3.0 + 1.5 : 2 * std::sqrt(L / 2.0); };
  EXPECT_NEAR(prof.value.duration(), seg(4) + seg(1) + seg(5), 1e-12);
  checkProfile(path, lim, prof.value);
}

TEST(TimeParam, JunctionCornerSpeed) {
  const DynamicLimits lim = limits(3.0, 2.0);
  TimeParametrizationParams params;
  params.corner_deviation = 0.1;
  // 90 degree corner between long segments: sin(45) = s, R = d s / (1 - s).
  const Path path = poly({Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(10, 10, 0)});
  auto prof = SpeedProfile::build(path, lim, params);
  ASSERT_TRUE(prof.ok());
  const double s = std::sqrt(0.5), R = 0.1 * s / (1 - s);
  EXPECT_NEAR(prof.value.vertexSpeeds()[1], std::sqrt(2.0 * R), 1e-12);
  checkProfile(path, lim, prof.value);
  // Faster than stopping at the corner, slower than the straight 20 m line.
  params.corner_mode = "stop";
  auto stop = SpeedProfile::build(path, lim, params);
  EXPECT_LT(prof.value.duration(), stop.value.duration());
  EXPECT_GT(prof.value.duration(), 20.0 / 3.0 + 1.5);
  // A reversal must stop; a shallow bend keeps more speed than a sharp one.
  params.corner_mode = "junction";
  auto rev = SpeedProfile::build(poly({Vec3(0, 0, 0), Vec3(5, 0, 0), Vec3(1, 0, 0)}), lim, params);
  EXPECT_NEAR(rev.value.vertexSpeeds()[1], 0.0, 1e-9);
  auto shallow =
      SpeedProfile::build(poly({Vec3(0, 0, 0), Vec3(5, 0, 0), Vec3(10, 1, 0)}), lim, params);
  EXPECT_GT(shallow.value.vertexSpeeds()[1], prof.value.vertexSpeeds()[1]);
}

TEST(TimeParam, RandomPolylinesRespectLimits) {
  Rng rng(8);
  for (int it = 0; it < 30; ++it) {
    Path path;
    Vec3 q = Vec3::Zero();
    const int n = static_cast<int>(rng.integer(2, 8));
    for (int i = 0; i < n; ++i) {
      path.positions.push_back(q);
      q += Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 1));
    }
    const DynamicLimits lim = limits(rng.uniform(0.5, 4), rng.uniform(0.5, 4));
    TimeParametrizationParams params;
    params.corner_mode = it % 2 ? "stop" : "junction";
    params.corner_deviation = rng.uniform(0.0, 0.5);
    auto prof = SpeedProfile::build(path, lim, params);
    ASSERT_TRUE(prof.ok());
    checkProfile(path, lim, prof.value);
    auto sampled = timeParametrize(path, lim, params);
    ASSERT_TRUE(sampled.ok());
    const Path& s = sampled.value;
    ASSERT_TRUE(s.timed());
    EXPECT_EQ(s.velocities.size(), s.size());
    EXPECT_EQ(s.accelerations.size(), s.size());
    EXPECT_EQ(s.times.front(), 0.0);
    EXPECT_NEAR(s.times.back(), prof.value.duration(), 1e-12);
    for (size_t i = 1; i < s.size(); ++i) {
      ASSERT_GT(s.times[i], s.times[i - 1]);
      ASSERT_LE(s.times[i] - s.times[i - 1], params.sample_dt + 1e-9);
    }
    // Every input vertex appears exactly among the samples.
    size_t found = 0;
    for (const Vec3& v : path.positions)
      for (const Vec3& p : s.positions)
        if (p == v) {
          ++found;
          break;
        }
    EXPECT_EQ(found, path.size());
  }
}

TEST(TimeParam, EdgeCases) {
  const DynamicLimits lim = limits(3.0, 2.0);
  EXPECT_EQ(timeParametrize(Path(), lim).status, Status::kInvalidInput);
  EXPECT_EQ(timeParametrize(poly({Vec3(0, 0, 0), Vec3(NAN, 0, 0)}), lim).status,
            Status::kInvalidInput);
  EXPECT_EQ(timeParametrize(poly({Vec3(0, 0, 0), Vec3(1, 0, 0)}), limits(0.0, 2.0)).status,
            Status::kInvalidInput);
  TimeParametrizationParams bad;
  bad.corner_mode = "round";
  EXPECT_EQ(timeParametrize(poly({Vec3(0, 0, 0), Vec3(1, 0, 0)}), lim, bad).status,
            Status::kInvalidInput);
  // Single point (or all duplicates): one sample at rest at t = 0.
  auto one = timeParametrize(poly({Vec3(1, 2, 3), Vec3(1, 2, 3)}), lim);
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one.value.size(), 1u);
  EXPECT_EQ(one.value.times[0], 0.0);
  EXPECT_EQ(one.value.velocities[0], Vec3::Zero());
  EXPECT_EQ(one.value.positions[0], Vec3(1, 2, 3));
  // Duplicated interior points are merged, not divided by zero.
  auto dup =
      timeParametrize(poly({Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(2, 0, 0), Vec3(2, 2, 0)}), lim);
  ASSERT_TRUE(dup.ok());
  for (size_t i = 0; i < dup.value.size(); ++i) ASSERT_TRUE(dup.value.velocities[i].allFinite());
}
