// Reference generation for the tracker: sampling a Trajectory as flat outputs, minimum-jerk
// moves, and piecewise quintic Hermite interpolation of discretised states.
#pragma once

#include <vector>

#include "quadplan/control/so3_controller.h"
#include "quadplan/core/result.h"
#include "quadplan/core/types.h"

namespace quadplan {

// Flat-output reference of `traj` at local time t (seconds since its start). Before 0 the
// start position is held, after duration() the final position (zero derivatives).
// Yaw is not part of Trajectory: it is passed through.
Reference sampleTrajectory(const Trajectory& traj, double t, double yaw = 0.0,
                           double yaw_rate = 0.0);

// One quintic piece from `start` (pos, vel, acc) to rest at `goal` in `duration` seconds
// (duration > 0).
Trajectory minimumJerkMove(const State& start, const Vec3& goal, double duration);

// Piecewise quintic Hermite through time-stamped states (pos, vel, acc, t strictly
// increasing, at least 2): for back-ends that output discretised states. Times are shifted so
// the trajectory starts at 0.
Result<Trajectory> quinticHermite(const std::vector<State>& states);

// "" if every duration is positive and finite and every coefficient finite, else a reason.
std::string checkTrajectory(const Trajectory& traj);

}  // namespace quadplan
