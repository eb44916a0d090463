// Tracker mode logic: takeoff, go-to, trajectory, land, e-stop, refusals, completion.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/control/tracker.h"
#include "quadplan/sim/simulator.h"

using namespace quadplan;

namespace {

// Simulator with ground + tracker at 500 Hz on simulated time, as the nodes run them.
struct Rig {
  VehicleModel vp;
  TrackerParams tp;
  SimParams sp;
  Simulator sim;
  Tracker trk;
  explicit Rig(const Vec3& start = Vec3(1, 2, 0)) : sp(groundParams()), sim(vp, sp), trk(vp, tp) {
    SimState s;
    s.pos = start;
    sim.setState(s);
    tick();
  }
  static SimParams groundParams() {
    SimParams p;
    p.ground_enabled = true;
    return p;
  }
  VehicleState measured() const {
    const SimState& s = sim.state();
    return {s.pos, s.vel, s.att, s.omega};
  }
  void tick() {
    const TrackerOutput out = trk.update(sim.time(), measured());
    sim.setCommand(out.rpm, out.armed);
  }
  // Runs until the current command is done or `timeout` simulated seconds pass.
  bool runUntilDone(double timeout) {
    const double t_end = sim.time() + timeout;
    while (sim.time() < t_end) {
      sim.step();
      sim.step();
      tick();
      if (trk.report().command_done) return true;
    }
    return false;
  }
  void run(double seconds) {
    const int n = static_cast<int>(std::lround(seconds * 500));
    for (int i = 0; i < n; ++i) {
      sim.step();
      sim.step();
      tick();
    }
  }
};

}  // namespace

TEST(Tracker, FullMissionOnTheGround) {
  Rig rig;
  EXPECT_EQ(rig.trk.report().mode, TrackerMode::kIdle);
  EXPECT_FALSE(rig.trk.report().armed);
  // Not flying: go-to, trajectories and land are refused with a reason.
  EXPECT_EQ(rig.trk.goTo(Vec3(0, 0, 1), 0, 0).status, Status::kInvalidInput);
  EXPECT_EQ(rig.trk.land().status, Status::kInvalidInput);
  EXPECT_NE(rig.trk.report().message.find("not flying"), std::string::npos);

  auto id = rig.trk.takeoff(1.5);
  ASSERT_TRUE(id.ok()) << id.message;
  EXPECT_EQ(id.value, 1u);
  EXPECT_EQ(rig.trk.takeoff(1.0).status, Status::kInvalidInput);  // already armed
  ASSERT_TRUE(rig.runUntilDone(20.0));
  EXPECT_EQ(rig.trk.report().mode, TrackerMode::kHover);
  EXPECT_LT((rig.sim.state().pos - Vec3(1, 2, 1.5)).norm(), 0.1);
  EXPECT_LT(rig.trk.report().tracking_error_max, 0.1);
  EXPECT_LT(rig.sim.maxImpactSpeed(), 1e-9);

  // Go-to with a yaw change.
  ASSERT_TRUE(rig.trk.goTo(Vec3(3, 1, 2), 1.0, 0.0).ok());
  ASSERT_TRUE(rig.runUntilDone(20.0));
  EXPECT_LT((rig.sim.state().pos - Vec3(3, 1, 2)).norm(), 0.1);
  const Vec3 fwd = rig.sim.state().att * Vec3::UnitX();
  EXPECT_NEAR(std::atan2(fwd.y(), fwd.x()), 1.0, 0.05);

  // A trajectory starting in the future: the hover point is held until then.
  State a;
  a.pos = Vec3(3, 1, 2);
  const Trajectory traj = minimumJerkMove(a, Vec3(4, 3, 1.5), 3.0);
  const double start = rig.sim.time() + 1.0;
  ASSERT_TRUE(rig.trk.followTrajectory(traj, start).ok());
  EXPECT_EQ(rig.trk.report().mode, TrackerMode::kTrajectory);
  rig.run(0.5);
  EXPECT_LT((rig.sim.state().pos - Vec3(3, 1, 2)).norm(), 0.02);
  ASSERT_TRUE(rig.runUntilDone(20.0));
  EXPECT_EQ(rig.trk.report().command, "trajectory");
  EXPECT_LT(rig.trk.report().tracking_error_mean, 0.05);
  EXPECT_LT((rig.sim.state().pos - Vec3(4, 3, 1.5)).norm(), 0.1);

  // Land: descends in place, disarms on touchdown.
  ASSERT_TRUE(rig.trk.land().ok());
  ASSERT_TRUE(rig.runUntilDone(30.0));
  EXPECT_EQ(rig.trk.report().mode, TrackerMode::kIdle);
  EXPECT_FALSE(rig.trk.report().armed);
  EXPECT_TRUE(rig.sim.onGround());
  EXPECT_LT(rig.sim.maxImpactSpeed(), 0.6);  // gentle touchdown at ~land_speed
  EXPECT_LT((rig.sim.state().pos.head<2>() - Eigen::Vector2d(4, 3)).norm(), 0.1);
  EXPECT_EQ(rig.trk.report().command_id, 4u);
}

TEST(Tracker, RefusesFarTrajectoriesAndBadInput) {
  Rig rig(Vec3(0, 0, 0));
  ASSERT_TRUE(rig.trk.takeoff(1.0).ok());
  ASSERT_TRUE(rig.runUntilDone(20.0));
  State a;
  a.pos = Vec3(2, 0, 1);  // 2 m away
  auto r = rig.trk.followTrajectory(minimumJerkMove(a, Vec3(3, 0, 1), 2.0), rig.sim.time());
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("starts"), std::string::npos) << r.message;
  EXPECT_EQ(rig.trk.report().mode, TrackerMode::kHover);  // unchanged
  EXPECT_EQ(rig.trk.followTrajectory(Trajectory(), 0.0).status, Status::kInvalidInput);
  EXPECT_EQ(rig.trk.goTo(Vec3(NAN, 0, 1), 0, 0).status, Status::kInvalidInput);
  // Joining a trajectory midway is allowed when the vehicle is near the joining point.
  a.pos = Vec3(-1, 0, 1);
  const Trajectory through = minimumJerkMove(a, Vec3(1, 0, 1), 4.0);  // passes x=0 at 2 s
  r = rig.trk.followTrajectory(through, rig.sim.time() - 2.0);
  EXPECT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(rig.runUntilDone(20.0));
  EXPECT_LT((rig.sim.state().pos - Vec3(1, 0, 1)).norm(), 0.1);
}

TEST(Tracker, EstopCutsTheMotors) {
  Rig rig(Vec3(0, 0, 0));
  ASSERT_TRUE(rig.trk.takeoff(2.0).ok());
  ASSERT_TRUE(rig.runUntilDone(20.0));
  rig.trk.estop();
  EXPECT_FALSE(rig.trk.report().armed);
  EXPECT_EQ(rig.trk.report().mode, TrackerMode::kEstop);
  rig.run(2.0);
  EXPECT_TRUE(rig.sim.onGround());
  EXPECT_GT(rig.sim.maxImpactSpeed(), rig.sim.params().ground_crash_speed);  // it fell
  EXPECT_LT(rig.sim.state().rpm.maxCoeff(), 100.0);
  // From e-stop a new takeoff is accepted.
  EXPECT_TRUE(rig.trk.takeoff(1.0).ok());
}

TEST(Tracker, HoverArmsInTheAir) {
  // A vehicle teleported into the air, disarmed: hover arms and holds where it is.
  VehicleModel vp;
  Simulator sim(vp, SimParams());
  SimState s;
  s.pos = Vec3(0, 0, 5);
  s.rpm = Vec4::Constant(vp.hoverRpm());
  sim.setState(s);
  Tracker trk(vp, TrackerParams());
  EXPECT_EQ(trk.hover().status, Status::kInvalidInput);  // no state yet
  trk.update(0.0, {s.pos, s.vel, s.att, s.omega});
  ASSERT_TRUE(trk.hover().ok());
  EXPECT_TRUE(trk.report().command_done);
  for (int k = 0; k < 2500; ++k) {
    const SimState& c = sim.state();
    const TrackerOutput out = trk.update(sim.time(), {c.pos, c.vel, c.att, c.omega});
    sim.setCommand(out.rpm, out.armed);
    sim.step();
    sim.step();
  }
  EXPECT_LT((sim.state().pos - s.pos).norm(), 1e-3);
}
