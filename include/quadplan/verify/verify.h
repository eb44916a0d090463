// Independent validation of a trajectory for the benchmark (layer 3, linked by no planner).
// It shares nothing with the post-check that back-ends iterate against (eval's
// checkTrajectory): clearance is measured from the raw, unvoxelised obstacle points with a
// kd-tree (nanoflann), the trajectory is densified to at most `max_arc_step` of arc length
// between samples, the floor of the map box is an obstacle, and speed, acceleration, thrust,
// tilt and body rate are computed here from the trajectory's own derivatives (yaw held at 0,
// attitude = the minimal rotation of world z onto the thrust direction, body rate by central
// differences of that attitude). A run counts as a success only if both verdicts agree.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "quadplan/core/types.h"

namespace quadplan {

// Nearest-neighbour index over raw obstacle points (non-finite points are dropped).
class RawPointIndex {
 public:
  explicit RawPointIndex(std::vector<Vec3> points);
  ~RawPointIndex();
  RawPointIndex(const RawPointIndex&) = delete;
  RawPointIndex& operator=(const RawPointIndex&) = delete;

  size_t size() const;
  const std::vector<Vec3>& points() const;
  // Distance [m] from p to the nearest point (+inf when there are none); *index gets it.
  double nearest(const Vec3& p, size_t* index = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The limits to verify. No defaults: the caller states them from the one vehicle and limits
// configuration (the pipeline copies the check's), so no vehicle fact is restated here.
struct VerifyLimits {
  double v_max = 0.0;              // [m/s]
  double a_max = 0.0;              // [m/s^2] only if check_acceleration
  bool check_acceleration = false;
  double thrust_min = 0.0;         // [N] collective
  double thrust_max = 0.0;         // [N] collective
  double body_rate_max = 0.0;      // [rad/s] norm
  double tilt_max = 0.0;           // [rad]
  double relative_tol = 0.0;       // [-] allowed relative excess over each limit
  double mass = 0.0;               // [kg]
  double gravity = 0.0;            // [m/s^2]
  double drag_h = 0.0;             // [kg/s] linear drag, horizontal world velocity
  double drag_v = 0.0;             // [kg/s] linear drag, vertical world velocity
  std::string validate() const;
};

struct VerifyParams {
  double max_arc_step = 0.01;      // [m] arc length between consecutive samples at most
  double max_time_step = 2e-3;     // [s] also sample at least this often (limits at rest)
  double derivative_step = 1e-4;   // [s] central-difference step of the body rate
  int64_t max_samples = 20000000;  // refuse (fail) longer verifications

  template <class V>
  void visit(V& v) {
    v("max_arc_step", max_arc_step, "m", "arc length between verification samples (at most)");
    v("max_time_step", max_time_step, "s", "time between verification samples (at most)");
    v("derivative_step", derivative_step, "s", "central-difference step of the body rate");
    v("max_samples", max_samples, "-", "upper bound on samples (longer -> failure)");
  }
  std::string validate() const;
};

struct VerifyTarget {
  const RawPointIndex* points = nullptr;  // raw obstacle points (nullptr or empty: none)
  double robot_radius = 0.0;              // [m] required clearance from points and floor
  Box bounds;                             // the centre must stay inside (sides and top)
  bool floor_is_obstacle = true;          // bounds.lo.z is the ground
  // The requested goal: the trajectory's end must lie within goal_tolerance [m] of it (the
  // goal region). check_goal false: no goal given (e.g. a bare trajectory), not checked.
  bool check_goal = false;
  Vec3 goal = Vec3::Zero();
  double goal_tolerance = 0.0;
  // With check_goal, the end velocity must be within goal_velocity_tolerance [m/s] of
  // goal_velocity [m/s] or of rest (stopping is always an accepted end).
  Vec3 goal_velocity = Vec3::Zero();
  double goal_velocity_tolerance = 0.1;
};

struct VerifyReport {
  bool ok = false;
  std::string failed;   // first failed item: params, finite, samples, clearance, floor,
                        // bounds, speed, acceleration, thrust_max, thrust_min, body_rate, tilt, goal,
                        // goal_velocity
  std::string message;  // "ok" or what failed, with the worst value and its time
  int64_t samples = 0;
  double max_arc_step = 0.0;   // [m] largest bound on the arc between two samples
  // Guaranteed lower bound of the clearance between samples: for neighbours i, i+1 at
  // distances d_i, d_{i+1} and arc at most l, (d_i + d_{i+1} - l) / 2.
  double min_clearance = 0.0;  // [m] to the raw points (+inf with none)
  double min_clearance_time = 0.0;
  double min_floor_clearance = 0.0;  // [m] same bound to the floor
  double max_speed = 0.0, max_acc = 0.0, max_thrust = 0.0, min_thrust = 0.0;
  double max_body_rate = 0.0, max_tilt = 0.0;
  double goal_distance = 0.0;  // [m] from the end to the goal (0 when not checked)
  // [m/s] min(|v_end - goal_velocity|, |v_end|) (0 when not checked)
  double goal_velocity_error = 0.0;
};

VerifyReport verifyTrajectory(const Trajectory& traj, const VerifyTarget& target,
                              const VerifyLimits& limits, const VerifyParams& params);

}  // namespace quadplan
