#include "quadplan/ros/planner_nodes.h"

#include <std_msgs/String.h>
#include <tf2/exceptions.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "quadplan/ros/conversions.h"
#include "quadplan/ros/markers.h"
#include "quadplan/ros/param_namespace.h"
#include "quadplan/ros/planning_conversions.h"
#include "quadplan/ros/shared_map.h"
#include "quadplan/ros/trajectory_conversions.h"

namespace quadplan {

namespace {

// Private parameters every planner node owns itself (not pipeline sections).
const std::set<std::string> kHolderOwn = {"frame_id", "tf_timeout", "applied_params",
                                          "config_hash"};

std::string describe(const sensor_msgs::PointCloud2& msg) {
  std::ostringstream os;
  os << "frame '" << msg.header.frame_id << "', stamp " << msg.header.stamp.toSec() << " s";
  return os.str();
}

std::string mapHash(const PipelineConfig& c) {
  // Exactly what buildPlanningMap reads; %a keeps every bit.
  const GridSpec& g = c.pipeline.grid;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%a %a %a|%a %a %a|%a|%lld|%a|%a", g.origin.x(), g.origin.y(),
                g.origin.z(), g.size.x(), g.size.y(), g.size.z(), g.resolution,
                static_cast<long long>(g.max_voxels), c.pipeline.inflation, c.vehicle.radius);
  return buf;
}

bool allFinite(const Vec3& v) { return v.allFinite(); }

}  // namespace

bool PlanningMapHolder::init(ros::NodeHandle& nh, ros::NodeHandle& pnh, const char* who,
                             std::set<std::string> own) {
  who_ = who;
  pnh_ = pnh;
  own_ = std::move(own);
  own_.insert(kHolderOwn.begin(), kHolderOwn.end());
  pnh.param<std::string>("frame_id", frame_, "map");
  pnh.param<double>("tf_timeout", tf_timeout_, 0.2);
  if (frame_.empty() || !(tf_timeout_ >= 0.0) || !std::isfinite(tf_timeout_)) {
    ROS_ERROR_STREAM(who_ << ": ~frame_id must be non-empty and ~tf_timeout >= 0");
    return false;
  }
  std::string err;
  auto c = readConfig(&err);
  if (!c) {
    ROS_ERROR_STREAM(who_ << ": " << err);
    return false;
  }
  config_ = c;
  publishConfig(*c);
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  ready_pub_ = pnh.advertise<std_msgs::Header>("map_ready", 1, true);
  status_pub_ = pnh.advertise<std_msgs::String>("map_status", 1, true);
  reload_srv_ = pnh.advertiseService("reload", &PlanningMapHolder::onReload, this);
  topic_ = nh.resolveName("map");
  sub_ = nh.subscribe("map", 1, &PlanningMapHolder::onCloud, this);
  return true;
}

std::shared_ptr<const NodeConfig> PlanningMapHolder::readConfig(std::string* error) const {
  std::string yaml, err;
  if (!ros_conv::namespaceYaml(pnh_, own_, &yaml, &err)) {
    *error = "parameters: " + err;
    return nullptr;
  }
  auto c = PipelineConfig::fromYaml(yaml);
  if (!c.ok()) {
    *error = c.message;
    return nullptr;
  }
  auto out = std::make_shared<NodeConfig>();
  out->cfg = c.value;
  out->yaml = yaml;
  out->hash = hex64(fnv1a64(yaml));
  out->map_hash = mapHash(out->cfg);
  // Every planner section is checked now (a bad value fails the load or the reload, not the
  // next request), and what each planner runs with is kept for ~applied_params and answers.
  auto check = [&](auto& registry) {
    for (const auto& n : registry.names()) {
      auto p = registry.create(n);
      const std::string e = p->configure(out->cfg.plannerYaml(n));
      if (!e.empty()) {
        *error = "config: " + n + ": " + e;
        return false;
      }
      out->applied[n] = p->paramsYaml();
    }
    return true;
  };
  if (!check(frontEndRegistry()) || !check(corridorRegistry()) || !check(backEndRegistry()))
    return nullptr;
  return out;
}

void PlanningMapHolder::publishConfig(const NodeConfig& c) {
  for (const auto& kv : c.applied) pnh_.setParam("applied_params/" + kv.first, kv.second);
  pnh_.setParam("config_hash", c.hash);
}

bool PlanningMapHolder::toPlanningFrame(const std::string& frame, const ros::Time& stamp,
                                        Eigen::Isometry3d* T, std::string* error) {
  T->setIdentity();
  if (frame.empty() || frame == frame_) return true;
  // Polled against the wall clock: Buffer's own timeout sleeps in ROS time, which does not
  // advance while the benchmark's simulator is paused.
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(tf_timeout_);
  std::string why;
  while (!tf_buffer_->canTransform(frame_, frame, stamp, &why)) {
    if (ros::WallTime::now() >= end) {
      std::ostringstream os;
      os << "frame '" << frame << "' is not the planning frame '" << frame_
         << "' and tf2 has no transform between them within " << tf_timeout_ << " s"
         << (why.empty() ? "" : ": " + why);
      *error = os.str();
      return false;
    }
    ros::WallDuration(0.005).sleep();
    why.clear();
  }
  try {
    const auto ts = tf_buffer_->lookupTransform(frame_, frame, stamp);
    const auto& q = ts.transform.rotation;
    const auto& t = ts.transform.translation;
    T->linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    T->translation() = Vec3(t.x, t.y, t.z);
  } catch (const tf2::TransformException& e) {
    *error = "frame '" + frame + "': " + e.what();
    return false;
  }
  if (!T->matrix().allFinite()) {
    *error = "frame '" + frame + "': the transform to '" + frame_ + "' is not finite";
    return false;
  }
  return true;
}

PlanningMapHolder::Built PlanningMapHolder::build(const sensor_msgs::PointCloud2& msg,
                                                  const NodeConfig& c) {
  Built b;
  Eigen::Isometry3d T;
  if (!toPlanningFrame(msg.header.frame_id, msg.header.stamp, &T, &b.error)) return b;
  // Key: the message's content (not only its stamp: tests and tools republish stamp 0),
  // the transform into the planning frame and the map-relevant configuration.
  uint64_t h = fnv1a64(topic_);
  h = fnv1a64(msg.header.frame_id, h);
  const uint32_t dims[] = {msg.header.stamp.sec, msg.header.stamp.nsec, msg.height, msg.width,
                           msg.point_step, msg.row_step, msg.is_bigendian};
  h = fnv1a64(dims, sizeof dims, h);
  for (const auto& f : msg.fields) {
    h = fnv1a64(f.name, h);
    const uint32_t fd[] = {f.offset, f.datatype, f.count};
    h = fnv1a64(fd, sizeof fd, h);
  }
  h = fnv1a64(msg.data.data(), msg.data.size(), h);
  h = fnv1a64(T.matrix().data(), sizeof(double) * 16, h);
  h = fnv1a64(c.map_hash + "|" + frame_, h);
  Stopwatch sw;
  auto out = SharedMapCache::instance().getOrBuild(hex64(h), [&]() {
    sw = Stopwatch();  // the build itself, not the wait for the cache
    std::vector<Vec3> pts;
    std::string err;
    if (!ros_conv::fromCloudMsg(msg, &pts, &err))
      return Result<PlanningMap>::failure(Status::kInvalidInput, err);
    if (T.matrix() != Eigen::Matrix4d::Identity())
      for (Vec3& p : pts) p = T * p;
    return buildPlanningMap(pts, c.cfg.pipeline, c.cfg.vehicle.radius);
  });
  b.map = out.map;
  b.error = out.error;
  b.built_here = out.built_here;
  if (b.built_here) b.seconds = sw.seconds();
  return b;
}

void PlanningMapHolder::commit(const sensor_msgs::PointCloud2& msg,
                               std::shared_ptr<const NodeConfig> c, const Built& b) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    map_ = b.map;
    config_ = std::move(c);
    rejected_.clear();
  }
  std_msgs::String st;
  st.data = "ok: " + std::to_string(static_cast<uint64_t>(msg.width) * msg.height) +
            " points, " + describe(msg) + ", " +
            (b.built_here ? "built in " + std::to_string(b.seconds) + " s" : "shared") +
            " (map_builds " + std::to_string(SharedMapCache::instance().builds()) + ")";
  status_pub_.publish(st);
  if (on_map_) on_map_(b.map, msg.header);
  ready_pub_.publish(msg.header);
}

void PlanningMapHolder::reject(const sensor_msgs::PointCloud2& msg, const std::string& reason) {
  // Planning on the previous map would answer "success" for a map nobody published any more.
  const std::string what = "the last map (" + describe(msg) + ") was rejected: " + reason;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    map_.reset();
    rejected_ = what;
  }
  ROS_ERROR_STREAM(who_ << ": " << what << "; requests fail until a valid map arrives");
  std_msgs::String st;
  st.data = "rejected: " + reason;
  status_pub_.publish(st);
}

void PlanningMapHolder::onCloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
  std::lock_guard<std::mutex> update(update_mutex_);
  last_cloud_ = msg;
  auto c = snapshot().config;
  Built b = build(*msg, *c);
  if (!b.map)
    reject(*msg, b.error);
  else
    commit(*msg, c, b);
}

bool PlanningMapHolder::onReload(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> update(update_mutex_);
  std::string err;
  auto next = readConfig(&err);
  if (!next) {
    res.success = false;
    res.message = "reload failed, the previous configuration stays: " + err;
    ROS_WARN_STREAM(who_ << ": " << res.message);
    return true;
  }
  const auto prev = snapshot();
  std::string what = "config " + next->hash;
  if (last_cloud_ && (next->map_hash != prev.config->map_hash || !prev.map)) {
    Built b = build(*last_cloud_, *next);
    if (!b.map && prev.map) {  // keep a usable map and the configuration it was built with
      res.success = false;
      res.message = "reload failed, the previous configuration stays: the map does not build "
                    "with it: " + b.error;
      ROS_WARN_STREAM(who_ << ": " << res.message);
      return true;
    }
    if (b.map) {
      commit(*last_cloud_, next, b);
      what += ", map rebuilt";
    } else {
      std::lock_guard<std::mutex> lock(mutex_);
      config_ = next;
    }
  } else {
    std::lock_guard<std::mutex> lock(mutex_);
    config_ = next;
  }
  publishConfig(*next);
  res.success = true;
  res.message = "reloaded: " + what;
  ROS_INFO_STREAM(who_ << ": " << res.message);
  return true;
}

PlanningMapHolder::Snapshot PlanningMapHolder::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Snapshot s;
  s.config = config_;
  s.map = map_;
  if (!map_)
    s.no_map_reason = rejected_.empty() ? "no map received yet" : "no valid map loaded: " + rejected_;
  return s;
}

// ---------------------------------------------------------------------------------------

FrontEndServer::FrontEndServer(ros::NodeHandle nh, ros::NodeHandle pnh) {
  pnh.param<std::string>("frontend", default_frontend_, "jps");
  pnh.param<std::string>("backend", default_backend_, "gcopter");
  pub_ = nh.advertise<quadplan::PlannedPath>("path", 10);
  markers_ = nh.advertise<visualization_msgs::MarkerArray>("path_markers", 1, true);
  path_viz_ = nh.advertise<nav_msgs::Path>("path_viz", 1, true);
  inflated_ = nh.advertise<sensor_msgs::PointCloud2>(
      "inflated_map", 1, [this](const ros::SingleSubscriberPublisher&) { publishInflatedIfWanted(); },
      ros::SubscriberStatusCallback(), ros::VoidConstPtr(), true);
  map_.setMapCallback([this](const std::shared_ptr<const PlanningMap>& m,
                             const std_msgs::Header& h) { onMapInstalled(m, h); });
  if (!map_.init(nh, pnh, "frontend", {"frontend", "backend"})) return;
  sub_ = nh.subscribe("plan_request", 10, &FrontEndServer::onRequest, this);
  selection_sub_ = nh.subscribe("planner_selection", 1, &FrontEndServer::onSelection, this);
  ok_ = true;
}

void FrontEndServer::onMapInstalled(const std::shared_ptr<const PlanningMap>& map,
                                    const std_msgs::Header& header) {
  {
    std::lock_guard<std::mutex> lock(inflated_mutex_);
    inflated_map_ = map;
    inflated_header_ = header;
    inflated_sent_ = false;
  }
  publishInflatedIfWanted();
}

void FrontEndServer::publishInflatedIfWanted() {
  std::lock_guard<std::mutex> lock(inflated_mutex_);
  if (inflated_sent_ || !inflated_map_ || inflated_.getNumSubscribers() == 0) return;
  const VoxelGrid& g = *inflated_map_->inflated;
  std::vector<Vec3> pts;
  const Vec3i d = g.dims();
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x)
        if (g.occupied(Vec3i(x, y, z))) pts.push_back(g.center(Vec3i(x, y, z)));
  sensor_msgs::PointCloud2 msg = ros_conv::toCloudMsg(pts, map_.frame());
  msg.header.stamp = inflated_header_.stamp;
  inflated_.publish(msg);
  inflated_sent_ = true;
}

void FrontEndServer::onSelection(const PlannerSelectionConstPtr& sel) {
  if (!frontEndRegistry().has(sel->frontend) || !backEndRegistry().has(sel->backend)) {
    ROS_ERROR_STREAM("frontend: planner_selection " << sel->frontend << "+" << sel->backend
                     << " ignored: not registered (front-ends: "
                     << frontEndRegistry().namesJoined() << "; back-ends: "
                     << backEndRegistry().namesJoined() << ")");
    return;
  }
  std::lock_guard<std::mutex> lock(defaults_mutex_);
  if (sel->frontend == default_frontend_ && sel->backend == default_backend_) return;
  ROS_INFO_STREAM("frontend: default planners " << default_frontend_ << "+" << default_backend_
                  << " -> " << sel->frontend << "+" << sel->backend << " (" << sel->reason
                  << ")");
  default_frontend_ = sel->frontend;
  default_backend_ = sel->backend;
}

namespace {
// The node's own share of a stage's latency: from the callback's entry to the publish call
// (decoding done by roscpp before it, and the wire after it, are not in it). The orchestrator
// splits a stage's node overhead into this part minus the stage's compute and the transport,
// and times the next stage from `node_published_wall` (s since the epoch: the wall clock is
// the one all nodes of a machine share; ROS time is the simulator's paused clock).
void appendHandlingTime(std::vector<diagnostic_msgs::KeyValue>* stats, const Stopwatch& sw) {
  for (auto& kv : ros_conv::statsToMsg({{"node_handling", sw.seconds()},
                                        {"node_published_wall", ros::WallTime::now().toSec()}}))
    stats->push_back(std::move(kv));
}
}  // namespace

void FrontEndServer::onRequest(const PlanRequestConstPtr& req) {
  const Stopwatch handling;
  quadplan::PlannedPath out;
  out.header.frame_id = map_.frame();
  out.header.stamp = ros::Time::now();
  out.request_id = req->request_id;
  {
    std::lock_guard<std::mutex> lock(defaults_mutex_);
    out.planner = req->frontend.empty() ? default_frontend_ : req->frontend;
    out.backend = req->backend.empty() ? default_backend_ : req->backend;
  }
  out.seed = req->seed;
  const auto snap = map_.snapshot();
  const PipelineConfig& cfg = snap.config->cfg;
  out.config_hash = snap.config->hash;
  auto lease = planners_.take(frontEndRegistry(), out.planner, cfg.plannerYaml(out.planner),
                              snap.config->hash);
  FrontEnd* planner = lease.planner.get();
  State start, goal;
  start.pos = ros_conv::fromPoint(req->start);
  start.vel = ros_conv::fromVector3(req->start_velocity);
  start.acc = ros_conv::fromVector3(req->start_acceleration);
  goal.pos = ros_conv::fromPoint(req->goal);
  goal.vel = ros_conv::fromVector3(req->goal_velocity);
  Eigen::Isometry3d T;
  std::string frame_error;
  std::optional<Path> shown;  // the path the markers draw (success only)
  auto fail = [&](Status s, const std::string& message) {
    out.result = ros_conv::toStageStatus("frontend", s);
    out.status = ros_conv::stageStatusString("frontend", s);
    out.message = message;
  };
  if (!snap.map) {
    fail(Status::kInvalidInput, snap.no_map_reason);
  } else if (!lease.error.empty()) {
    fail(Status::kInvalidInput, lease.error);
  } else if (!planner) {
    fail(Status::kUnknownName, "unknown front-end '" + out.planner +
                                   "' (known: " + frontEndRegistry().namesJoined() + ")");
  } else if (!allFinite(start.pos) || !allFinite(start.vel) || !allFinite(start.acc) ||
             !allFinite(goal.pos) || !allFinite(goal.vel)) {
    fail(Status::kInvalidInput, "start or goal state is not finite");
  } else if (!map_.toPlanningFrame(req->header.frame_id, req->header.stamp, &T, &frame_error)) {
    fail(Status::kInvalidInput, "request: " + frame_error);
  } else {
    // Positions move with the frame, velocities and accelerations turn with it.
    start.pos = T * start.pos;
    goal.pos = T * goal.pos;
    start.vel = T.linear() * start.vel;
    start.acc = T.linear() * start.acc;
    goal.vel = T.linear() * goal.vel;
    out.goal = ros_conv::toPoint(goal.pos);
    out.goal_given = true;
    out.goal_velocity = ros_conv::toVector3(goal.vel);
    out.params = lease.params;
    auto r = runFrontEndStage(*planner, *snap.map, start, goal, req->seed, cfg);
    out.result = ros_conv::toStageStatus("frontend", r.status);
    out.status = ros_conv::stageStatusString("frontend", r.status);
    out.message = r.message;
    out.compute_time = r.stats["time"];
    out.stats = ros_conv::statsToMsg(r.stats);
    if (r.ok()) {
      quadplan::PlannedPath p = ros_conv::toPathMsg(r.value);
      out.positions = p.positions;
      out.velocities = p.velocities;
      out.accelerations = p.accelerations;
      out.times = p.times;
      shown = r.value;
    }
  }
  planners_.give(out.planner, snap.config->hash, std::move(lease));
  // The answer first: the markers are for people, the next stage is waiting.
  appendHandlingTime(&out.stats, handling);
  pub_.publish(out);
  if (shown) {
    markers_.publish(marker_set_.replace(
        {out.planner, "start", "goal"},
        ros_conv::pathMarkers(*shown, start.pos, goal.pos, map_.frame(), out.planner)));
    path_viz_.publish(ros_conv::toNavPath(*shown, map_.frame(), out.header.stamp));
  }
  if (out.status != "success") {
    markers_.publish(marker_set_.replace({out.planner}, {}));  // no stale path of this planner
    ROS_WARN_STREAM("frontend: request " << req->request_id << ": " << out.status << " "
                                         << out.message);
  }
}

// ---------------------------------------------------------------------------------------

CorridorServer::CorridorServer(ros::NodeHandle nh, ros::NodeHandle pnh) {
  if (!map_.init(nh, pnh, "corridor", {})) return;
  pub_ = nh.advertise<quadplan::SafeCorridor>("corridor", 10);
  markers_ = nh.advertise<visualization_msgs::MarkerArray>("corridor_markers", 1, true);
  sub_ = nh.subscribe("path", 10, &CorridorServer::onPath, this);
  ok_ = true;
}

void CorridorServer::onPath(const quadplan::PlannedPathConstPtr& path) {
  const Stopwatch handling;
  quadplan::SafeCorridor out;
  out.header.frame_id = map_.frame();
  out.header.stamp = ros::Time::now();
  out.request_id = path->request_id;
  out.reference = *path;
  const auto snap = map_.snapshot();
  const PipelineConfig& cfg = snap.config->cfg;
  out.generator = cfg.pipeline.corridor;
  out.config_hash = snap.config->hash;
  if (path->status != "success") {  // forward the upstream failure
    out.result = path->result;
    out.status = path->status;
    out.message = path->message;
    markers_.publish(marker_set_.replace({path->planner}, {}));
    pub_.publish(out);
    return;
  }
  auto lease = generators_.take(corridorRegistry(), out.generator,
                                cfg.plannerYaml(out.generator), snap.config->hash);
  CorridorGenerator* gen = lease.planner.get();
  auto fail = [&](Status s, const std::string& message) {
    out.result = ros_conv::toStageStatus("corridor", s);
    out.status = ros_conv::stageStatusString("corridor", s);
    out.message = message;
  };
  Corridor shown;  // what corridor_markers draws for this front-end: empty on failure
  if (!snap.map) {
    fail(Status::kInvalidInput, snap.no_map_reason);
  } else if (!lease.error.empty()) {
    fail(Status::kInvalidInput, lease.error);
  } else if (!gen) {
    fail(Status::kUnknownName, "unknown corridor generator '" + out.generator + "'");
  } else if (!path->header.frame_id.empty() && path->header.frame_id != map_.frame()) {
    fail(Status::kInvalidInput, "path in frame '" + path->header.frame_id +
                                    "', not the planning frame '" + map_.frame() + "'");
  } else {
    out.params = lease.params;
    auto r = runCorridorStage(*gen, ros_conv::fromPathMsg(*path), *snap.map, cfg);
    out.result = ros_conv::toStageStatus("corridor", r.status);
    out.status = ros_conv::stageStatusString("corridor", r.status);
    out.message = r.message;
    out.compute_time = r.stats["time"];
    out.stats = ros_conv::statsToMsg(r.stats);
    if (r.ok()) {
      quadplan::SafeCorridor c = ros_conv::toCorridorMsg(r.value);
      out.polytopes = c.polytopes;
      out.t_start = c.t_start;
      out.t_end = c.t_end;
      shown = r.value;
    }
  }
  generators_.give(out.generator, snap.config->hash, std::move(lease));
  appendHandlingTime(&out.stats, handling);
  pub_.publish(out);  // before the markers: the back-end is waiting
  markers_.publish(marker_set_.replace(
      {path->planner}, ros_conv::corridorMarkers(shown, map_.frame(), path->planner)));
}

// ---------------------------------------------------------------------------------------

namespace {
// trajectory_markers namespace: one per front-end + back-end combination.
std::string trajectoryNamespace(const quadplan::SafeCorridor& c) {
  return c.reference.planner + "+" + c.reference.backend;
}
}  // namespace

BackEndServer::BackEndServer(ros::NodeHandle nh, ros::NodeHandle pnh) {
  if (!map_.init(nh, pnh, "backend", {})) return;
  pub_ = nh.advertise<quadplan::PolynomialTrajectory>("trajectory", 10);
  markers_ = nh.advertise<visualization_msgs::MarkerArray>("trajectory_markers", 1, true);
  sub_ = nh.subscribe("corridor", 10, &BackEndServer::onCorridor, this);
  ok_ = true;
}

void BackEndServer::onCorridor(const quadplan::SafeCorridorConstPtr& corridor) {
  const Stopwatch handling;
  quadplan::PolynomialTrajectory out;
  const std::string name = corridor->reference.backend;
  const std::string& frame = map_.frame();
  const auto snap = map_.snapshot();
  const PipelineConfig& cfg = snap.config->cfg;
  if (corridor->status != "success") {
    out.header.frame_id = frame;
    out.request_id = corridor->request_id;
    out.source = name;
    out.result = corridor->result;
    out.status = corridor->status;
    out.message = corridor->message;
    out.config_hash = snap.config->hash;
    markers_.publish(marker_set_.replace({trajectoryNamespace(*corridor)}, {}));
    pub_.publish(out);
    return;
  }
  ConfiguredPlanners<BackEnd>::Lease lease;
  if (name != "none")
    lease = backends_.take(backEndRegistry(), name, cfg.plannerYaml(name), snap.config->hash);
  BackEnd* backend = lease.planner.get();
  Status code = Status::kSuccess;
  std::string stage = "backend", message, params;
  std::map<std::string, double> stats;
  Trajectory traj;
  if (!snap.map) {
    code = Status::kInvalidInput;
    message = snap.no_map_reason;
  } else if (!lease.error.empty()) {
    code = Status::kInvalidInput;
    message = lease.error;
  } else if (name != "none" && !backend) {
    code = Status::kUnknownName;
    message = "unknown back-end '" + name + "' (known: " + backEndRegistry().namesJoined() +
              ", none)";
  } else if (!corridor->header.frame_id.empty() && corridor->header.frame_id != frame) {
    code = Status::kInvalidInput;
    message = "corridor in frame '" + corridor->header.frame_id + "', not the planning frame '" +
              frame + "'";
  } else {
    params = lease.params;
    const Path ref = ros_conv::fromPathMsg(corridor->reference);
    const Vec3 goal_velocity = ros_conv::fromVector3(corridor->reference.goal_velocity);
    auto r = runBackEndStage(backend, ref, ros_conv::fromCorridorMsg(*corridor), *snap.map,
                             cfg, goal_velocity);
    stats = r.stats;
    code = r.status;
    message = r.message;
    if (r.ok()) {
      traj = r.value;
      Stopwatch sw;
      const TrajectoryCheckReport check =
          runValidationStage(traj, ref, *snap.map, cfg, goal_velocity);
      stats["validation_time"] = sw.seconds();
      stats["max_speed"] = check.max_speed;
      stats["max_acc"] = check.max_acc;
      stats["collision"] = check.find("map") && !check.find("map")->ok ? 1.0 : 0.0;
      stats["traj_duration"] = traj.duration();
      stats["jerk_integral"] = traj.integralSquaredDerivative(3);
      // The independent verdict too (the same rule as runEpisode: both must pass).
      Stopwatch vw;
      const Vec3 goal = ros_conv::fromPoint(corridor->reference.goal);
      const VerifyReport ver =
          runVerifyStage(traj, *snap.map, cfg, corridor->reference.goal_given ? &goal : nullptr,
                         goal_velocity);
      stats["verify_time"] = vw.seconds();
      stats["verify_ok"] = ver.ok ? 1.0 : 0.0;
      stats["min_clearance"] = ver.min_clearance;
      if (!check.ok) {
        stage = "validation";
        code = Status::kValidationFailed;
        message = check.message;
      } else if (!ver.ok) {
        stage = "verify";
        code = Status::kValidationFailed;
        message = ver.message;
      }
    }
  }
  if (!traj.empty()) out = ros_conv::toTrajectoryMsg(traj, frame, ros::Time::now());
  out.header.frame_id = frame;
  out.header.stamp = ros::Time::now();
  out.request_id = corridor->request_id;
  out.source = name;
  out.result = ros_conv::toStageStatus(stage, code);
  out.status = ros_conv::stageStatusString(stage, code);
  out.message = message;
  out.compute_time = stats["time"];
  out.stats = ros_conv::statsToMsg(stats);
  out.params = params;
  out.config_hash = snap.config->hash;
  backends_.give(name, snap.config->hash, std::move(lease));
  appendHandlingTime(&out.stats, handling);
  pub_.publish(out);  // before the markers: the orchestrator and the tracker are waiting
  markers_.publish(marker_set_.replace(
      {trajectoryNamespace(*corridor)},
      ros_conv::trajectoryMarkers(traj, frame, cfg.pipeline.limits.v_max,
                                  trajectoryNamespace(*corridor))));
}

}  // namespace quadplan
