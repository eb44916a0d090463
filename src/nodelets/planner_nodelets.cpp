// Front-end, corridor and back-end servers as nodelets (one manager, zero-copy messages).
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "quadplan/ros/conversions.h"
#include "quadplan/ros/planner_nodes.h"

namespace quadplan {

template <class Server>
class ServerNodelet : public nodelet::Nodelet {
  void onInit() override {
    ros_conv::forwardLogToRosout();
    server_ = std::make_unique<Server>(getNodeHandle(), getPrivateNodeHandle());
  }
  std::unique_ptr<Server> server_;
};

class FrontEndNodelet : public ServerNodelet<FrontEndServer> {};
class CorridorNodelet : public ServerNodelet<CorridorServer> {};
class BackEndNodelet : public ServerNodelet<BackEndServer> {};

}  // namespace quadplan

PLUGINLIB_EXPORT_CLASS(quadplan::FrontEndNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(quadplan::CorridorNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(quadplan::BackEndNodelet, nodelet::Nodelet)
