// ROS wrappers of the pipeline stages (eval/pipeline.h): front-end, corridor and back-end
// servers wired by topics. Each is used by a standalone node and a nodelet.
//   plan_request (PlanRequest) -> [frontend] -> path (Path) -> [corridor] -> corridor (Corridor)
//   -> [backend] -> trajectory (Trajectory)
// All subscribe to `map` (PointCloud2, latched), announce each voxelised map on ~map_ready, and
// read ~config (a PipelineConfig YAML, the
// same file `quadplan plan --config` takes). Failures travel downstream as messages whose
// status is not "success", so the requester always gets an answer per request_id.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "quadplan/SafeCorridor.h"
#include "quadplan/PlannedPath.h"
#include "quadplan/PlanRequest.h"
#include "quadplan/PolynomialTrajectory.h"
#include "quadplan/eval/pipeline.h"

namespace quadplan {

// Shared map handling: voxelise + inflate the latest `map` cloud.
class PlanningMapHolder {
 public:
  bool init(ros::NodeHandle& nh, ros::NodeHandle& pnh, const char* who);
  std::shared_ptr<const PlanningMap> map() const;
  const PipelineConfig& config() const { return cfg_; }

 private:
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg);
  ros::Subscriber sub_;
  ros::Publisher ready_pub_;  // ~map_ready (std_msgs/Header of the processed cloud, latched)
  PipelineConfig cfg_;
  std::string who_;
  mutable std::mutex mutex_;
  std::shared_ptr<const PlanningMap> map_;
};

class FrontEndServer {
 public:
  FrontEndServer(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool ok() const { return ok_; }

 private:
  void onRequest(const PlanRequestConstPtr& req);
  PlanningMapHolder map_;
  ros::Subscriber sub_;
  ros::Publisher pub_, markers_;
  std::string default_frontend_, default_backend_, frame_;
  bool ok_ = false;
};

class CorridorServer {
 public:
  CorridorServer(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool ok() const { return ok_; }

 private:
  void onPath(const quadplan::PlannedPathConstPtr& path);
  PlanningMapHolder map_;
  ros::Subscriber sub_;
  ros::Publisher pub_, markers_;
  std::string frame_;
  bool ok_ = false;
};

class BackEndServer {
 public:
  BackEndServer(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool ok() const { return ok_; }

 private:
  void onCorridor(const quadplan::SafeCorridorConstPtr& corridor);
  PlanningMapHolder map_;
  ros::Subscriber sub_;
  ros::Publisher pub_, markers_;
  std::string frame_;
  bool ok_ = false;
};

}  // namespace quadplan
