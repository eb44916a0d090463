// map_generator_node: latched PointCloud2 `map` + service ~generate (see map_nodes.h).
#include "quadplan/ros/conversions.h"
#include "quadplan/ros/map_nodes.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "map_generator");
  quadplan::ros_conv::forwardLogToRosout();
  quadplan::MapGeneratorServer server{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!server.ok()) return 1;
  ros::spin();
  return 0;
}
