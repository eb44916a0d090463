// corridor_node: see include/quadplan/ros/planner_nodes.h for topics and parameters.
#include "quadplan/ros/conversions.h"
#include "quadplan/ros/planner_nodes.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "corridor");
  quadplan::ros_conv::forwardLogToRosout();
  quadplan::CorridorServer server{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!server.ok()) return 1;
  ros::spin();
  return 0;
}
