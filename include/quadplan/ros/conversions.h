// The only place that converts between quadplan types and ROS messages.
#pragma once

#include <string>
#include <vector>

#include <geometry_msgs/Point.h>
#include <geometry_msgs/Vector3.h>
#include <sensor_msgs/PointCloud2.h>

#include "quadplan/core/log.h"
#include "quadplan/core/types.h"
#include "quadplan/ecs/ecs.h"
#include "quadplan/ECS.h"

namespace quadplan {
namespace ros_conv {

// Packs points as an unorganised float32 x,y,z cloud.
sensor_msgs::PointCloud2 toCloudMsg(const std::vector<Vec3>& points, const std::string& frame);
// Reads x,y,z (float32 or float64 fields). Returns false with *error set if the message lacks
// x/y/z or is inconsistent (data size vs width*height*point_step).
bool fromCloudMsg(const sensor_msgs::PointCloud2& msg, std::vector<Vec3>* points,
                  std::string* error);

geometry_msgs::Point toPoint(const Vec3& p);
Vec3 fromPoint(const geometry_msgs::Point& p);
geometry_msgs::Vector3 toVector3(const Vec3& v);
Vec3 fromVector3(const geometry_msgs::Vector3& m);

quadplan::ECS toEcsMsg(const Ecs& e, const EcsParams& params);

// Forwards the library log sink to rosout.
void forwardLogToRosout();

}  // namespace ros_conv
}  // namespace quadplan
