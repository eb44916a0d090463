// quadrotor_simulator: thin ROS wrapper around quadplan::Simulator. It is the clock source:
// it publishes /clock and runs either in lock-step with the controller (each control period
// is simulated once a rotor command stamped with the current time arrives, or after
// ~lockstep_timeout wall seconds) or free-running at ~real_time_factor. Reports collisions of
// the vehicle sphere with a map received on `map` (sensor_msgs/PointCloud2, latched).
// Commands: rotor speeds on `rotor_speed_cmd`, or attitude + collective thrust on
// `attitude_cmd` (quadplan/AttitudeCommand, thrust <= 0 = disarmed) for the simulated inner
// attitude-rate loop; the latest command of either kind is flown, and both count for
// lock-step. Disturbances (odometry noise, latency, rotor drag, wind, inner-loop gains) are
// the `flight` profile of ~vehicle_config (pipeline.yaml: flight.profile, or ~profile).
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <std_srvs/SetBool.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "quadplan/AttitudeCommand.h"
#include "quadplan/RotorSpeeds.h"
#include "quadplan/SetState.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/eval/flight.h"
#include "quadplan/map/voxel_grid.h"
#include "quadplan/ros/conversions.h"
#include "quadplan/ros/trajectory_conversions.h"
#include "quadplan/sim/odometry.h"
#include "quadplan/sim/simulator.h"

namespace quadplan {
namespace {

class SimulatorNode {
 public:
  explicit SimulatorNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh) {
    std::string config, sim_config;
    if (!pnh.getParam("vehicle_config", config)) fail("~vehicle_config (YAML path) is required");
    // section `vehicle` of config/pipeline.yaml; `simulator` of ~sim_config (simulator.yaml)
    pnh.param<std::string>("sim_config", sim_config, config);
    auto vp = loadYamlFile<VehicleModel>(config, "vehicle");
    if (!vp.ok()) fail(vp.message);
    auto sp = loadYamlFile<SimParams>(sim_config, "simulator");
    if (!sp.ok()) fail(sp.message);
    vp_ = vp.value;
    robot_radius_ = vp_.radius;  // the vehicle's sphere, as in planning and the checks
    sp_ = sp.value;
    pnh.param("ground_enabled", sp_.ground_enabled, true);
    pnh.param("ground_height", sp_.ground_height, sp_.ground_height);
    // Disturbance profile: the `flight` section of the vehicle config (pipeline.yaml), so the
    // ROS flight and the in-process flight run the same models and values.
    auto fo = loadYamlFile<FlightOptions>(config, "flight");
    if (!fo.ok()) fail(fo.message);
    FlightOptions flight = fo.value;
    pnh.param<std::string>("profile", flight.profile, flight.profile);
    int seed = 0;
    pnh.param("seed", seed, 0);
    const std::string ferr = flight.validate();
    if (!ferr.empty()) fail(ferr);
    dp_ = flight.disturbance();
    profile_ = flight.profile;
    powertrain_efficiency_ = flight.powertrain_efficiency;
    // What flies, for the flight records of a ROS sweep (the batch flight reports the same).
    pnh.setParam("active_profile", profile_);
    pnh.setParam("active_disturbance", toYaml(dp_));
    seed_ = static_cast<uint64_t>(seed);
    const std::string err = Simulator::check(vp_, sp_, dp_);
    if (!err.empty()) fail(err);

    pnh.param<std::string>("frame_id", frame_id_, "map");
    pnh.param<std::string>("child_frame_id", child_frame_id_, "base_link");
    std::string twist;
    pnh.param<std::string>("twist_frame", twist, "child");
    if (!ros_conv::twistFrameFromString(twist, &twist_frame_))
      fail("~twist_frame must be 'child' or 'parent'");
    pnh.param("publish_tf", publish_tf_, true);
    pnh.param("control_rate", control_rate_, 500.0);
    pnh.param("lockstep", lockstep_, true);
    pnh.param("lockstep_timeout", lockstep_timeout_, 1.0);
    pnh.param("real_time_factor", real_time_factor_, 1.0);
    pnh.param("initial_time", initial_time_, 1.0);
    pnh.param("map_resolution", map_resolution_, 0.1);
    pnh.param("stop_on_collision", stop_on_collision_, true);
    // The map floor (ground_height) is an obstacle like any other, as in the in-process flight:
    // once a map is loaded and the vehicle is airborne (the sphere clear of the floor),
    // touching it with the sphere is a crash. Without a map, take-off and landing on the
    // ground plane are normal (only a hard impact is a crash).
    pnh.param("floor_is_obstacle", floor_is_obstacle_, true);
    std::vector<double> p0{0.0, 0.0, 0.0};
    pnh.param("initial_position", p0, p0);
    double yaw0 = 0.0;
    pnh.param("initial_yaw", yaw0, 0.0);
    const double ratio = sp_.rate / control_rate_;
    if (!(control_rate_ > 0.0) || std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0)
      fail("~control_rate must divide the simulator rate");
    if (p0.size() != 3) fail("~initial_position must have 3 entries");
    if (!(map_resolution_ > 0.0) || !(lockstep_timeout_ > 0.0) ||
        !(initial_time_ > 0.0))
      fail("~map_resolution, ~lockstep_timeout and ~initial_time must be positive");
    steps_per_period_ = static_cast<int>(std::lround(ratio));

    seedDisturbances(seed_);
    SimState s;
    s.pos = Vec3(p0[0], p0[1], p0[2]);
    s.att = Eigen::Quaterniond(Eigen::AngleAxisd(yaw0, Vec3::UnitZ()));
    sim_->setState(s);
    sim_->setTime(initial_time_);
    sensor_->reset(sim_->time(), sim_->state());

    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    truth_pub_ = nh.advertise<nav_msgs::Odometry>("ground_truth/odom", 10);
    rotor_pub_ = nh.advertise<quadplan::RotorSpeeds>("rotor_speeds", 10);
    collision_pub_ = nh.advertise<geometry_msgs::PointStamped>("collision", 1, /*latch=*/true);
    const auto hints = ros::TransportHints().tcpNoDelay();
    cmd_sub_ = nh.subscribe("rotor_speed_cmd", 10, &SimulatorNode::onCommand, this, hints);
    att_sub_ = nh.subscribe("attitude_cmd", 10, &SimulatorNode::onAttitudeCommand, this, hints);
    map_ready_pub_ = pnh.advertise<std_msgs::Header>("map_ready", 1, /*latch=*/true);
    map_sub_ = nh.subscribe("map", 1, &SimulatorNode::onMap, this);
    set_state_srv_ = nh.advertiseService("set_state", &SimulatorNode::onSetState, this);
    // Paused, the simulator neither steps nor publishes (the clock stops), so a benchmark can
    // plan without a lock-stepped sim + tracker pair competing for the CPU.
    pnh.param("paused", paused_, false);
    pause_srv_ = nh.advertiseService("pause", &SimulatorNode::onPause, this);
    ROS_INFO("quadrotor_simulator: %s, profile %s, %.0f Hz RK4, odometry/control %.0f Hz, %s",
             config.c_str(), profile_.c_str(), sp_.rate, control_rate_,
             lockstep_ ? "lock-step with rotor_speed_cmd"
                       : ("real-time factor " + std::to_string(real_time_factor_)).c_str());
  }

  void run() {
    const double period = 1.0 / control_rate_;
    const ros::WallTime wall0 = ros::WallTime::now();
    const double t0 = sim_->time();
    auto* queue = ros::getGlobalCallbackQueue();
    while (ros::ok()) {
      if (paused_) {
        queue->callAvailable(ros::WallDuration(0.01));
        continue;
      }
      publishClock();
      publishState();
      const ros::WallTime wait_start = ros::WallTime::now();
      if (lockstep_) {
        // Wait for the command answering this odometry (stamp >= now), then step.
        while (ros::ok() && last_cmd_stamp_ < sim_->time() - 1e-6 &&
               (ros::WallTime::now() - wait_start).toSec() < lockstep_timeout_) {
          queue->callAvailable(ros::WallDuration(0.0005));
        }
      } else {
        queue->callAvailable(ros::WallDuration(0.0));
        if (real_time_factor_ > 0.0) {
          const double due = (sim_->time() + period - t0) / real_time_factor_;
          const double ahead = due - (ros::WallTime::now() - wall0).toSec();
          if (ahead > 0.0) ros::WallDuration(ahead).sleep();
        }
      }
      for (int i = 0; i < steps_per_period_; ++i) stepOnce();
    }
  }

 private:
  [[noreturn]] static void fail(const std::string& why) {
    ROS_FATAL("quadrotor_simulator: %s", why.c_str());
    ros::shutdown();
    std::exit(2);
  }

  void stepOnce() {
    if (crashed_ && stop_on_collision_) {  // the episode ended: hold still, keep the clock
      sim_->setTime(sim_->time() + sim_->dt());
      return;
    }
    energy_j_ += electricalPower(vp_, sim_->state().rpm, powertrain_efficiency_) * sim_->dt();
    rpm3_integral_ += sim_->state().rpm.array().cube().mean() * sim_->dt();
    sim_->step();
    sensor_->observe(sim_->time(), sim_->state());
    const SimState& s = sim_->state();
    if (!s.pos.allFinite()) reportCrash("non-finite state");
    if (checker_ && checker_->collides(s.pos)) reportCrash("collision with the map");
    if (floor_is_obstacle_ && map_loaded_) {
      const bool touches = sphereTouchesFloor(s.pos, sp_.ground_height, robot_radius_);
      if (!touches) airborne_ = true;
      if (touches && airborne_) reportCrash("touched the map floor");
    }
    if (sim_->maxImpactSpeed() > sp_.ground_crash_speed && !ground_reported_) {
      ground_reported_ = true;
      reportCrash("ground impact at " + std::to_string(sim_->maxImpactSpeed()) + " m/s");
    }
  }

  bool onPause(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    paused_ = req.data;
    res.success = true;
    res.message = paused_ ? "paused" : "running";
    return true;
  }

  void reportCrash(const std::string& why) {
    if (crashed_) return;
    crashed_ = true;
    const SimState& s = sim_->state();
    ROS_ERROR("quadrotor_simulator: crash at t=%.3f (%.2f, %.2f, %.2f): %s", sim_->time(),
              s.pos.x(), s.pos.y(), s.pos.z(), why.c_str());
    geometry_msgs::PointStamped m;
    m.header.stamp = ros::Time(sim_->time());
    m.header.frame_id = frame_id_;
    m.point = ros_conv::toPoint(s.pos.allFinite() ? s.pos : Vec3::Zero());
    collision_pub_.publish(m);
    if (stop_on_collision_) {
      SimState frozen = s.pos.allFinite() ? s : SimState();
      frozen.vel.setZero();
      frozen.omega.setZero();
      frozen.rpm.setZero();
      const double t = sim_->time();
      sim_->setState(frozen);
      sim_->setTime(t);
      sim_->setCommand(Vec4::Zero(), false);
      sensor_->reset(t, sim_->state());
    }
  }

  void publishClock() {
    rosgraph_msgs::Clock c;
    c.clock = ros::Time(sim_->time());
    clock_pub_.publish(c);
  }

  void publishState() {
    const SimState& s = sim_->state();
    const ros::Time stamp(sim_->time());
    // Odometry is what the tracker would get (noise, filtered velocity, latency of the
    // profile), stamped now; tf and rotor_speeds show the true state.
    const OdometryEstimate& m = sensor_->output();
    // The true state, for measuring the flight (tracking error against ground truth, as the
    // in-process flight measures it); not for the controller.
    truth_pub_.publish(ros_conv::toOdometryMsg({s.pos, s.vel, s.att, s.omega}, stamp, frame_id_,
                                               child_frame_id_, twist_frame_));
    odom_pub_.publish(ros_conv::toOdometryMsg({m.pos, m.vel, m.att, m.omega}, stamp, frame_id_,
                                              child_frame_id_, twist_frame_));
    quadplan::RotorSpeeds r;
    r.header.stamp = stamp;
    r.header.frame_id = child_frame_id_;
    r.armed = sim_->armed();
    r.rpm.assign(s.rpm.data(), s.rpm.data() + 4);
    r.electrical_power = electricalPower(vp_, s.rpm, powertrain_efficiency_);
    r.energy = energy_j_;
    r.rpm3_integral = rpm3_integral_;
    rotor_pub_.publish(r);
    if (publish_tf_) {
      geometry_msgs::TransformStamped tf;
      tf.header.stamp = stamp;
      tf.header.frame_id = frame_id_;
      tf.child_frame_id = child_frame_id_;
      tf.transform.translation.x = s.pos.x();
      tf.transform.translation.y = s.pos.y();
      tf.transform.translation.z = s.pos.z();
      tf.transform.rotation.w = s.att.w();
      tf.transform.rotation.x = s.att.x();
      tf.transform.rotation.y = s.att.y();
      tf.transform.rotation.z = s.att.z();
      tf_.sendTransform(tf);
    }
  }

  void onCommand(const quadplan::RotorSpeeds::ConstPtr& msg) {
    if (msg->rpm.size() != 4) {
      ROS_WARN_THROTTLE(1.0, "quadrotor_simulator: rotor command with %zu entries ignored",
                        msg->rpm.size());
      return;
    }
    // The stamp counts even after a crash: it is what keeps lock-step going. Ignoring it left
    // the loop waiting ~lockstep_timeout per control period once crashed (a ground impact
    // after a teleport stalled the clock), though the commands themselves stay ignored.
    last_cmd_stamp_ = std::max(last_cmd_stamp_, msg->header.stamp.toSec());
    if (crashed_ && stop_on_collision_) return;
    sim_->setCommand(Vec4(msg->rpm[0], msg->rpm[1], msg->rpm[2], msg->rpm[3]), msg->armed);
  }

  void onAttitudeCommand(const quadplan::AttitudeCommand::ConstPtr& msg) {
    last_cmd_stamp_ = std::max(last_cmd_stamp_, msg->header.stamp.toSec());  // as onCommand
    if (crashed_ && stop_on_collision_) return;
    AttitudeSetpoint sp;
    sp.att = Eigen::Quaterniond(msg->orientation.w, msg->orientation.x, msg->orientation.y,
                                msg->orientation.z);
    sp.body_rate = Vec3(msg->body_rate.x, msg->body_rate.y, msg->body_rate.z);
    sp.thrust = msg->thrust;
    // Non-finite or zero-norm set-points are counted and ignored by the simulator.
    sim_->setAttitudeCommand(sp, std::isfinite(msg->thrust) && msg->thrust > 0.0);
  }

  void onMap(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::vector<Vec3> pts;
    std::string err;
    if (!ros_conv::fromCloudMsg(*msg, &pts, &err)) {
      ROS_ERROR("quadrotor_simulator: map ignored: %s", err.c_str());
      return;
    }
    pts.erase(std::remove_if(pts.begin(), pts.end(), [](const Vec3& p) { return !p.allFinite(); }),
              pts.end());
    map_loaded_ = true;
    if (pts.empty()) {
      checker_.reset();
      ROS_INFO("quadrotor_simulator: empty map, collision checking off");
      map_ready_pub_.publish(msg->header);
      return;
    }
    Vec3 lo = pts.front(), hi = pts.front();
    for (const Vec3& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    GridSpec spec;
    const double margin = robot_radius_ + 2.0 * map_resolution_;
    spec.origin = lo - Vec3::Constant(margin);
    spec.size = hi - lo + Vec3::Constant(2.0 * margin);
    spec.resolution = map_resolution_;
    auto grid = VoxelGrid::create(spec);
    if (!grid.ok()) {
      ROS_ERROR("quadrotor_simulator: map ignored: %s", grid.message.c_str());
      return;
    }
    grid.value.insertPoints(pts);
    map_ = std::make_unique<VoxelGrid>(std::move(grid.value));
    checker_ = std::make_unique<SphereCollisionChecker>(*map_, robot_radius_);
    ROS_INFO("quadrotor_simulator: collision map with %ld occupied voxels (%.2f m), radius %.2f m",
             static_cast<long>(map_->countOccupied()), map_resolution_, robot_radius_);
    map_ready_pub_.publish(msg->header);  // lets a benchmark fly only once the map is in
  }

  // (Re)creates the simulator and the sensor with the streams of `run_seed`, as the in-process
  // flight does for each run; the caller sets the state and time afterwards.
  void seedDisturbances(uint64_t run_seed) {
    const DisturbanceSeeds seeds = DisturbanceSeeds::fromRunSeed(run_seed);
    sim_ = std::make_unique<Simulator>(vp_, sp_, dp_, seeds.wind);
    sensor_ = std::make_unique<OdometrySensor>(dp_.odometry, sim_->dt(), seeds.sensor);
  }

  bool onSetState(quadplan::SetState::Request& req, quadplan::SetState::Response& res) {
    const auto& p = req.pose.position;
    const auto& q = req.pose.orientation;
    SimState s;
    s.pos = Vec3(p.x, p.y, p.z);
    Eigen::Quaterniond att(q.w, q.x, q.y, q.z);
    if (att.norm() < 1e-9) att = Eigen::Quaterniond::Identity();
    s.att = att.normalized();
    s.vel = Vec3(req.linear_velocity.x, req.linear_velocity.y, req.linear_velocity.z);
    s.omega = Vec3(req.angular_velocity.x, req.angular_velocity.y, req.angular_velocity.z);
    if (!s.pos.allFinite() || !s.vel.allFinite() || !s.omega.allFinite() ||
        !s.att.coeffs().allFinite()) {
      res.success = false;
      res.message = "set_state refused: non-finite values";
      return true;
    }
    s.rpm = Vec4::Constant(req.hover_rotors ? vp_.hoverRpm() : 0.0);
    const double t = sim_->time();
    if (req.reseed) seedDisturbances(req.seed);
    sim_->setState(s);
    sim_->setTime(t);
    sim_->setCommand(s.rpm, req.hover_rotors);
    sensor_->reset(t, sim_->state());  // a teleport: the estimator restarts there
    energy_j_ = 0.0;
    rpm3_integral_ = 0.0;
    crashed_ = false;
    ground_reported_ = false;
    airborne_ = false;
    res.success = true;
    res.message = "state set";
    ROS_INFO("quadrotor_simulator: state set to (%.2f, %.2f, %.2f)", s.pos.x(), s.pos.y(),
             s.pos.z());
    // Paused, nothing else would tell the tracker about the teleport: publish the state once
    // (same time stamp), so a benchmark can arm the tracker there before time runs again.
    if (paused_) publishState();
    return true;
  }

  ros::NodeHandle nh_;
  VehicleModel vp_;
  SimParams sp_;
  DisturbanceParams dp_;
  std::string profile_;
  uint64_t seed_ = 0;
  double powertrain_efficiency_ = 0.7;  // [-] FlightOptions::powertrain_efficiency
  double energy_j_ = 0.0;               // [J] electrical energy since the last set_state
  double rpm3_integral_ = 0.0;          // [RPM^3 s] integral of mean rpm^3 since then
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<OdometrySensor> sensor_;
  std::unique_ptr<VoxelGrid> map_;
  std::unique_ptr<SphereCollisionChecker> checker_;
  std::string frame_id_, child_frame_id_;
  ros_conv::TwistFrame twist_frame_ = ros_conv::TwistFrame::kChild;
  bool publish_tf_ = true, lockstep_ = true, stop_on_collision_ = true;
  double control_rate_ = 500.0, lockstep_timeout_ = 1.0, real_time_factor_ = 1.0;
  double initial_time_ = 1.0, map_resolution_ = 0.1, robot_radius_ = 0.0;
  int steps_per_period_ = 2;
  double last_cmd_stamp_ = -1.0;
  bool crashed_ = false, ground_reported_ = false;
  bool floor_is_obstacle_ = true, airborne_ = false, map_loaded_ = false;
  ros::Publisher clock_pub_, odom_pub_, truth_pub_, rotor_pub_, collision_pub_, map_ready_pub_;
  ros::Subscriber cmd_sub_, att_sub_, map_sub_;
  ros::ServiceServer set_state_srv_, pause_srv_;
  bool paused_ = false;
  tf2_ros::TransformBroadcaster tf_;
};

}  // namespace
}  // namespace quadplan

int main(int argc, char** argv) {
  ros::init(argc, argv, "quadrotor_simulator");
  ros::NodeHandle nh, pnh("~");
  quadplan::ros_conv::forwardLogToRosout();
  quadplan::SimulatorNode node(nh, pnh);
  node.run();
  return 0;
}
