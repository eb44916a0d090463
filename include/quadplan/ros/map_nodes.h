// ROS wrappers for map generation and the ECS. Each is a plain class on a NodeHandle pair, used
// by both the standalone node (src/nodes) and the nodelet (src/nodelets).
#pragma once

#include <memory>
#include <string>

#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "quadplan/ECS.h"
#include "quadplan/GenerateMap.h"
#include "quadplan/ecs/ecs.h"
#include "quadplan/mapgen/mapgen.h"

namespace quadplan {

// Subscribes `map` (PointCloud2), publishes `ecs` (quadplan/ECS, latched).
// Params: ~config (YAML with an `ecs:` section of EcsParams), ~overrides.
class EcsServer {
 public:
  EcsServer(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool ok() const { return ok_; }

 private:
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg);
  ros::Subscriber sub_;
  ros::Publisher pub_;
  EcsParams params_;
  bool ok_ = false;
};

// Publishes `map` (PointCloud2 in ~frame_id, latched) and `map_ecs`; service ~generate.
// Params: ~config (config/mapgen.yaml), ~overrides, ~type, ~seed, ~cloud, ~frame_id, ~save_pcd.
class MapGeneratorServer {
 public:
  MapGeneratorServer(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool ok() const { return ok_; }

 private:
  bool onGenerate(GenerateMap::Request& req, GenerateMap::Response& res);
  // Generates and publishes; fills res (status strings) either way.
  void generate(const std::string& type, uint64_t seed, const MapGenParams& params,
                const std::string& save_pcd, GenerateMap::Response* res);
  ros::Publisher map_pub_, ecs_pub_;
  ros::ServiceServer srv_;
  MapGenParams params_;
  std::string frame_id_;
  bool ok_ = false;
};

}  // namespace quadplan
