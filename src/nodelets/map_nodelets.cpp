// Nodelet wrappers so a launch file can put map generation, ECS and the planners in one
// manager (zero-copy map passing).
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "quadplan/ros/conversions.h"
#include "quadplan/ros/map_nodes.h"

namespace quadplan {

class EcsNodelet : public nodelet::Nodelet {
  void onInit() override {
    ros_conv::forwardLogToRosout();
    server_ = std::make_unique<EcsServer>(getNodeHandle(), getPrivateNodeHandle());
  }
  std::unique_ptr<EcsServer> server_;
};

class MapGeneratorNodelet : public nodelet::Nodelet {
  void onInit() override {
    ros_conv::forwardLogToRosout();
    server_ = std::make_unique<MapGeneratorServer>(getNodeHandle(), getPrivateNodeHandle());
  }
  std::unique_ptr<MapGeneratorServer> server_;
};

}  // namespace quadplan

PLUGINLIB_EXPORT_CLASS(quadplan::EcsNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(quadplan::MapGeneratorNodelet, nodelet::Nodelet)
