// Mixer, reference generation and the SO(3) controller.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/control/reference.h"
#include "quadplan/control/so3_controller.h"
#include "quadplan/core/rng.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/dynamics/flatness.h"

using namespace quadplan;


TEST(Mixer, UnsaturatedRoundTripBothLayouts) {
  for (const char* layout : {"x", "+"}) {
    VehicleModel vp;
    vp.layout = layout;
    Mixer mixer(vp);
    Rng rng(7);
    for (int i = 0; i < 200; ++i) {
      const double F = rng.uniform(0.6, 1.4) * vp.weight();
      const Vec3 M(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.01, 0.01));
      const MixResult r = mixer.mix(F, M);
      ASSERT_FALSE(r.saturated) << layout << " F " << F << " M " << M.transpose();
      const Vec4 w = mixer.wrench(r.rpm);
      EXPECT_NEAR(w(0), F, 1e-9);
      EXPECT_LT((w.tail<3>() - M).norm(), 1e-12);
      EXPECT_NEAR(r.thrust, F, 1e-9);
    }
    // Hover thrust splits evenly at the hover speed.
    const MixResult h = mixer.mix(vp.weight(), Vec3::Zero());
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(h.rpm(i), vp.hoverRpm(), 1e-6);
  }
}

TEST(Mixer, SaturationKeepsThrustThenRollPitchThenYaw) {
  VehicleModel vp;
  Mixer mixer(vp);
  const double f_max = vp.maxRotorThrust(), f_min = vp.minRotorThrust();
  // Near full thrust a large roll/pitch request is scaled along its direction, thrust kept.
  const double F = 0.9 * vp.maxTotalThrust();
  const Vec3 M(0.5, -0.3, 0.05);
  MixResult r = mixer.mix(F, M);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.thrust, F, 1e-9);
  EXPECT_LE(r.thrusts.maxCoeff(), f_max + 1e-12);
  EXPECT_GE(r.thrusts.minCoeff(), f_min - 1e-12);
  EXPECT_LT(r.moment.head<2>().norm(), M.head<2>().norm());
  EXPECT_NEAR(r.moment.head<2>().normalized().dot(M.head<2>().normalized()), 1.0, 1e-12);
  EXPECT_GE(r.moment.z(), 0.0);  // yaw gets only what roll/pitch left
  EXPECT_LT(r.moment.z(), M.z());
  EXPECT_NEAR(r.rpm.maxCoeff(), vp.rpm_max, 1e-6);
  // A feasible roll with an infeasible yaw: roll exact, yaw reduced.
  const Vec3 M2(0.2, 0.0, 0.5);
  r = mixer.mix(vp.weight(), M2);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.thrust, vp.weight(), 1e-9);
  EXPECT_NEAR(r.moment.x(), 0.2, 1e-12);
  EXPECT_GT(r.moment.z(), 0.0);
  EXPECT_LT(r.moment.z(), 0.5);
  // Thrust beyond the limits is clamped; NaN input gives idle, never NaN output.
  r = mixer.mix(2.0 * vp.maxTotalThrust(), Vec3::Zero());
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.thrust, vp.maxTotalThrust(), 1e-9);
  r = mixer.mix(NAN, Vec3(NAN, 0, 0));
  EXPECT_TRUE(r.rpm.allFinite());
  EXPECT_NEAR(r.rpm.minCoeff(), vp.rpm_min, 1e-6);
}

TEST(Reference, QuinticMatchesBoundaryConditions) {
  State a, b;
  a.pos = Vec3(1, 2, 3);
  a.vel = Vec3(0.5, -1, 0);
  a.acc = Vec3(0, 0.3, -2);
  b.pos = Vec3(-1, 0, 4);
  b.vel = Vec3(1, 1, 1);
  b.acc = Vec3(-0.5, 0, 0.7);
  const double T = 1.7;
  Trajectory traj({T}, {hermiteQuintic(a.pos, a.vel, a.acc, b.pos, b.vel, b.acc, T)});
  EXPECT_LT((traj.evaluate(0, 0) - a.pos).norm(), 1e-12);
  EXPECT_LT((traj.evaluate(0, 1) - a.vel).norm(), 1e-12);
  EXPECT_LT((traj.evaluate(0, 2) - a.acc).norm(), 1e-12);
  EXPECT_LT((traj.evaluate(T, 0) - b.pos).norm(), 1e-12);
  EXPECT_LT((traj.evaluate(T, 1) - b.vel).norm(), 1e-12);
  EXPECT_LT((traj.evaluate(T, 2) - b.acc).norm(), 1e-12);
}

TEST(Reference, HermiteAndSampling) {
  std::vector<State> states(3);
  for (int i = 0; i < 3; ++i) {
    states[i].t = 2.0 + i;  // shifted start: the trajectory starts at 0
    states[i].pos = Vec3(i, i * i, 0);
    states[i].vel = Vec3(1, 2 * i, 0);
  }
  auto r = quinticHermite(states);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.value.duration(), 2.0, 1e-12);
  EXPECT_LT((r.value.evaluate(1.0) - states[1].pos).norm(), 1e-12);
  EXPECT_LT((r.value.evaluate(1.0, 1) - states[1].vel).norm(), 1e-12);
  // Before the start and after the end the endpoints are held with zero derivatives.
  Reference after = sampleTrajectory(r.value, 5.0, 0.3);
  EXPECT_LT((after.pos - states[2].pos).norm(), 1e-12);
  EXPECT_EQ(after.vel.norm(), 0.0);
  EXPECT_EQ(after.yaw, 0.3);
  EXPECT_LT((sampleTrajectory(r.value, -1.0).pos - states[0].pos).norm(), 1e-12);
  // Bad input is a status, not a crash.
  states[2].t = states[1].t;
  EXPECT_EQ(quinticHermite(states).status, Status::kInvalidInput);
  EXPECT_EQ(quinticHermite({}).status, Status::kInvalidInput);
  EXPECT_FALSE(checkTrajectory(Trajectory()).empty());
  Trajectory::Coeffs c = Trajectory::Coeffs::Zero(3, 2);
  c(0, 1) = NAN;
  EXPECT_FALSE(checkTrajectory(Trajectory({1.0}, {c})).empty());
  EXPECT_FALSE(checkTrajectory(Trajectory({-1.0}, {Trajectory::Coeffs::Zero(3, 2)})).empty());
}

// One attitude convention: on the reference with zero error, the controller's desired attitude
// and feed-forward rates are the flatness map's (the one GCOPTER and the check use).
TEST(So3Controller, DesiredAttitudeAndRatesAreTheFlatnessMaps) {
  VehicleModel vp;
  vp.drag_coefficient = Vec3(0.1, 0.1, 0.05);
  So3Controller ctl(vp, TrackerParams());
  FlatnessMap flat(vp);
  for (double t : {0.0, 0.7, 1.9, 3.3}) {
    Reference r;
    r.pos = Vec3(std::sin(1.3 * t), std::cos(0.7 * t), 1.0 + 0.2 * std::sin(2 * t));
    r.vel = Vec3(1.3 * std::cos(1.3 * t), -0.7 * std::sin(0.7 * t), 0.4 * std::cos(2 * t));
    r.acc = Vec3(-1.69 * std::sin(1.3 * t), -0.49 * std::cos(0.7 * t), -0.8 * std::sin(2 * t));
    r.jerk = Vec3(-2.197 * std::cos(1.3 * t), 0.343 * std::sin(0.7 * t), -1.6 * std::cos(2 * t));
    r.yaw = 0.4 * t;
    r.yaw_rate = 0.4;
    const FlatState fs = flat.forward(r.vel, r.acc, r.jerk, r.yaw, r.yaw_rate);
    VehicleState s;
    s.pos = r.pos;
    s.vel = r.vel;
    s.att = fs.attitude();
    s.omega = fs.body_rate;
    const ControlOutput out = ctl.compute(s, r);
    EXPECT_LT(out.att_des.angularDistance(fs.attitude()), 1e-9) << "t " << t;
    EXPECT_LT((out.omega_des - fs.body_rate).norm(), 1e-9) << "t " << t;
    EXPECT_NEAR(out.thrust, fs.thrust, 1e-9) << "t " << t;
  }
}

TEST(So3Controller, HoverEquilibriumAndRestoringMoments) {
  VehicleModel vp;
  TrackerParams tp;
  So3Controller ctl(vp, tp);
  VehicleState s;
  s.pos = Vec3(0, 0, 1);
  Reference ref;
  ref.pos = s.pos;
  ControlOutput out = ctl.compute(s, ref);
  EXPECT_NEAR(out.thrust, vp.weight(), 1e-12);
  EXPECT_LT(out.moment.norm(), 1e-12);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.mix.rpm(i), vp.hoverRpm(), 1e-6);
  // Rolled right-side down (+roll) -> negative roll moment; yawed left -> negative yaw moment.
  s.att = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Vec3::UnitX()));
  out = ctl.compute(s, ref);
  EXPECT_LT(out.moment.x(), 0.0);
  EXPECT_NEAR(out.moment.x(), -tp.kR.x() * std::sin(0.2), 1e-9);  // e_R = sin(angle) axis
  s.att = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Vec3::UnitZ()));
  out = ctl.compute(s, ref);
  EXPECT_LT(out.moment.z(), 0.0);
  // Behind the reference: tilt forward (body z gets a +x component).
  s.att = Eigen::Quaterniond::Identity();
  s.pos = Vec3(-0.5, 0, 1);
  out = ctl.compute(s, ref);
  EXPECT_GT((out.att_des * Vec3::UnitZ()).x(), 0.0);
  // A huge error is clamped and tilt-limited, never NaN.
  s.pos = Vec3(-1e6, 0, 1);
  out = ctl.compute(s, ref);
  const double tilt = std::acos((out.att_des * Vec3::UnitZ()).z());
  EXPECT_LE(tilt, tp.max_tilt + 1e-12);
  EXPECT_TRUE(out.mix.rpm.allFinite());
}

TEST(TrackerParams, ConfigFileLoadsAndValidates) {
  auto tp = loadYamlFile<TrackerParams>(QP_SOURCE_DIR "/config/pipeline.yaml", "tracker");
  ASSERT_TRUE(tp.ok()) << tp.message;
  EXPECT_EQ(tp.value.kx, Vec3(6, 6, 8));
  EXPECT_EQ(tp.value.kOmega, Vec3(0.13, 0.13, 0.1));
  TrackerParams bad;
  bad.kR.y() = -1.0;
  EXPECT_FALSE(bad.validate().empty());
  bad = TrackerParams();
  bad.max_tilt = 2.0;
  EXPECT_FALSE(bad.validate().empty());
  bad = TrackerParams();
  bad.supervisor.land_speed = 0.0;
  EXPECT_FALSE(bad.validate().empty());
}
