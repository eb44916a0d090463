// rostest: map_generator_node + ecs_node produce an ECS message for a generated map, the
// regenerate service answers with the same ECS, and bad requests fail cleanly. Expected values
// are worked out here, independently of computeEcs: by hand for hand-built clouds, by a naive
// voxel count for the generated maze.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <array>
#include <cmath>
#include <functional>
#include <set>

#include "quadplan/ECS.h"
#include "quadplan/GenerateMap.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/mapgen/mapgen.h"
#include "quadplan/ros/conversions.h"

namespace {
using Pred = std::function<bool(const quadplan::ECS&)>;
quadplan::ECS::ConstPtr waitForEcs(ros::NodeHandle& nh, const Pred& pred, double timeout) {
  quadplan::ECS::ConstPtr found;
  auto sub = nh.subscribe<quadplan::ECS>("ecs", 10, [&](const quadplan::ECS::ConstPtr& m) {
    if (!found && pred(*m)) found = m;
  });
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (found) return found;
    ros::WallDuration(0.02).sleep();
  }
  return nullptr;
}
quadplan::ECS::ConstPtr waitForEcs(ros::NodeHandle& nh, ros::Time newer_than, double timeout) {
  return waitForEcs(
      nh, [newer_than](const quadplan::ECS& m) { return m.header.stamp >= newer_than; }, timeout);
}

// ecs_node's box (config/ecs.yaml): [-10, 10] x [-5, 5] x [0, 5] m at 0.1 m.
constexpr double kRes = 0.1;
const std::array<double, 3> kLo{-10.0, -5.0, 0.0};
const std::array<int, 3> kN{200, 100, 50};

// Publishes a cloud named by its stamp and waits for ecs_node's answer to exactly that cloud.
quadplan::ECS::ConstPtr ecsOf(ros::NodeHandle& nh, ros::Publisher& pub,
                              const std::vector<quadplan::Vec3>& pts, double stamp) {
  sensor_msgs::PointCloud2 msg = quadplan::ros_conv::toCloudMsg(pts, "map");
  msg.header.stamp = ros::Time(stamp);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(30.0);
  while (pub.getNumSubscribers() == 0 && ros::WallTime::now() < end)
    ros::WallDuration(0.05).sleep();
  pub.publish(msg);
  return waitForEcs(
      nh, [&](const quadplan::ECS& m) { return m.header.stamp == msg.header.stamp; }, 60.0);
}
}  // namespace

TEST(MapEcs, MazeAtStartup) {
  ros::NodeHandle nh;
  // Runs first: the latched ECS is still the start-up maze's.
  auto ecs = waitForEcs(nh, [](const quadplan::ECS&) { return true; }, 60.0);
  ASSERT_TRUE(ecs) << "no ECS message received";
  EXPECT_EQ(ecs->status, "success");
  EXPECT_EQ(ecs->voxels, 1000000);
  // The same maze generated here (the launch file's seed and config); its voxels counted and
  // their free faces tested one by one, without computeEcs.
  ros::NodeHandle pnh("~");
  std::string config;
  ASSERT_TRUE(pnh.getParam("mapgen_config", config));
  auto params = quadplan::loadYamlFile<quadplan::MapGenParams>(config, "");
  ASSERT_TRUE(params.ok()) << params.message;
  auto maze = quadplan::generateMap("maze", 3, params.value);
  ASSERT_TRUE(maze.ok()) << maze.message;
  std::set<std::array<int, 3>> occ;
  for (const auto& p : maze.value.points) {
    std::array<int, 3> v;
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      v[a] = static_cast<int>(std::floor((p(a) - kLo[a]) / kRes));
      inside = inside && v[a] >= 0 && v[a] < kN[a];
    }
    if (inside) occ.insert(v);
  }
  int64_t surface = 0;
  for (const auto& v : occ) {
    bool free_nb = false;
    for (int a = 0; a < 3 && !free_nb; ++a)
      for (int s : {-1, 1}) {
        auto w = v;
        w[a] += s;
        if (w[a] >= 0 && w[a] < kN[a] && !occ.count(w)) free_nb = true;
      }
    surface += free_nb;
  }
  ASSERT_GT(occ.size(), 0u);
  EXPECT_EQ(ecs->occupied, static_cast<int64_t>(occ.size()));
  EXPECT_NEAR(ecs->density, occ.size() / 1e6, 1e-12);
  EXPECT_NEAR(ecs->structure, static_cast<double>(surface) / occ.size(), 1e-12);
  EXPECT_GT(ecs->clutter, 0.0);  // walls 2 m apart: a free ball of at most ~1 m radius
  EXPECT_GE(ecs->clutter, 0.2 / 2.5);
}

TEST(MapEcs, HandBuiltCloudsGiveTheirKnownEcs) {
  ros::NodeHandle nh;
  auto pub = nh.advertise<sensor_msgs::PointCloud2>("map", 1);
  // A one-voxel floor over the whole box: N = 200 x 100, every voxel has free space above,
  // the farthest free centre is the top layer, 4.9 m above the floor centres.
  std::vector<quadplan::Vec3> floor;
  for (int i = 0; i < kN[0]; ++i)
    for (int j = 0; j < kN[1]; ++j)
      floor.emplace_back(kLo[0] + (i + 0.5) * kRes, kLo[1] + (j + 0.5) * kRes, 0.05);
  auto e = ecsOf(nh, pub, floor, 1001.0);
  ASSERT_TRUE(e) << "no ECS for the floor cloud";
  EXPECT_EQ(e->status, "success");
  EXPECT_EQ(e->voxels, 1000000);
  EXPECT_EQ(e->occupied, 20000);
  EXPECT_NEAR(e->density, 0.02, 1e-12);
  EXPECT_NEAR(e->structure, 1.0, 1e-12);
  EXPECT_NEAR(e->clutter, 0.2 / 4.9, 1e-6);
  // One point in a corner voxel (and one outside the box, dropped and reported): the farthest
  // free centre is the opposite corner voxel, (199, 99, 49) voxels away.
  auto c = ecsOf(nh, pub, {quadplan::Vec3(-9.95, -4.95, 0.05), quadplan::Vec3(50, 0, 1)}, 1002.0);
  ASSERT_TRUE(c) << "no ECS for the corner cloud";
  EXPECT_EQ(c->occupied, 1);
  EXPECT_NEAR(c->density, 1e-6, 1e-15);
  EXPECT_NEAR(c->structure, 1.0, 1e-12);
  EXPECT_NEAR(c->clutter, 0.2 / (kRes * std::sqrt(199.0 * 199 + 99 * 99 + 49 * 49)), 1e-6);
  EXPECT_NE(c->message.find("1 points outside"), std::string::npos) << c->message;
}

TEST(MapEcs, RegenerateObstaclesViaService) {
  ros::NodeHandle nh;
  ASSERT_TRUE(ros::service::waitForService("map_generator/generate", ros::Duration(60.0)));
  quadplan::GenerateMap srv;
  srv.request.type = "obstacles";
  srv.request.seed = 5;
  srv.request.p = -1.0;
  const ros::Time before = ros::Time::now();
  ASSERT_TRUE(ros::service::call("map_generator/generate", srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  auto ecs = waitForEcs(nh, before, 60.0);
  ASSERT_TRUE(ecs);
  // ecs_node's ECS of the published cloud equals the generator's answer.
  EXPECT_NEAR(ecs->density, srv.response.ecs.density, 1e-12);
  EXPECT_NEAR(ecs->clutter, srv.response.ecs.clutter, 1e-12);
  EXPECT_NEAR(ecs->structure, srv.response.ecs.structure, 1e-12);
  EXPECT_EQ(ecs->occupied, srv.response.ecs.occupied);
}

TEST(MapEcs, BadRequestsFailCleanly) {
  ASSERT_TRUE(ros::service::waitForService("map_generator/generate", ros::Duration(60.0)));
  quadplan::GenerateMap srv;
  srv.request.type = "volcano";
  ASSERT_TRUE(ros::service::call("map_generator/generate", srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_EQ(srv.response.status, "unknown_name");
  srv.request.type = "maze";
  srv.request.p = 1.5;
  ASSERT_TRUE(ros::service::call("map_generator/generate", srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_EQ(srv.response.status, "invalid_input");
  srv.request.type = "real";
  srv.request.p = -1.0;
  srv.request.cloud = "/nonexistent/cloud.pcd";
  ASSERT_TRUE(ros::service::call("map_generator/generate", srv));
  EXPECT_FALSE(srv.response.success);
  // The node is still alive after bad requests.
  EXPECT_TRUE(ros::service::exists("map_generator/generate", false));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "map_ecs_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
