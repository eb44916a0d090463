// ROS wrappers of the pipeline stages (eval/pipeline.h): front-end, corridor and back-end
// servers wired by topics. Each is used by a standalone node and a nodelet.
//   plan_request (PlanRequest) -> [frontend] -> path (PlannedPath) -> [corridor] -> corridor
//   (SafeCorridor) -> [backend] -> trajectory (PolynomialTrajectory)
// Failures travel downstream as answers whose result.code is not SUCCESS (status "<stage>:
// <name>"), so the requester always gets an answer per request_id.
//
// Parameters (private namespace of each node):
//   <section>/...  every section of config/pipeline.yaml (pipeline, check, vehicle, jps, ...),
//                  loaded by the launch files with `rosparam load`; the node builds its
//                  PipelineConfig from the namespace with PipelineConfig::fromYaml (the CLI's
//                  schema: an unknown section or a bad value is an error). Nothing set: the
//                  schema's defaults.
//   ~frame_id      planning frame (REP-105), default "map", the same in every node.
//   ~tf_timeout    [s wall] how long to wait for a tf2 transform of a map or request
//                  given in another frame (default 0.2).
//   ~frontend, ~backend (front-end node): planners of requests that name none.
// Published parameters: ~applied_params/<planner> (YAML of what each planner runs with) and
// ~config_hash; every answer carries its planner's `params` and the `config_hash`.
// Services: ~reload (std_srvs/Trigger) re-reads the namespace (after `rosparam set`); a bad
// value fails the reload with the schema's message and the previous configuration stays. A
// change of the map-relevant parameters (pipeline.grid, pipeline.inflation, vehicle.radius)
// rebuilds the map from the last cloud before the reload answers.
//
// Map: all subscribe to `map` (PointCloud2, latched). A cloud whose header.frame_id is neither
// empty nor the planning frame is transformed through tf2, or rejected ("rejected: frame
// ..."). A map that cannot be used (malformed cloud, no transform, voxelisation failed)
// replaces the previous one with none: the node never plans on a map other than the last one
// published. Until a valid map arrives every request is answered "<stage>:invalid_input" with
// the message "no valid map loaded: ..." naming the rejection. ~map_status (std_msgs/String,
// latched) says "ok: ..." or "rejected: <reason>" for every map received; ~map_ready
// (std_msgs/Header, latched) repeats the header of each map installed. In one process (one
// nodelet manager) the planning map of a map message is built once and shared by the nodes
// (SharedMapCache); ~map_status says "built in T s" or "shared" and the process's
// "map_builds N".
// The front-end also publishes the inflated occupancy of each map (`inflated_map`,
// PointCloud2 of occupied voxel centres, latched; built only once somebody subscribes, e.g.
// rviz, since it costs 15-70 ms per map) and its path as nav_msgs/Path (`path_viz`, latched),
// both in the planning frame. ~map_ready is published after the map callback, so that a
// request sent on it does not queue behind the node's own map work.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include <Eigen/Geometry>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "quadplan/PlannerSelection.h"
#include "quadplan/PlanRequest.h"
#include "quadplan/PlannedPath.h"
#include "quadplan/PolynomialTrajectory.h"
#include "quadplan/SafeCorridor.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/ros/configured_planners.h"
#include "quadplan/ros/markers.h"

namespace quadplan {

// A node's configuration as read from its namespace; immutable (requests hold it while a
// reload swaps in the next one).
struct NodeConfig {
  PipelineConfig cfg;
  std::string yaml;      // the namespace as fromYaml read it
  std::string hash;      // hex FNV-1a of yaml: ~config_hash, answers' config_hash
  std::string map_hash;  // of what buildPlanningMap reads (grid, inflation, vehicle radius)
  std::map<std::string, std::string> applied;  // planner name -> paramsYaml() after configure
};

class PlanningMapHolder {
 public:
  // `own`: the node's own private parameters (not pipeline sections).
  bool init(ros::NodeHandle& nh, ros::NodeHandle& pnh, const char* who,
            std::set<std::string> own);

  struct Snapshot {
    std::shared_ptr<const NodeConfig> config;
    std::shared_ptr<const PlanningMap> map;  // null before the first map, after a rejected one
    std::string no_map_reason;  // "no map received yet" / "no valid map loaded: ... rejected: ..."
  };
  // Configuration and the map built with it, consistent with each other.
  Snapshot snapshot() const;
  const std::string& frame() const { return frame_; }
  // The transform from `frame` (at `stamp`; 0 = latest) into the planning frame: identity for
  // "" and the planning frame itself. False with *error if tf2 has none within ~tf_timeout.
  bool toPlanningFrame(const std::string& frame, const ros::Time& stamp, Eigen::Isometry3d* T,
                       std::string* error);
  // Called with each map installed (the front-end publishes inflated_map from it).
  using MapCallback =
      std::function<void(const std::shared_ptr<const PlanningMap>&, const std_msgs::Header&)>;
  void setMapCallback(MapCallback f) { on_map_ = std::move(f); }

 private:
  std::shared_ptr<const NodeConfig> readConfig(std::string* error) const;
  void publishConfig(const NodeConfig& c);
  struct Built {
    std::shared_ptr<const PlanningMap> map;  // null: error
    std::string error;
    bool built_here = false;
    double seconds = 0.0;  // [s wall] of this node's build (0 when shared)
  };
  Built build(const sensor_msgs::PointCloud2& msg, const NodeConfig& c);
  void commit(const sensor_msgs::PointCloud2& msg, std::shared_ptr<const NodeConfig> c,
              const Built& b);
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg);
  bool onReload(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void reject(const sensor_msgs::PointCloud2& msg, const std::string& reason);

  ros::NodeHandle pnh_;
  ros::Subscriber sub_;
  ros::Publisher ready_pub_;   // ~map_ready
  ros::Publisher status_pub_;  // ~map_status
  ros::ServiceServer reload_srv_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::string who_, frame_, topic_;
  std::set<std::string> own_;
  double tf_timeout_ = 0.2;  // [s wall]
  MapCallback on_map_;
  std::mutex update_mutex_;  // serialises map callbacks and reloads
  sensor_msgs::PointCloud2ConstPtr last_cloud_;  // guarded by update_mutex_
  mutable std::mutex mutex_;  // guards the three below
  std::shared_ptr<const NodeConfig> config_;
  std::shared_ptr<const PlanningMap> map_;
  std::string rejected_;  // reason of the last rejection, "" if none
};

class FrontEndServer {
 public:
  FrontEndServer(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool ok() const { return ok_; }

 private:
  void onRequest(const PlanRequestConstPtr& req);
  void onMapInstalled(const std::shared_ptr<const PlanningMap>& map,
                      const std_msgs::Header& header);
  void publishInflatedIfWanted();  // from the map callback and on a new subscriber
  // `planner_selection` (scripts/planner_selector.py): replaces the default front-end and
  // back-end when both names are registered; a request naming its planners still wins.
  void onSelection(const PlannerSelectionConstPtr& sel);
  PlanningMapHolder map_;
  ros::Subscriber sub_, selection_sub_;
  ros::Publisher pub_, markers_, path_viz_, inflated_;
  ros_conv::MarkerAccumulator marker_set_;  // every planner's latest markers, latched together
  std::mutex inflated_mutex_;  // guards the three below
  std::shared_ptr<const PlanningMap> inflated_map_;  // the installed map, for inflated_map
  std_msgs::Header inflated_header_;
  bool inflated_sent_ = true;  // inflated_map carries the installed map
  std::mutex defaults_mutex_;  // the defaults change from the selection callback
  std::string default_frontend_, default_backend_;
  ConfiguredPlanners<FrontEnd> planners_;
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
  ros_conv::MarkerAccumulator marker_set_;  // every planner's latest markers, latched together
  ConfiguredPlanners<CorridorGenerator> generators_;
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
  ros_conv::MarkerAccumulator marker_set_;  // every planner's latest markers, latched together
  ConfiguredPlanners<BackEnd> backends_;
  bool ok_ = false;
};

}  // namespace quadplan
