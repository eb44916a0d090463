// Independent post-check of a back-end trajectory, shared by every back-end and the
// benchmark: the trajectory is sampled finely (every sample_dt plus every knot) and each
// sample is checked against the corridor (union of its polytopes), the inflated map, the
// speed, acceleration (optional), thrust, body-rate and tilt limits through the flatness map
// (yaw held at 0), and the start/goal states. Limits are accepted up to a stated relative
// tolerance, corridor membership up to an absolute one.
#pragma once

#include <string>
#include <vector>

#include "quadplan/core/result.h"
#include "quadplan/core/types.h"
#include "quadplan/dynamics/flatness.h"
#include "quadplan/dynamics/vehicle_model.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

// What the trajectory must respect (GUIDE §5 defaults).
struct TrajectoryLimits {
  double v_max = 3.0;               // [m/s]
  double a_max = 2.0;               // [m/s^2] only checked if check_acceleration
  bool check_acceleration = false;  // GCOPTER bounds thrust/tilt, not |a|
  // Collective thrust range: the vehicle's [4 k_f rpm_min^2, 4 k_f rpm_max^2], with the lower
  // end raised to thrust_min_floor (a planner's margin from free fall; 0 = the vehicle's own).
  double thrust_min_floor = 0.0;    // [N]
  double body_rate_max = 2.1;       // [rad/s] norm of the body rate
  double tilt_max = 1.05;           // [rad] angle between body z and world z

  template <class V>
  void visit(V& v) {
    v("v_max", v_max, "m/s", "maximum speed");
    v("a_max", a_max, "m/s^2", "maximum acceleration norm (if check_acceleration)");
    v("check_acceleration", check_acceleration, "-", "check |a| <= a_max");
    v("thrust_min_floor", thrust_min_floor, "N", "raise the vehicle's minimum thrust to this");
    v("body_rate_max", body_rate_max, "rad/s", "maximum body-rate norm");
    v("tilt_max", tilt_max, "rad", "maximum tilt angle");
  }
  std::string validate() const;
};

struct TrajectoryCheckParams {
  double sample_dt = 1e-3;        // [s] sampling step (knots are sampled too)
  double corridor_tol = 0.01;     // [m] allowed distance outside the corridor
  double relative_tol = 0.05;     // [-] allowed relative excess of speed/acc/thrust/rate/tilt
  double endpoint_tol = 0.05;     // [m] start/goal position error
  double endpoint_vel_tol = 0.1;  // [m/s] start/goal velocity error
  bool check_map = true;          // pointCollides on the inflated map, if one is given
  int max_samples = 2000000;      // refuse (fail) longer checks instead of running for minutes

  template <class V>
  void visit(V& v) {
    v("sample_dt", sample_dt, "s", "sampling step of the post-check");
    v("corridor_tol", corridor_tol, "m", "allowed excursion outside the corridor");
    v("relative_tol", relative_tol, "-", "allowed relative excess over each dynamic limit");
    v("endpoint_tol", endpoint_tol, "m", "allowed start/goal position error");
    v("endpoint_vel_tol", endpoint_vel_tol, "m/s", "allowed start/goal velocity error");
    v("check_map", check_map, "-", "check samples against the inflated map if given");
    v("max_samples", max_samples, "-", "upper bound on samples (longer -> failure)");
  }
  std::string validate() const;
};

// What to check against; null pointers skip the corresponding checks.
struct CheckTarget {
  State start;
  State goal;
  const Corridor* corridor = nullptr;
  const VoxelGrid* map = nullptr;  // inflated map
  VehicleModel vehicle;            // mass, drag and thrust range of the flatness checks
};

struct ConstraintCheck {
  std::string name;      // finite, start, goal, corridor, map, speed, acceleration, thrust_max,
                         // thrust_min, body_rate, tilt
  double worst = 0.0;    // worst sampled value (see unit); for "map": colliding samples
  double limit = 0.0;    // nominal limit (tolerance not included)
  double allowed = 0.0;  // limit including tolerance
  double time = 0.0;     // [s] where the worst value occurs
  bool ok = true;
  std::string unit;
};

struct TrajectoryCheckReport {
  bool ok = false;
  std::string failed;   // first failing check in the order of `checks`, "" if ok
  std::string message;  // e.g. "speed 3.62 m/s > 3.15 m/s (limit 3 + 5%) at t = 2.31 s"
  std::vector<ConstraintCheck> checks;
  int samples = 0;
  double max_speed = 0.0;  // [m/s] convenience copies for metrics
  double max_acc = 0.0;    // [m/s^2]
  const ConstraintCheck* find(const std::string& name) const;
};

TrajectoryCheckReport checkTrajectory(const Trajectory& traj, const CheckTarget& target,
                                      const TrajectoryLimits& limits,
                                      const TrajectoryCheckParams& params);

}  // namespace quadplan
