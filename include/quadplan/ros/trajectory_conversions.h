// quadplan::Trajectory (library) <-> quadplan/Trajectory (message), and vehicle state <->
// nav_msgs/Odometry.
//
// Name clash: the message quadplan/Trajectory generates the C++ type quadplan::Trajectory,
// the same name as the library class in core/types.h, so the two headers cannot meet in one
// translation unit. Include the message only through this header: it is renamed to
// quadplan::TrajectoryMsg (same definition, same MD5, same ROS type "quadplan/Trajectory";
// quadplan::TrajectoryPtr / TrajectoryConstPtr keep their names).
#pragma once

#include <string>

// Everything the generated header includes, first, so the rename touches only it.
#include <nav_msgs/Odometry.h>
#include <ros/builtin_message_traits.h>
#include <ros/message_operations.h>
#include <ros/serialization.h>
#include <ros/time.h>
#include <ros/types.h>
#include <std_msgs/Header.h>

#define Trajectory TrajectoryMsg
#include "quadplan/Trajectory.h"
#undef Trajectory

#include "quadplan/control/so3_controller.h"
#include "quadplan/core/result.h"
#include "quadplan/core/types.h"

namespace quadplan {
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
