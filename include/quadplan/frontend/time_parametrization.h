// Time parametrisation of geometric paths: the reference that back-ends track and that the
// "none" back-end flies. Each polyline segment gets a rest-to-rest minimum-jerk (quintic)
// profile, the smoothest profile that needs no blending at corners: the velocity is zero at
// every vertex, so the direction change costs no acceleration, and the duration of each
// segment is the shortest for which the profile's peak speed (1.875 L/T) stays within v_max, its
// peak acceleration (10/sqrt(3) L/T^2) within a_max and its peak jerk (60 L/T^3) within
// max_jerk (jerk sets the body rate: ~|jerk|/g at hover). (The paper authors' version used the
// corner distance in metres as a speed in m/s.) Knots carry pos/vel/acc, so the timed path is
// exactly the piecewise quintic returned by timedPathToTrajectory().
#pragma once

#include <string>

#include "quadplan/core/result.h"
#include "quadplan/core/types.h"
#include "quadplan/frontend/frontend.h"

namespace quadplan {

struct TimeParamParams {
  double min_segment_duration = 0.05;  // [s] floor for very short segments
  double max_jerk = 10.0;              // [m/s^3] keeps body rates ~<= 1 rad/s near hover
  double merge_distance = 1e-6;        // [m] consecutive points closer than this are merged

  template <class V>
  void visit(V& v) {
    v("min_segment_duration", min_segment_duration, "s", "shortest duration of one segment",
      ParamRange::between(0, 60).exclusiveMin());
    v("max_jerk", max_jerk, "m/s^3", "peak jerk of each segment's profile",
      ParamRange::greaterThan(0));
    v("merge_distance", merge_distance, "m", "merge consecutive points closer than this",
      ParamRange::between(0, 1));
  }
  std::string validate() const;
};

// Returns the path with times, velocities and accelerations filled. A single-point path gets
// time 0. The first knot carries start.vel/start.acc and the last goal.vel/goal.acc (zero:
// rest); a segment that touches a moving end is the quintic Hermite between the end states,
// stretched (factor 1.1 per step) until its sampled speed, acceleration and jerk peaks are
// within the limits. Fails (kInvalidInput) on an empty path, non-finite points or states, an
// end speed or acceleration beyond the limits, or invalid limits.
Result<Path> timeParametrize(const Path& path, const DynamicLimits& limits,
                             const TimeParamParams& params = TimeParamParams(),
                             const State& start = State(), const State& goal = State());

// Piecewise quintic Hermite through the knots of a timed path (pos, vel, acc at both ends of
// each piece; missing vel/acc count as zero). Empty if the path has fewer than 2 timed knots.
Trajectory timedPathToTrajectory(const Path& timed_path);

}  // namespace quadplan
