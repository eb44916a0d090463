// The independent validation (module verify) on hand-made clouds whose answer is known, and
// its agreement with the check on the quantities both compute.
#include <gtest/gtest.h>

#include "test_util.h"

#include <algorithm>
#include <cmath>

#include "quadplan/check/trajectory_check.h"
#include "quadplan/verify/verify.h"

using namespace quadplan;

namespace {

// Constant velocity from a to b in T seconds (zero acceleration: hover thrust, no tilt).
Trajectory constantVelocity(const Vec3& a, const Vec3& b, double T) {
  Trajectory::Coeffs c(3, 2);
  c.col(0) = a;
  c.col(1) = (b - a) / T;
  return Trajectory({T}, {c});
}

using testing_util::restToRest;

// Limits from the check's defaults and the vehicle model (one statement of them).
VerifyLimits limitsOf(const TrajectoryLimits& t, double relative_tol = 0.05,
                      const VehicleModel& vehicle = VehicleModel()) {
  VerifyLimits L;
  L.v_max = t.v_max;
  L.a_max = t.a_max;
  L.check_acceleration = t.check_acceleration;
  L.thrust_min = std::max(t.thrust_min_floor, vehicle.minTotalThrust());
  L.thrust_max = vehicle.maxTotalThrust();
  L.body_rate_max = t.body_rate_max;
  L.tilt_max = t.tilt_max;
  L.relative_tol = relative_tol;
  L.mass = vehicle.mass;
  L.gravity = vehicle.gravity;
  return L;
}

struct VerifyCase {
  std::unique_ptr<RawPointIndex> index;
  VerifyTarget target;
  VerifyLimits limits = limitsOf(TrajectoryLimits());
  VerifyParams params;
  explicit VerifyCase(std::vector<Vec3> pts) : index(std::make_unique<RawPointIndex>(std::move(pts))) {
    target.points = index.get();
    target.robot_radius = 0.2;
    target.bounds = {Vec3(-1, -2, 0), Vec3(5, 2, 3)};
  }
  VerifyReport run(const Trajectory& t) const {
    return verifyTrajectory(t, target, limits, params);
  }
};

}  // namespace

TEST(Verify, KdTreeNearestIsExact) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 500; ++i)
    pts.emplace_back(std::sin(i * 1.3) * 3, std::cos(i * 0.7) * 2, std::fmod(i * 0.37, 3.0));
  pts.emplace_back(NAN, 0, 0);  // dropped
  const RawPointIndex index(pts);
  EXPECT_EQ(index.size(), 500u);
  for (int k = 0; k < 50; ++k) {
    const Vec3 q(std::cos(k * 2.1) * 3, std::sin(k * 1.1) * 2, std::fmod(k * 0.61, 3.0));
    double brute = INFINITY;
    for (size_t i = 0; i < 500; ++i) brute = std::min(brute, (pts[i] - q).norm());
    EXPECT_NEAR(index.nearest(q), brute, 1e-12);
  }
  EXPECT_TRUE(std::isinf(RawPointIndex({}).nearest(Vec3::Zero())));
}

TEST(Verify, PointAt019FailsAt021Passes) {
  const Trajectory t = constantVelocity(Vec3(0, 0, 1), Vec3(4, 0, 1), 4.0);  // 1 m/s
  for (double y : {0.19, 0.21}) {
    // Off a sample (x = 2.0037), so the densification bound is what decides.
    const VerifyCase s({Vec3(2.0037, y, 1.0)});
    const VerifyReport r = s.run(t);
    EXPECT_EQ(r.ok, y > 0.2) << y << ": " << r.message;
    if (y < 0.2) EXPECT_EQ(r.failed, "clearance");
    EXPECT_LE(r.min_clearance, y + 1e-12);
    EXPECT_GE(r.min_clearance, y - 0.005 - 1e-12);  // at most half an arc step conservative
    EXPECT_LE(r.max_arc_step, s.params.max_arc_step + 1e-12);
    EXPECT_GE(r.samples, 400);  // 4 m at <= 1 cm
  }
}

TEST(Verify, DensifiedToACentimetreAtSpeed) {
  // 6 m/s: a 2 ms step would leave 12 mm between samples; the arc bound makes it 1 cm, and a
  // point 0.19 m from the path between two samples is caught (the speed fails too).
  const Trajectory t = constantVelocity(Vec3(0, 0, 1), Vec3(24, 0, 1), 4.0);
  VerifyCase s({Vec3(12.0047, 0.19, 1.0)});
  s.target.bounds = {Vec3(-1, -2, 0), Vec3(26, 2, 3)};
  const VerifyReport r = s.run(t);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failed, "clearance");
  EXPECT_NE(r.message.find("speed"), std::string::npos) << r.message;
  EXPECT_LE(r.max_arc_step, 0.01 + 1e-12);
  EXPECT_GE(r.samples, 2400);
  EXPECT_GT(r.max_arc_step, 0.0099);
}

TEST(Verify, FloorIsAnObstacle) {
  const VerifyCase s({});
  for (double z : {0.19, 0.21}) {
    const VerifyReport r = s.run(constantVelocity(Vec3(0, 0, z), Vec3(4, 0, z), 4.0));
    EXPECT_EQ(r.ok, z > 0.2) << z << ": " << r.message;
    if (z < 0.2) EXPECT_EQ(r.failed, "floor");
    EXPECT_LE(r.min_floor_clearance, z + 1e-12);  // a bound: at most half an arc step lower
    EXPECT_GE(r.min_floor_clearance, z - 0.005);
  }
  // A dip to the floor in the middle of a piece is caught.
  const Trajectory dip = restToRest(Vec3(0, 0, 1), Vec3(4, 0, 0.15), 4.0);
  EXPECT_EQ(s.run(dip).failed, "floor");
  // Sides and top bound the centre only.
  const VerifyReport top = s.run(constantVelocity(Vec3(0, 0, 2.9), Vec3(4, 0, 3.1), 4.0));
  EXPECT_EQ(top.failed, "bounds");
}

TEST(Verify, LimitsFromTheDerivatives) {
  const VerifyCase s({});
  // Too fast.
  VerifyReport r = s.run(constantVelocity(Vec3(0, 0, 1), Vec3(4, 0, 1), 1.0));  // 4 m/s
  EXPECT_EQ(r.failed, "speed");
  EXPECT_NEAR(r.max_speed, 4.0, 1e-9);
  // Hover thrust at constant velocity, no tilt.
  r = s.run(constantVelocity(Vec3(0, 0, 1), Vec3(4, 0, 1), 4.0));
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.max_thrust, 1.5 * 9.81, 1e-9);
  EXPECT_NEAR(r.max_tilt, 0.0, 1e-9);
  EXPECT_NEAR(r.max_body_rate, 0.0, 1e-6);
  // Constant horizontal acceleration of 20 m/s^2: tilt atan(20 / 9.81) = 1.115 rad > 1.1025
  // allowed; thrust 1.5 sqrt(400 + 9.81^2) = 33.4 N > 32.55 N allowed.
  Trajectory::Coeffs c = Trajectory::Coeffs::Zero(3, 3);
  c.col(0) = Vec3(0, 0, 1);
  c.col(2) = Vec3(10, 0, 0);
  VerifyCase wide({});
  wide.target.bounds = {Vec3(-1, -2, 0), Vec3(50, 2, 3)};
  wide.limits.v_max = 100;
  r = wide.run(Trajectory({0.5}, {c}));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failed, "thrust_max");
  EXPECT_NE(r.message.find("tilt"), std::string::npos) << r.message;
  EXPECT_NEAR(r.max_tilt, std::atan2(20.0, 9.81), 1e-9);
  EXPECT_NEAR(r.max_thrust, 1.5 * std::hypot(20.0, 9.81), 1e-9);
  // Acceleration, when asked for.
  wide.limits.check_acceleration = true;
  r = wide.run(Trajectory({0.5}, {c}));
  EXPECT_NE(r.message.find("acceleration 20"), std::string::npos) << r.message;
}

TEST(Verify, AgreesWithTheCheckOnLimits) {
  // A horizontal circle, radius 1.5 m at 1.2 rad/s, and a climbing quintic: two independent
  // computations of speed, thrust, tilt and body rate (yaw 0) must match.
  const double R = 1.5, w = 1.2, T = 5.0;
  // Circle via a degree-9 Taylor polynomial per 0.25 s piece (exact enough).
  std::vector<double> durs;
  std::vector<Trajectory::Coeffs> coeffs;
  for (double t0 = 0.0; t0 < T - 1e-9; t0 += 0.25) {
    Trajectory::Coeffs c = Trajectory::Coeffs::Zero(3, 10);
    double fact = 1.0;
    for (int k = 0; k < 10; ++k) {
      if (k > 0) fact *= k;
      const double ph = w * t0 + k * M_PI / 2.0;
      c.col(k) = Vec3(R * std::cos(ph), R * std::sin(ph), 0.0) * std::pow(w, k) / fact;
    }
    c(2, 0) = 1.5;
    durs.push_back(0.25);
    coeffs.push_back(c);
  }
  for (const Trajectory& t :
       {Trajectory(durs, coeffs), restToRest(Vec3(0, 0, 0.5), Vec3(3, 1, 2.5), 3.0)}) {
    VerifyCase s({});
    s.target.bounds = {Vec3(-3, -3, 0), Vec3(4, 3, 3)};
    const VerifyReport v = s.run(t);
    ASSERT_TRUE(v.ok) << v.message;
    CheckTarget ct;
    ct.start.pos = t.evaluate(0.0);
    ct.start.vel = t.evaluate(0.0, 1);
    ct.goal.pos = t.evaluate(t.duration());
    ct.goal.vel = t.evaluate(t.duration(), 1);
    const TrajectoryCheckReport c = checkTrajectory(t, ct, TrajectoryLimits(),
                                                    TrajectoryCheckParams());
    ASSERT_TRUE(c.ok) << c.message;
    EXPECT_NEAR(v.max_speed, c.find("speed")->worst, 1e-3);
    EXPECT_NEAR(v.max_thrust, c.find("thrust_max")->worst, 1e-3);
    EXPECT_NEAR(v.min_thrust, c.find("thrust_min")->worst, 1e-3);
    EXPECT_NEAR(v.max_tilt, c.find("tilt")->worst, 1e-4);
    EXPECT_NEAR(v.max_body_rate, c.find("body_rate")->worst, 2e-3);
    EXPECT_GT(v.max_body_rate, 0.05);
  }
}

TEST(Verify, BadInputIsAFailedVerdict) {
  VerifyCase s({});
  s.limits.mass = 0.0;
  EXPECT_EQ(s.run(constantVelocity(Vec3(0, 0, 1), Vec3(1, 0, 1), 1.0)).failed, "params");
  const VerifyCase ok({});
  Trajectory::Coeffs c = Trajectory::Coeffs::Zero(3, 2);
  c(0, 1) = NAN;
  EXPECT_EQ(ok.run(Trajectory({1.0}, {c})).failed, "finite");
  EXPECT_EQ(ok.run(Trajectory()).failed, "finite");
}

TEST(Verify, TrajectoryMustEndInsideTheGoalRegion) {
  VerifyCase c({});
  const Trajectory t = constantVelocity(Vec3(0, 0, 1), Vec3(4, 0, 1), 4.0);
  EXPECT_TRUE(c.run(t).ok);  // no goal given: the end is not checked
  c.target.check_goal = true;
  c.target.goal_tolerance = 1.0;
  c.target.goal_velocity = Vec3(1.0, 0.0, 0.0);  // t flies through its end at 1 m/s
  c.target.goal = Vec3(4.0, 0.99, 1.0);
  VerifyReport r = c.run(t);
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.goal_distance, 0.99, 1e-12);
  c.target.goal = Vec3(4.0, 1.01, 1.0);  // 1.01 m from the end
  r = c.run(t);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failed, "goal");
  EXPECT_NEAR(r.goal_distance, 1.01, 1e-12);
  c.target.goal = Vec3(NAN, 0, 1);
  EXPECT_EQ(c.run(t).failed, "params");
}

TEST(Verify, TrajectoryMustEndAtTheRequestedVelocityOrAtRest) {
  VerifyCase c({});
  const Trajectory t = constantVelocity(Vec3(0, 0, 1), Vec3(4, 0, 1), 4.0);  // ends at 1 m/s
  c.target.check_goal = true;
  c.target.goal_tolerance = 1.0;
  c.target.goal = Vec3(4.0, 0.0, 1.0);
  VerifyReport r = c.run(t);  // asked to stop there
  EXPECT_EQ(r.failed, "goal_velocity");
  EXPECT_NEAR(r.goal_velocity_error, 1.0, 1e-12);
  c.target.goal_velocity = Vec3(0.95, 0.0, 0.0);  // within goal_velocity_tolerance 0.1
  r = c.run(t);
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.goal_velocity_error, 0.05, 1e-12);
  c.target.goal_velocity = Vec3(0.0, 1.0, 0.0);
  EXPECT_EQ(c.run(t).failed, "goal_velocity");
  // Stopping is always accepted.
  EXPECT_TRUE(c.run(testing_util::restToRest(Vec3(0, 0, 1), Vec3(4, 0, 1), 4.0)).ok);
  c.target.goal_velocity = Vec3(NAN, 0, 0);
  EXPECT_EQ(c.run(t).failed, "params");
}
