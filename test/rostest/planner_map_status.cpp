// rostest: after a malformed `map`, the planner nodes answer "no valid map loaded" instead of
// planning on the previous map, publish the rejection on ~map_status, and recover on the next
// valid map.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/Header.h>
#include <std_msgs/String.h>

#include <map>
#include <string>

#include "quadplan/PlanRequest.h"
#include "quadplan/PlannedPath.h"
#include "quadplan/PolynomialTrajectory.h"
#include "quadplan/ros/conversions.h"

namespace {

const char* kNodes[] = {"frontend", "corridor", "backend"};

class PlannerMapStatus : public ::testing::Test {
 protected:
  void SetUp() override {
    map_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("map", 1, true);
    req_pub_ = nh_.advertise<quadplan::PlanRequest>("plan_request", 10);
    path_sub_ = nh_.subscribe<quadplan::PlannedPath>(
        "path", 10, [this](const quadplan::PlannedPath::ConstPtr& m) { paths_[m->request_id] = *m; });
    traj_sub_ = nh_.subscribe<quadplan::PolynomialTrajectory>(
        "trajectory", 10,
        [this](const quadplan::PolynomialTrajectory::ConstPtr& m) { trajs_[m->request_id] = *m; });
    for (const char* n : kNodes) {
      status_subs_.push_back(nh_.subscribe<std_msgs::String>(
          std::string(n) + "/map_status", 1,
          [this, n](const std_msgs::String::ConstPtr& m) { status_[n] = m->data; }));
    }
  }

  template <class Pred>
  bool spinUntil(Pred pred, double timeout_s) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::ok() && ros::WallTime::now() < end) {
      ros::spinOnce();
      if (pred()) return true;
      ros::WallDuration(0.01).sleep();
    }
    return false;
  }

  // Publishes a map and waits until every node's ~map_status starts with `expect`.
  void publishMap(const sensor_msgs::PointCloud2& msg, const std::string& expect) {
    for (const char* n : kNodes) status_.erase(n);
    map_pub_.publish(msg);
    ASSERT_TRUE(spinUntil(
        [&] {
          for (const char* n : kNodes) {
            auto it = status_.find(n);
            if (it == status_.end() || it->second.rfind(expect, 0) != 0) return false;
          }
          return true;
        },
        30.0))
        << "map_status: frontend '" << status_["frontend"] << "', corridor '"
        << status_["corridor"] << "', backend '" << status_["backend"] << "'";
  }

  // Sends a request and returns the front-end path and the final trajectory answer.
  void request(uint64_t id, quadplan::PlannedPath* path, quadplan::PolynomialTrajectory* traj) {
    ASSERT_TRUE(spinUntil([&] { return req_pub_.getNumSubscribers() > 0; }, 30.0));
    quadplan::PlanRequest r;
    r.request_id = id;
    r.start.x = -5.0;
    r.start.y = 0.0;
    r.start.z = 1.5;
    r.goal.x = 5.0;
    r.goal.y = 0.0;
    r.goal.z = 1.5;
    r.frontend = "jps";
    r.backend = "none";
    req_pub_.publish(r);
    ASSERT_TRUE(spinUntil([&] { return paths_.count(id) && trajs_.count(id); }, 60.0))
        << "no answer to request " << id;
    *path = paths_[id];
    *traj = trajs_[id];
  }

  static sensor_msgs::PointCloud2 validMap() {
    // A short wall across y at x = 0 (the path goes around it).
    std::vector<quadplan::Vec3> pts;
    for (double y = -1.0; y <= 1.0; y += 0.05)
      for (double z = 0.0; z <= 3.0; z += 0.05) pts.emplace_back(0.0, y, z);
    return quadplan::ros_conv::toCloudMsg(pts, "map");
  }

  ros::NodeHandle nh_;
  ros::Publisher map_pub_, req_pub_;
  ros::Subscriber path_sub_, traj_sub_;
  std::vector<ros::Subscriber> status_subs_;
  std::map<uint64_t, quadplan::PlannedPath> paths_;
  std::map<uint64_t, quadplan::PolynomialTrajectory> trajs_;
  std::map<std::string, std::string> status_;
};

TEST_F(PlannerMapStatus, RejectedMapIsNotPlannedOnAndRecovers) {
  quadplan::PlannedPath path;
  quadplan::PolynomialTrajectory traj;

  publishMap(validMap(), "ok:");
  request(1, &path, &traj);
  EXPECT_EQ(path.status, "success") << path.message;
  EXPECT_EQ(traj.status, "success") << traj.message;

  // Malformed: the data is shorter than width x point_step.
  sensor_msgs::PointCloud2 bad = validMap();
  bad.data.resize(bad.data.size() / 2);
  bad.header.stamp = ros::Time(42.0);
  publishMap(bad, "rejected:");
  EXPECT_NE(status_["frontend"].find("data size"), std::string::npos) << status_["frontend"];
  request(2, &path, &traj);
  EXPECT_EQ(path.status, "frontend:invalid_input");
  EXPECT_NE(path.message.find("no valid map loaded"), std::string::npos) << path.message;
  EXPECT_NE(path.message.find("rejected"), std::string::npos) << path.message;
  EXPECT_NE(traj.status, "success");  // the failure travels down to the last answer
  EXPECT_EQ(traj.status, path.status);

  publishMap(validMap(), "ok:");
  request(3, &path, &traj);
  EXPECT_EQ(path.status, "success") << path.message;
  EXPECT_EQ(traj.status, "success") << traj.message;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "planner_map_status_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
