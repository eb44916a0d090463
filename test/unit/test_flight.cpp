// Closed-loop flights: hover, steps, figure-eight tracking, saturation, collisions, metrics.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/control/reference.h"
#include "quadplan/control/tracker.h"
#include "quadplan/core/rng.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/eval/flight.h"
#include "quadplan/sim/simulator.h"
#include "flight_util.h"
#include "test_util.h"

using namespace quadplan;
using testing_util::figureEight;
using testing_util::idealFlight;

namespace {

Trajectory constantPoint(const Vec3& p, double duration) {
  Trajectory::Coeffs c = Trajectory::Coeffs::Zero(3, 1);
  c.col(0) = p;
  return Trajectory({duration}, {c});
}

Trajectory line(const Vec3& a, const Vec3& b, double duration) {
  State s;
  s.pos = a;
  return minimumJerkMove(s, b, duration);
}

VehicleState measure(const SimState& s) { return {s.pos, s.vel, s.att, s.omega}; }

// Closed loop with the bare controller and a fixed reference (a true step, no feed-forward).
struct StepResponse {
  double peak = -1e9;      // largest displacement along the step axis [m]
  double settle_time = 0;  // last time outside the +-2 % band [s]
  double final_error = 0;  // [m]
  double max_tilt = 0;     // [rad]
  bool finite = true;
  double min_rpm = 1e9, max_rpm = 0;
  int saturated_steps = 0;  // control steps where the mixer could not meet the request
};
StepResponse stepResponse(const VehicleModel& vp, const TrackerParams& tp, const SimState& s0,
                          const Vec3& target, double duration) {
  Simulator sim(vp, SimParams());
  sim.setState(s0);
  So3Controller ctl(vp, tp);
  Reference ref;
  ref.pos = target;
  const Vec3 dir = (target - s0.pos).normalized();
  const double mag = (target - s0.pos).norm();
  StepResponse r;
  const int n = static_cast<int>(duration * 1000);
  for (int k = 0; k < n; ++k) {
    if (k % 2 == 0) {
      const ControlOutput out = ctl.compute(measure(sim.state()), ref);
      sim.setCommand(out.mix.rpm, true);
      r.saturated_steps += out.mix.saturated;
    }
    sim.step();
    const SimState& s = sim.state();
    if (!s.pos.allFinite() || !s.att.coeffs().allFinite()) {
      r.finite = false;
      return r;
    }
    const double p = (s.pos - s0.pos).dot(dir);
    r.peak = std::max(r.peak, p);
    if ((s.pos - target).norm() > 0.02 * mag) r.settle_time = sim.time();
    r.max_tilt =
        std::max(r.max_tilt, std::acos(std::clamp((s.att * Vec3::UnitZ()).z(), -1.0, 1.0)));
    r.min_rpm = std::min(r.min_rpm, s.rpm.minCoeff());
    r.max_rpm = std::max(r.max_rpm, s.rpm.maxCoeff());
  }
  r.final_error = (sim.state().pos - target).norm();
  return r;
}

SimState hoverAt(const Vec3& p, const VehicleModel& vp) {
  SimState s;
  s.pos = p;
  s.rpm = Vec4::Constant(vp.hoverRpm());
  return s;
}

}  // namespace

TEST(Flight, HoverHoldsPositionAtHoverEnergy) {
  VehicleModel vp;
  auto r = flyTrajectory(constantPoint(Vec3(1, 2, 1.5), 10.0), nullptr, vp, TrackerParams(),
                         idealFlight());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(r.value.tracking_error_max, 0.01);
  EXPECT_NEAR(r.value.energy_rpm3 / std::pow(vp.hoverRpm(), 3), 1.0, 0.01);
  EXPECT_FALSE(r.value.crashed);
  EXPECT_TRUE(r.value.reached_goal);
  EXPECT_DOUBLE_EQ(r.value.duration, 0.0);  // starts inside the goal region
  EXPECT_NEAR(r.value.flight_time, 12.0, 1e-9);
}

TEST(Flight, HoverRecoversFromAPerturbedStartAndSettles) {
  // Off by 0.5 m, tilted 0.5 rad, spinning, moving: after 5 s the error is < 1 cm and the
  // rotors are back at the analytic hover speed (mean rpm^3 within 1 %).
  for (const char* layout : {"x", "+"}) {
    VehicleModel vp;
    vp.layout = layout;
    Simulator sim(vp, SimParams());
    SimState s0 = hoverAt(Vec3(0.3, -0.3, 1.8), vp);
    s0.att = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Vec3(1, 1, 0).normalized()));
    s0.omega = Vec3(1.0, -0.5, 0.8);
    s0.vel = Vec3(0.5, 0.2, -0.3);
    sim.setState(s0);
    Tracker trk(vp, TrackerParams());
    trk.update(0.0, measure(s0));
    ASSERT_TRUE(trk.hover().ok());
    // Hold the point the hover command would have held if we were there: (0, 0, 2).
    ASSERT_TRUE(trk.goTo(Vec3(0, 0, 2), 0.0, 0.01).ok());
    double err_max = 0.0, energy = 0.0;
    int n = 0;
    for (int k = 0; k < 10000; ++k) {
      if (k % 2 == 0) {
        const TrackerOutput out = trk.update(sim.time(), measure(sim.state()));
        sim.setCommand(out.rpm, out.armed);
      }
      sim.step();
      if (sim.time() >= 5.0) {
        err_max = std::max(err_max, (sim.state().pos - Vec3(0, 0, 2)).norm());
        energy += sim.state().rpm.array().cube().mean();
        ++n;
      }
    }
    EXPECT_LT(err_max, 0.01) << layout;
    EXPECT_NEAR(energy / n / std::pow(vp.hoverRpm(), 3), 1.0, 0.01) << layout;
    EXPECT_TRUE(trk.report().command_done);
    EXPECT_EQ(trk.report().mode, TrackerMode::kHover);
  }
}

TEST(Flight, PositionStepSettlesWithBoundedOvershoot) {
  // A 1 m reference step (no feed-forward). The position loop alone (kx 6, kv 3) is a
  // second-order system with damping 0.61, i.e. 8.9 % overshoot; rotor lag and the attitude
  // loop add a few percent. Bound: overshoot < 15 % of the step, inside +-2 cm within 3 s.
  VehicleModel vp;
  TrackerParams tp;
  for (const Vec3& step : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
    const SimState s0 = hoverAt(Vec3(0, 0, 2), vp);
    const StepResponse r = stepResponse(vp, tp, s0, s0.pos + step, 8.0);
    ASSERT_TRUE(r.finite);
    EXPECT_LT(r.peak - 1.0, 0.15) << step.transpose();
    EXPECT_GT(r.peak - 1.0, 0.0) << "an underdamped loop overshoots a little";
    EXPECT_LT(r.settle_time, 3.0) << step.transpose();
    EXPECT_LT(r.final_error, 1e-4) << step.transpose();
  }
}

TEST(Flight, RotorSaturationDoesNotDiverge) {
  // Steps far beyond the thrust limit (10 m up / down / sideways / diagonal). Three set-ups:
  // the defaults (tilt limit and thrust ceiling keep the mixer mostly unsaturated), pure
  // thrust priority (max_thrust_ratio 1: the mixer saturates), and a heavy vehicle with
  // thrust/weight 1.4 (saturates constantly). The vehicle must stay finite, with rotor
  // speeds inside the limits, and converge.
  struct Setup {
    const char* name;
    double mass, max_thrust_ratio;
    bool must_saturate;
  };
  for (const Setup& su :
       {Setup{"default", 1.5, 0.9, false}, Setup{"thrust-priority", 1.5, 1.0, true},
        Setup{"heavy", 2.2, 0.9, true}}) {
    VehicleModel vp;
    vp.mass = su.mass;
    TrackerParams tp;
    tp.max_thrust_ratio = su.max_thrust_ratio;
    const SimState s0 = hoverAt(Vec3(0, 0, 20), vp);
    int saturated = 0;
    for (const Vec3& step : {Vec3(10, 0, 0), Vec3(0, 0, 10), Vec3(0, 0, -10), Vec3(7, -7, 7)}) {
      const StepResponse r = stepResponse(vp, tp, s0, s0.pos + step, 20.0);
      ASSERT_TRUE(r.finite) << su.name << " " << step.transpose();
      EXPECT_LT(r.final_error, 0.01) << su.name << " " << step.transpose();
      EXPECT_GE(r.min_rpm, vp.rpm_min - 1e-6);
      EXPECT_LE(r.max_rpm, vp.rpm_max + 1e-6);
      // With thrust/weight 1.4 braking a 4 m/s descent takes metres: bound the overshoot of
      // the well-powered vehicle only.
      if (su.mass < 2.0) {
        EXPECT_LT(r.peak - step.norm(), 0.3 * step.norm()) << su.name << " " << step.transpose();
      }
      saturated += r.saturated_steps;
    }
    if (su.must_saturate) {
      EXPECT_GT(saturated, 100) << su.name << ": the mixer must saturate";
    }
  }
}

TEST(Flight, RecoversFromNearlyInverted) {
  // 150 degree roll, spinning: the thrust floor keeps moment authority, the thrust ceiling
  // keeps it near full thrust; the vehicle rights itself and returns to the hover point.
  VehicleModel vp;
  TrackerParams tp;
  SimState s0 = hoverAt(Vec3(0, 0, 20), vp);
  s0.att = Eigen::Quaterniond(Eigen::AngleAxisd(2.6, Vec3::UnitX()));
  s0.omega = Vec3(3.0, 0.0, 1.0);
  const StepResponse r = stepResponse(vp, tp, s0, s0.pos, 10.0);
  ASSERT_TRUE(r.finite);
  EXPECT_LT(r.final_error, 0.01);
  EXPECT_GT(r.saturated_steps, 20);
}

TEST(Flight, FigureEightAt3mps) {
  for (const char* layout : {"x", "+"}) {
    VehicleModel vp;
    vp.layout = layout;
    const Trajectory traj = figureEight(3.0, 1);
    // Sanity of the reference itself: peak speed 3 m/s.
    double vmax = 0.0;
    for (double t = 0; t < traj.duration(); t += 0.01)
      vmax = std::max(vmax, traj.evaluate(t, 1).norm());
    ASSERT_NEAR(vmax, 3.0, 0.01);
    auto r = flyTrajectory(traj, nullptr, vp, TrackerParams(), idealFlight());
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT(r.value.tracking_error_mean, 0.05) << layout;
    EXPECT_LT(r.value.tracking_error_max, 0.10) << layout;
    EXPECT_FALSE(r.value.crashed);
    EXPECT_TRUE(r.value.reached_goal);
    // More energy than hover (it has to accelerate), not absurdly more.
    const double hover3 = std::pow(vp.hoverRpm(), 3);
    EXPECT_GT(r.value.energy_rpm3, hover3);
    EXPECT_LT(r.value.energy_rpm3, 1.3 * hover3);
    RecordProperty(std::string("fig8_mean_error_") + layout,
                   std::to_string(r.value.tracking_error_mean));
  }
}

TEST(Flight, JerkFeedForwardHelps) {
  TrackerParams with, without;
  without.jerk_feedforward = false;
  const Trajectory traj = figureEight(3.0, 1);
  auto a = flyTrajectory(traj, nullptr, VehicleModel(), with, idealFlight());
  auto b = flyTrajectory(traj, nullptr, VehicleModel(), without, idealFlight());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(a.value.tracking_error_mean, b.value.tracking_error_mean);
}

TEST(Flight, InfeasibleTrajectoryStaysFinite) {
  // 12 m/s figure-eight: accelerations beyond the thrust limit. Metrics must stay finite.
  TrackerParams no_check;  // the stability check would (rightly) end this flight at once
  no_check.stability_tilt = 0.0;
  no_check.stability_error = 0.0;
  auto r = flyTrajectory(figureEight(12.0, 1), nullptr, VehicleModel(), no_check,
                         idealFlight());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(std::isfinite(r.value.tracking_error_mean));
  EXPECT_TRUE(std::isfinite(r.value.energy_rpm3));
  EXPECT_GT(r.value.saturation_fraction, 0.0);
  EXPECT_GT(r.value.tracking_error_max, 0.1);
}

TEST(Flight, Deterministic) {
  const Trajectory traj = figureEight(3.0, 1);
  FlightOptions fo = idealFlight();
  fo.log_rate = 50.0;
  auto a = flyTrajectory(traj, nullptr, VehicleModel(), TrackerParams(), fo);
  auto b = flyTrajectory(traj, nullptr, VehicleModel(), TrackerParams(), fo);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.value.tracking_error_mean, b.value.tracking_error_mean);
  EXPECT_EQ(a.value.energy_rpm3, b.value.energy_rpm3);
  ASSERT_EQ(a.value.log.size(), b.value.log.size());
  EXPECT_EQ(a.value.log.back().pos, b.value.log.back().pos);
  EXPECT_NEAR(a.value.log.size(), (traj.duration() + fo.hover_after) * 50.0, 2.0);
}

TEST(Flight, GoalRegionAndDuration) {
  const Trajectory traj = line(Vec3(0, 0, 1), Vec3(6, 0, 1), 4.0);
  auto r = flyTrajectory(traj, nullptr, VehicleModel(), TrackerParams(), idealFlight());
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.value.reached_goal);
  // Minimum-jerk s(t) reaches 5/6 (1 m from the goal) at t/T ~ 0.73.
  EXPECT_GT(r.value.duration, 2.5);
  EXPECT_LT(r.value.duration, 3.3);
  const Vec3 far_goal(20, 0, 1);
  r = flyTrajectory(traj, nullptr, VehicleModel(), TrackerParams(), idealFlight(), &far_goal);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.value.reached_goal);
  EXPECT_NEAR(r.value.duration, r.value.flight_time, 1e-12);
}

TEST(Flight, CollisionsAgainstTheRawMap) {
  GridSpec spec;
  spec.origin = Vec3(0, 0, 0);
  spec.size = Vec3(10, 4, 3);
  spec.resolution = 0.1;
  auto grid = VoxelGrid::create(spec);
  ASSERT_TRUE(grid.ok());
  // A wall at x in [5.0, 5.1), y in [0, 2), all z: solid cubes, an obstacle point may lie
  // anywhere in them.
  for (int j = 0; j < 20; ++j)
    for (int k = 0; k < 30; ++k) grid.value.setOccupied(Vec3i(50, j, k));
  const VoxelGrid& map = grid.value;
  FlightOptions fo = idealFlight();
  // Through the wall: crash at x = 5.0 - 0.2.
  auto r = flyTrajectory(line(Vec3(1, 1, 1.5), Vec3(9, 1, 1.5), 5.0), &map, VehicleModel(),
                         TrackerParams(), fo);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.value.crashed);
  EXPECT_EQ(r.value.crash_reason, "collision with the map");
  EXPECT_NEAR(r.value.crash_position.x(), 4.8, 0.02);
  EXPECT_FALSE(r.value.reached_goal);
  // Passing the wall's end (y = 2.0) with 0.25 m clearance: safe; with 0.1 m: crash.
  r = flyTrajectory(line(Vec3(1, 2.25, 1.5), Vec3(9, 2.25, 1.5), 5.0), &map, VehicleModel(),
                    TrackerParams(), fo);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.value.crashed) << r.value.crash_reason;
  EXPECT_TRUE(r.value.reached_goal);
  r = flyTrajectory(line(Vec3(1, 2.10, 1.5), Vec3(9, 2.10, 1.5), 5.0), &map, VehicleModel(),
                    TrackerParams(), fo);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.value.crashed);
  // No map or check disabled: no crash.
  fo.check_collision = false;
  r = flyTrajectory(line(Vec3(1, 1, 1.5), Vec3(9, 1, 1.5), 5.0), &map, VehicleModel(),
                    TrackerParams(), fo);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.value.crashed);
  // 0.13 m past the wall's end: 0.18 m from the last voxel centres (y = 1.95) but 0.13 m
  // from the cube where a point may be: a crash.
  fo.check_collision = true;
  r = flyTrajectory(line(Vec3(1, 2.13, 1.5), Vec3(9, 2.13, 1.5), 5.0), &map, VehicleModel(),
                    TrackerParams(), fo);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.value.crashed);
  // The floor is an obstacle like any other: the sphere touching it is a crash, even without
  // obstacles and with the map check off; 0.25 m above it is safe.
  for (bool check : {true, false}) {
    fo.check_collision = check;
    r = flyTrajectory(line(Vec3(1, 3, 1.0), Vec3(3, 3, 0.15), 2.0), &map, VehicleModel(),
                      TrackerParams(), fo);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r.value.crashed);
    EXPECT_EQ(r.value.crash_reason, "touched the map floor");
    EXPECT_NEAR(r.value.crash_position.z(), VehicleModel().radius, 0.01);
    EXPECT_FALSE(r.value.left_map);
    r = flyTrajectory(line(Vec3(1, 3, 1.0), Vec3(3, 3, 0.25), 2.0), &map, VehicleModel(),
                      TrackerParams(), fo);
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r.value.crashed) << r.value.crash_reason;
  }
}

TEST(SphereCollisionChecker, MatchesBruteForce) {
  GridSpec spec;
  spec.origin = Vec3(-1, -1, 0);
  spec.size = Vec3(2, 2, 1);
  spec.resolution = 0.1;
  auto grid = VoxelGrid::create(spec);
  ASSERT_TRUE(grid.ok());
  Rng rng(3);
  std::vector<Vec3> pts;
  for (int i = 0; i < 40; ++i)
    pts.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 1));
  grid.value.insertPoints(pts);
  const std::vector<Vec3> centres = grid.value.occupiedCenters();
  for (double radius : {0.0, 0.05, 0.2, 0.37}) {
    SphereCollisionChecker checker(grid.value, radius);
    int hits = 0;
    for (int i = 0; i < 3000; ++i) {
      const Vec3 p(rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.uniform(-0.2, 1.2));
      // Distance from p to each occupied cube (half edge 0.05 around its centre).
      bool brute = false;
      for (const Vec3& c : centres) {
        const Vec3 d = ((c - p).cwiseAbs() - Vec3::Constant(0.05)).cwiseMax(0.0);
        const bool inside = ((c - p).cwiseAbs().array() < 0.05).all();
        brute = brute || d.norm() < radius || (radius == 0.0 && inside);
      }
      ASSERT_EQ(checker.collides(p), brute) << "radius " << radius << " p " << p.transpose();
      hits += brute;
    }
    if (radius > 0.1) {
      EXPECT_GT(hits, 50);
    }
    // Small steps, as a flight takes them (many queries per voxel, in and out of contact): the
    // checker that remembers free voxels answers as a fresh one does for every query.
    SphereCollisionChecker walking(grid.value, radius);
    Vec3 p(-1.1, -1.1, 0.1);
    int walk_hits = 0;
    for (int i = 0; i < 6000; ++i) {
      p += Vec3(0.0004 + 0.0006 * std::sin(0.01 * i), 0.0005, 0.00015 * std::cos(0.003 * i));
      const bool fresh = SphereCollisionChecker(grid.value, radius).collides(p);
      ASSERT_EQ(walking.collides(p), fresh) << "radius " << radius << " step " << i;
      walk_hits += fresh;
    }
    if (radius > 0.1) {
      EXPECT_GT(walk_hits, 20);
      EXPECT_LT(walk_hits, 5900);
    }
  }
}

TEST(Flight, InvalidInputIsAStatus) {
  FlightOptions fo = idealFlight();
  EXPECT_EQ(flyTrajectory(Trajectory(), nullptr, VehicleModel(), TrackerParams(), fo).status,
            Status::kInvalidInput);
  Trajectory::Coeffs c = Trajectory::Coeffs::Zero(3, 2);
  c(1, 1) = NAN;
  EXPECT_EQ(
      flyTrajectory(Trajectory({1.0}, {c}), nullptr, VehicleModel(), TrackerParams(), fo).status,
      Status::kInvalidInput);
  fo.control_rate = 300.0;  // 1000 / 300 is not an integer
  auto r = flyTrajectory(constantPoint(Vec3(0, 0, 1), 1.0), nullptr, VehicleModel(),
                         TrackerParams(), fo);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("integer multiple"), std::string::npos) << r.message;
  VehicleModel heavy;
  heavy.mass = 4.0;  // 39 N > 30.7 N max thrust
  EXPECT_EQ(flyTrajectory(constantPoint(Vec3(0, 0, 1), 1.0), nullptr, heavy, TrackerParams(),
                          idealFlight())
                .status,
            Status::kInvalidInput);
}

TEST(Flight, OptionsConfigLoads) {
  auto fo = loadYamlFile<FlightOptions>(QP_SOURCE_DIR "/config/pipeline.yaml", "flight");
  ASSERT_TRUE(fo.ok()) << fo.message;
  EXPECT_DOUBLE_EQ(fo.value.divergence_error, FlightOptions().divergence_error);
  EXPECT_DOUBLE_EQ(fo.value.hover_after, FlightOptions().hover_after);
}
