// quadplan::Trajectory (library) <-> quadplan/PolynomialTrajectory (message), and vehicle
// state <-> nav_msgs/Odometry.
#pragma once

#include <string>

#include <nav_msgs/Odometry.h>
#include <ros/time.h>

#include "quadplan/PolynomialTrajectory.h"

#include "quadplan/control/so3_controller.h"
#include "quadplan/core/result.h"
#include "quadplan/core/types.h"

namespace quadplan {

using TrajectoryMsg = PolynomialTrajectory;

namespace ros_conv {

// Pieces of lower degree are zero-padded to the largest degree of the trajectory.
TrajectoryMsg toTrajectoryMsg(const Trajectory& traj, const std::string& frame_id,
                              const ros::Time& stamp, const std::string& source = "",
                              const std::string& status = "success", double compute_time = 0.0);

// Checks sizes (coefficients = pieces * 3 * (degree + 1)), finiteness and positive durations;
// a message whose status is neither empty nor "success" is refused (kInvalidInput, with the
// producer's status in the message).
Result<Trajectory> fromTrajectoryMsg(const TrajectoryMsg& msg);

// Which frame the twist of nav_msgs/Odometry is expressed in. nav_msgs documents the child
// frame (base_link: body-frame linear and angular velocity), which the simulator publishes
// by default; motion-capture drivers often publish world-frame (parent) velocities.
enum class TwistFrame { kChild, kParent };
// Parses "child" / "parent"; false if neither.
bool twistFrameFromString(const std::string& s, TwistFrame* out);

nav_msgs::Odometry toOdometryMsg(const VehicleState& s, const ros::Time& stamp,
                                 const std::string& frame_id, const std::string& child_frame_id,
                                 TwistFrame twist_frame);
// False (with *error) for non-finite values or a zero quaternion.
bool fromOdometryMsg(const nav_msgs::Odometry& msg, TwistFrame twist_frame, VehicleState* out,
                     std::string* error);

}  // namespace ros_conv
}  // namespace quadplan
