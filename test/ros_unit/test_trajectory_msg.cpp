// Message conversions of the trajectory contract (no roscore needed): both forms survive the
// one trajectory message, and malformed knot messages are refused.
#include <gtest/gtest.h>

#include "quadplan/ros/trajectory_conversions.h"

using namespace quadplan;

TEST(TrajectoryMsg, KnotFormRoundTrip) {
  KnotSequence k;
  k.dt = 0.1;
  for (int i = 0; i < 5; ++i) {
    k.positions.push_back(Vec3(0.3 * i, -0.1 * i, 1.0));
    k.velocities.push_back(Vec3(3.0, -1.0, 0.0));
    k.accelerations.push_back(Vec3::Zero());
    k.attitudes.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Vec3::UnitZ())));
    k.body_rates.push_back(Vec3(0, 0, 1.0));
  }
  for (int i = 0; i < 4; ++i) k.rotor_thrusts.push_back(Eigen::Vector4d(3.6, 3.7, 3.8, 3.9 + i));
  auto t = Trajectory::fromKnots(k);
  ASSERT_TRUE(t.ok()) << t.message;
  const TrajectoryMsg msg = ros_conv::toTrajectoryMsg(t.value, "map", ros::Time(1.0));
  EXPECT_EQ(msg.knots.positions.size(), 5u);
  EXPECT_EQ(msg.knots.rotor_thrusts.size(), 16u);
  EXPECT_EQ(msg.durations.size(), 4u);  // the Hermite pieces, for consumers of positions only
  auto back = ros_conv::fromTrajectoryMsg(msg);
  ASSERT_TRUE(back.ok()) << back.message;
  ASSERT_NE(back.value.knots(), nullptr);
  for (double s : {0.0, 0.13, 0.27, 0.4}) {
    const TrajectorySample a = t.value.sample(s), b = back.value.sample(s);
    EXPECT_LT((a.pos - b.pos).norm(), 1e-12);
    EXPECT_LT(a.attitude->angularDistance(*b.attitude), 1e-12);
    EXPECT_EQ(*a.rotor_thrusts, *b.rotor_thrusts);
  }
  TrajectoryMsg bad = msg;
  bad.knots.rotor_thrusts.pop_back();
  EXPECT_EQ(ros_conv::fromTrajectoryMsg(bad).status, Status::kInvalidInput);
  bad = msg;
  bad.knots.velocities.pop_back();
  EXPECT_EQ(ros_conv::fromTrajectoryMsg(bad).status, Status::kInvalidInput);
}

TEST(TrajectoryMsg, PolynomialFormRoundTrip) {
  Trajectory::Coeffs c = Trajectory::Coeffs::Zero(3, 6);
  c(0, 1) = 1.0;
  c(2, 0) = 1.0;
  const Trajectory t({2.0, 1.0}, {c, c});
  const TrajectoryMsg msg = ros_conv::toTrajectoryMsg(t, "map", ros::Time(1.0));
  EXPECT_TRUE(msg.knots.positions.empty());
  auto back = ros_conv::fromTrajectoryMsg(msg);
  ASSERT_TRUE(back.ok()) << back.message;
  EXPECT_EQ(back.value.knots(), nullptr);
  EXPECT_LT((back.value.evaluate(2.5) - t.evaluate(2.5)).norm(), 1e-15);
}
