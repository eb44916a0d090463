// Simulator: integrator invariants and known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/core/yaml_params.h"
#include "quadplan/sim/simulator.h"

using namespace quadplan;

namespace {
VehicleModel freeSpace() {
  VehicleModel vp;
  vp.gravity = 0.0;
  return vp;
}
}  // namespace

TEST(Simulator, RotorsOffZeroGravityConservesEnergyAndMomentum) {
  Simulator sim(freeSpace(), SimParams());
  SimState s;
  s.pos = Vec3(1.0, -2.0, 3.0);
  s.vel = Vec3(0.7, -0.3, 0.2);
  // Spinning near the intermediate axis (x: 6.3e-3 < 6.7e-3 < 7.0e-3), which is unstable:
  // the body tumbles, the hardest case for the rotational dynamics.
  s.omega = Vec3(6.0, 0.3, -0.4);
  s.att = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()));
  sim.setState(s);
  sim.setCommand(Vec4::Zero(), false);
  const double e0 = sim.kineticEnergy();
  const Vec3 L0 = sim.angularMomentumWorld();
  double max_e = 0.0, max_l = 0.0, max_q = 0.0;
  for (int k = 0; k < 10000; ++k) {  // 10 s at 1 kHz
    sim.step();
    max_e = std::max(max_e, std::abs(sim.kineticEnergy() - e0) / e0);
    max_l = std::max(max_l, (sim.angularMomentumWorld() - L0).norm() / L0.norm());
    max_q = std::max(max_q, std::abs(sim.state().att.norm() - 1.0));
  }
  EXPECT_LT(max_e, 1e-9);
  EXPECT_LT(max_l, 1e-9);
  EXPECT_LT(max_q, 1e-12);
  EXPECT_NEAR(sim.time(), 10.0, 1e-9);
  // Translation is uniform: RK4 is exact for it.
  EXPECT_LT((sim.state().pos - (s.pos + 10.0 * s.vel)).norm(), 1e-9);
  // The body really tumbled (the test is not trivially satisfied).
  EXPECT_GT((sim.state().omega - s.omega).norm(), 1.0);
}

TEST(Simulator, FreeFallIsExact) {
  VehicleModel vp;
  Simulator sim(vp, SimParams());
  SimState s;
  s.pos = Vec3(0, 0, 100);
  sim.setState(s);
  sim.setCommand(Vec4::Zero(), false);
  sim.advance(2.0);
  EXPECT_NEAR(sim.state().pos.z(), 100.0 - 0.5 * vp.gravity * 4.0, 1e-9);
  EXPECT_NEAR(sim.state().vel.z(), -2.0 * vp.gravity, 1e-9);
}

TEST(Simulator, HoverRpmIsAnEquilibrium) {
  VehicleModel vp;
  EXPECT_NEAR(vp.hoverRpm(), 11830.0, 5.0);  // GUIDE §5: ~11 830 (exactly 11 826.9)
  for (const char* layout : {"x", "+"}) {
    vp.layout = layout;
    Simulator sim(vp, SimParams());
    SimState s;
    s.pos = Vec3(0, 0, 1);
    s.rpm = Vec4::Constant(vp.hoverRpm());
    sim.setState(s);
    sim.setCommand(s.rpm, true);
    sim.advance(10.0);
    EXPECT_LT((sim.state().pos - s.pos).norm(), 1e-9) << layout;
    EXPECT_LT(sim.state().omega.norm(), 1e-12) << layout;
  }
}

TEST(Simulator, RotorsFollowFirstOrderLag) {
  VehicleModel vp;
  Simulator sim(vp, SimParams());
  SimState s;
  s.rpm = Vec4::Constant(5000.0);
  sim.setState(s);
  sim.setCommand(Vec4(9000, 12000, 15000, 30000), true);  // the last one is clamped
  sim.advance(0.1);
  const Vec4 target(9000, 12000, 15000, vp.rpm_max);
  const double decay = std::exp(-0.1 / vp.motor_time_constant);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(sim.state().rpm(i), target(i) + (5000.0 - target(i)) * decay, 1e-6 * target(i));
  // Disarmed: rotors spin down towards 0, below rpm_min.
  sim.setCommand(Vec4::Constant(10000), false);
  sim.advance(1.0);
  EXPECT_LT(sim.state().rpm.maxCoeff(), vp.rpm_min);
}

TEST(Simulator, SingleRotorMomentMatchesGeometry) {
  // x layout: rotor 0 front-left spinning counter-clockwise. Raising its speed rolls left side
  // up (+x), pitches nose up (-y) and yaws clockwise (-z, reaction of a CCW rotor).
  VehicleModel vp = freeSpace();
  Simulator sim(vp, SimParams());
  SimState s;
  s.rpm = Vec4(12000, 10000, 10000, 10000);
  sim.setState(s);
  sim.setCommand(s.rpm, true);
  const double df = vp.thrust_coefficient * (12000.0 * 12000.0 - 10000.0 * 10000.0);
  const double arm = vp.arm_length / std::sqrt(2.0);
  const Vec4 w = sim.wrench();
  EXPECT_NEAR(w(1), df * arm, 1e-12);
  EXPECT_NEAR(w(2), -df * arm, 1e-12);
  EXPECT_NEAR(w(3), -df * vp.moment_coefficient / vp.thrust_coefficient, 1e-12);
  sim.step();
  const Vec3 alpha = sim.state().omega / sim.dt();
  EXPECT_NEAR(alpha.x(), w(1) / vp.inertia.x(), 1e-3 * std::abs(alpha.x()));
  EXPECT_NEAR(alpha.y(), w(2) / vp.inertia.y(), 1e-3 * std::abs(alpha.y()));
  EXPECT_NEAR(alpha.z(), w(3) / vp.inertia.z(), 1e-3 * std::abs(alpha.z()));
}

TEST(Simulator, LinearDragDecaysExponentially) {
  VehicleModel vp = freeSpace();
  vp.drag_coefficient = Vec3(0.3, 0.3, 0.3);
  Simulator sim(vp, SimParams());
  SimState s;
  s.vel = Vec3(2.0, -1.0, 0.5);
  s.att = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3::UnitZ()));
  sim.setState(s);
  sim.setCommand(Vec4::Zero(), false);
  sim.advance(3.0);
  const Vec3 expected = s.vel * std::exp(-0.3 / vp.mass * 3.0);
  EXPECT_LT((sim.state().vel - expected).norm(), 1e-9);
}

TEST(Simulator, GroundStopsAFallAndRecordsTheImpact) {
  VehicleModel vp;
  SimParams sp;
  sp.ground_enabled = true;
  Simulator sim(vp, sp);
  SimState s;
  s.pos = Vec3(0, 0, 1.0);
  sim.setState(s);
  sim.setCommand(Vec4::Zero(), false);
  sim.advance(2.0);
  EXPECT_TRUE(sim.onGround());
  EXPECT_DOUBLE_EQ(sim.state().pos.z(), 0.0);
  EXPECT_EQ(sim.state().vel.norm(), 0.0);
  EXPECT_NEAR(sim.maxImpactSpeed(), std::sqrt(2.0 * vp.gravity * 1.0), 0.02);
  // Thrust above the weight lifts it off again.
  sim.setCommand(Vec4::Constant(1.2 * vp.hoverRpm()), true);
  sim.advance(1.0);
  EXPECT_FALSE(sim.onGround());
  EXPECT_GT(sim.state().pos.z(), 0.1);
}

TEST(Simulator, NonFiniteCommandsAreReplaced) {
  VehicleModel vp;
  Simulator sim(vp, SimParams());
  sim.setCommand(Vec4(NAN, 1e4, INFINITY, 1e4), true);
  EXPECT_EQ(sim.invalidCommands(), 2);
  EXPECT_DOUBLE_EQ(sim.command()(0), vp.rpm_min);
  sim.advance(0.5);
  EXPECT_TRUE(sim.state().pos.allFinite());
}

TEST(VehicleModel, ConfigFileHoversAndValidates) {
  auto vp = loadYamlFile<VehicleModel>(QP_SOURCE_DIR "/config/pipeline.yaml", "vehicle");
  ASSERT_TRUE(vp.ok()) << vp.message;
  EXPECT_NEAR(vp.value.hoverRpm(), 11830.0, 5.0);
  EXPECT_NEAR(vp.value.maxTotalThrust(), 30.75, 0.05);  // "about 31 N"
  EXPECT_GT(vp.value.maxTotalThrust(), 2.0 * vp.value.weight());
  auto sp = loadYamlFile<SimParams>(QP_SOURCE_DIR "/config/simulator.yaml", "simulator");
  ASSERT_TRUE(sp.ok()) << sp.message;
  EXPECT_DOUBLE_EQ(sp.value.rate, 1000.0);
}

TEST(VehicleModel, RejectsAVehicleThatCannotHover) {
  VehicleModel vp;
  vp.rpm_max = 9000.0;  // 4 k_f 9000^2 = 8.5 N < 14.7 N
  EXPECT_NE(vp.validate().find("cannot hover"), std::string::npos) << vp.validate();
  vp = VehicleModel();
  vp.layout = "h";
  EXPECT_FALSE(vp.validate().empty());
  vp = VehicleModel();
  vp.mass = NAN;
  EXPECT_FALSE(vp.validate().empty());
  EXPECT_TRUE(VehicleModel().validate().empty());
}
