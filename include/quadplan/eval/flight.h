// In-process flight: flies a Trajectory on the simulator with the tracker on simulated time
// and measures tracking error, energy (mean RPM^3), collisions and goal arrival.
#pragma once

#include <string>
#include <vector>

#include "quadplan/core/limits.h"
#include "quadplan/control/so3_controller.h"
#include "quadplan/core/result.h"
#include "quadplan/core/types.h"
#include "quadplan/dynamics/vehicle_model.h"
#include "quadplan/map/voxel_grid.h"
#include "quadplan/sim/attitude_loop.h"
#include "quadplan/sim/disturbance.h"

namespace quadplan {

struct FlightOptions {
  double sim_rate = 1000.0;       // [Hz] RK4 rate
  double control_rate = 500.0;    // [Hz] tracker rate; sim_rate must be an integer multiple
  double hover_after = 2.0;       // [s] flown after the trajectory ends, holding its end point
  bool check_collision = true;    // check the vehicle sphere against the raw map
  bool stop_on_crash = true;      // end the flight at the first crash
  double divergence_error = 5.0;  // [m] tracking error that ends the flight as a crash
  double log_rate = 0.0;          // [Hz] rate of FlightResult::log samples (0 = no log)
  // Energy model of the flight record: electrical power = shaft power / this (motor x ESC
  // efficiency of the powertrain; see electricalPower()).
  double powertrain_efficiency = 0.7;  // [-]
  // Disturbance profile flown: "ideal" or "mocap", with each profile's values (overridable,
  // e.g. plan --config with flight: {mocap: {odometry: {latency: 0.02}}}). docs/simulator.md.
  std::string profile = "mocap";
  DisturbanceParams ideal = DisturbanceParams::ideal();
  DisturbanceParams mocap = DisturbanceParams::mocap();
  // Not a configuration parameter: the caller passes the run seed (noise, gusts).
  uint64_t seed = 0;

  template <class V>
  void visit(V& v) {
    v("sim_rate", sim_rate, "Hz", "simulator integration rate");
    v("control_rate", control_rate, "Hz", "tracker rate (sim_rate / control_rate integer)");
    v("hover_after", hover_after, "s", "hold at the end point after the trajectory");
    v("check_collision", check_collision, "", "check the vehicle sphere against the raw map");
    v("stop_on_crash", stop_on_crash, "", "end the flight at the first crash");
    v("divergence_error", divergence_error, "m", "tracking error that counts as a crash");
    v("log_rate", log_rate, "Hz", "rate of logged samples (0 = none)");
    v("powertrain_efficiency", powertrain_efficiency, "",
      "motor x ESC efficiency: electrical power = shaft power / this (energy_wh)");
    v("profile", profile, "", "disturbance profile flown: ideal | mocap");
    v("ideal", ideal, "", "profile 'ideal': perfect state, ideal moments, no drag or wind");
    v("mocap", mocap, "", "profile 'mocap': a 250-class quadrotor in a motion-capture room");
  }
  std::string validate() const;
  // The parameters of `profile` (validate() first).
  const DisturbanceParams& disturbance() const { return profile == "ideal" ? ideal : mocap; }
};

struct FlightSample {
  double t = 0.0;                                           // [s]
  Vec3 pos = Vec3::Zero();                                  // [m]
  Vec3 vel = Vec3::Zero();                                  // [m/s] world
  Eigen::Quaterniond att = Eigen::Quaterniond::Identity();  // body -> world
  Vec3 ref_pos = Vec3::Zero();                              // [m]
  Vec4 rpm = Vec4::Zero();                                  // [RPM] actual
};

struct FlightResult {
  // Over the trajectory [0, T] (every simulator step): mean and max |p - p_ref| [m] and the
  // mean over rotors and time of rpm^3 [RPM^3] (divide by 1e10 for the paper's unit).
  double tracking_error_mean = 0.0;
  double tracking_error_max = 0.0;
  double energy_rpm3 = 0.0;
  // Electrical energy over the trajectory [Wh]: sum over rotors of the shaft power
  // k_m rpm^2 * omega (omega in rad/s, k_m the vehicle's moment coefficient) divided by
  // FlightOptions::powertrain_efficiency, integrated over [0, T] (docs/simulator.md).
  double energy_wh = 0.0;
  double mean_power_w = 0.0;  // [W] energy_wh over T
  // What ran: the disturbance profile's name and its values (FlightOptions::disturbance()).
  std::string profile;
  DisturbanceParams disturbance;
  bool crashed = false;      // sphere touched an occupied voxel or the map floor,
                             // diverged, the tracker reported instability ("unstable: ..."),
                             // or produced a non-finite state
  std::string crash_reason;  // "" when not crashed
  double crash_time = -1.0;  // [s] (-1: no crash)
  Vec3 crash_position = Vec3::Zero();
  bool left_map = false;  // the body centre left the map box at some point
  // reached_goal: not crashed and inside the goal region at the end of the flight; duration
  // [s]: the time from which the vehicle stayed in the goal region until the end (the whole
  // flight time when the goal was not reached).
  bool reached_goal = false;
  double duration = 0.0;
  double flight_time = 0.0;          // [s] simulated (T + hover_after unless it crashed)
  double saturation_fraction = 0.0;  // share of control steps with a saturated mixer
  int64_t sim_steps = 0;
  std::vector<FlightSample> log;  // at FlightOptions::log_rate
};

// Flies `traj` from its start state: the vehicle starts exactly on the trajectory (position,
// velocity, and the attitude, body rates and rotor speeds of the flat-output map; hovering if
// the trajectory starts at rest), yaw 0, and the tracker (in-process, simulated time) follows
// it, then holds the end point for hover_after seconds. Crash = the sphere of radius
// vehicle.radius comes closer than that to an occupied voxel of `raw_map` (to any point
// of the voxel's cube, where an obstacle point may lie; the rule of
// VoxelGrid::clearanceGrid) or to the map floor, checked at every simulator step;
// raw_map == nullptr: neither; check_collision = false: floor only. `goal` (nullptr: the trajectory end) is the centre
// of the goal region of radius `goal_tolerance` [m]. Deterministic. Fails (kInvalidInput) on invalid parameters or
// trajectory; a crash is a successful run with crashed = true.
Result<FlightResult> flyTrajectory(const Trajectory& traj, const VoxelGrid* raw_map,
                                   const VehicleModel& vehicle, const TrackerParams& tracker,
                                   const FlightOptions& options, const Vec3* goal = nullptr,
                                   double goal_tolerance = kDefaultGoalTolerance);

// Electrical power [W] drawn at rotor speeds `rpm` [RPM]: sum_i k_m rpm_i^2 * w_i (propeller
// torque from the vehicle's moment coefficient times shaft speed w_i in rad/s) / efficiency.
inline double electricalPower(const VehicleModel& vehicle, const Vec4& rpm, double efficiency) {
  const double rad_per_rpm = 2.0 * M_PI / 60.0;
  return vehicle.moment_coefficient * rad_per_rpm * rpm.array().cube().sum() / efficiency;
}

// The attitude/thrust command of a controller output (command_interface "attitude"): the
// desired attitude, its feed-forward body rates and the requested collective thrust.
inline AttitudeSetpoint attitudeSetpoint(const ControlOutput& c) {
  AttitudeSetpoint sp;
  sp.att = c.att_des;
  sp.body_rate = c.omega_des;
  sp.thrust = c.thrust;
  return sp;
}

// The map floor is an obstacle: a sphere of `radius` centred at p touches the floor at
// height floor_z. One rule for the in-process flight and the simulator node.
inline bool sphereTouchesFloor(const Vec3& p, double floor_z, double radius) {
  return p.z() < floor_z + radius;
}

// Collision test of a sphere against the occupied voxels of a grid, each a solid cube
// (voxels outside the box are free): the sphere of `radius` around p collides iff it comes
// closer than `radius` to the cube. Precomputes the voxel offsets that can intersect it.
class SphereCollisionChecker {
 public:
  SphereCollisionChecker(const VoxelGrid& grid, double radius);
  // True if some occupied voxel's cube is closer than `radius` to p. Not thread-safe (it
  // remembers the last free neighbourhood): one checker per flight.
  bool collides(const Vec3& p) const;

 private:
  const VoxelGrid* grid_;
  double radius_;
  std::vector<Vec3i> offsets_;
  // The last voxel whose whole neighbourhood (offsets_) is free: no point in it collides.
  mutable Vec3i clear_voxel_ = Vec3i::Zero();
  mutable bool clear_voxel_valid_ = false;
};

}  // namespace quadplan
