// ecs_node: PointCloud2 `map` in, quadplan/ECS `ecs` out (see include/quadplan/ros/map_nodes.h).
#include "quadplan/ros/conversions.h"
#include "quadplan/ros/map_nodes.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "ecs_node");
  quadplan::ros_conv::forwardLogToRosout();
  quadplan::EcsServer server{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!server.ok()) return 1;
  ros::spin();
  return 0;
}
