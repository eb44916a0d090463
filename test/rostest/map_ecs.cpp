// rostest: map_generator_node + ecs_node produce an ECS message for a generated map, the
// regenerate service answers with the same ECS, and bad requests fail cleanly.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include "quadplan/ECS.h"
#include "quadplan/GenerateMap.h"

namespace {
quadplan::ECS::ConstPtr waitForEcs(ros::NodeHandle& nh, ros::Time newer_than, double timeout) {
  quadplan::ECS::ConstPtr last;
  auto sub = nh.subscribe<quadplan::ECS>("ecs", 1, [&](const quadplan::ECS::ConstPtr& m) { last = m; });
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (last && last->header.stamp >= newer_than) return last;
    ros::WallDuration(0.02).sleep();
  }
  return nullptr;
}
}  // namespace

TEST(MapEcs, MazeAtStartup) {
  ros::NodeHandle nh;
  auto ecs = waitForEcs(nh, ros::Time(0), 60.0);
  ASSERT_TRUE(ecs) << "no ECS message received";
  EXPECT_EQ(ecs->status, "success");
  EXPECT_GT(ecs->density, 0.0);
  EXPECT_LT(ecs->density, 0.5);
  EXPECT_GT(ecs->clutter, 0.0);
  EXPECT_LE(ecs->clutter, 1.0);
  EXPECT_GT(ecs->structure, 0.0);
  EXPECT_LE(ecs->structure, 1.0);
  EXPECT_EQ(ecs->voxels, 1000000);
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
