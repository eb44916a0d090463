#include <gtest/gtest.h>

#include "test_util.h"

#include <cmath>

#include "quadplan/check/trajectory_check.h"

using namespace quadplan;

namespace {

using testing_util::restToRest;

struct Fixture {
  Corridor corridor;
  CheckTarget target;
  TrajectoryLimits limits;
  TrajectoryCheckParams params;
  Fixture(const Vec3& a, const Vec3& b) {
    corridor.polytopes.push_back(Polytope::fromBox({Vec3(-1, -1, 0), Vec3(11, 1, 3)}));
    target.start.pos = a;
    target.goal.pos = b;
    target.corridor = &corridor;
  }
};

}  // namespace

TEST(TrajectoryCheck, SlowStraightTrajectoryPasses) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  const auto rep = checkTrajectory(restToRest(a, b, 10.0), f.target, f.limits, f.params);
  EXPECT_TRUE(rep.ok) << rep.message;
  EXPECT_EQ(rep.failed, "");
  EXPECT_NEAR(rep.max_speed, 1.875, 1e-6);  // sampled at the midpoint knot-free but dense
  EXPECT_GE(rep.samples, 10000);
  ASSERT_NE(rep.find("speed"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("speed")->time, 5.0, 1e-3);
}

TEST(TrajectoryCheck, CatchesTooFast) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  // Peak 1.875 * 10 / 5 = 3.75 m/s > 3 * 1.05.
  const auto rep = checkTrajectory(restToRest(a, b, 5.0), f.target, f.limits, f.params);
  EXPECT_FALSE(rep.ok);
  EXPECT_EQ(rep.failed, "speed");
  ASSERT_NE(rep.find("speed"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("speed")->worst, 3.75, 1e-6);
  EXPECT_NE(rep.message.find("speed"), std::string::npos);
  // Within tolerance: peak 3.1 m/s passes (3.15 allowed), 3.2 does not.
  EXPECT_TRUE(checkTrajectory(restToRest(a, b, 18.75 / 3.1), f.target, f.limits, f.params).ok);
  EXPECT_FALSE(checkTrajectory(restToRest(a, b, 18.75 / 3.2), f.target, f.limits, f.params).ok);
}

TEST(TrajectoryCheck, CatchesLeavingTheCorridor) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  // Bulge sideways: add y(t) = 16 h s^2 (1-s)^2 with peak h = 1.5 m at s = 1/2 (the box
  // half-width is 1 m, so 0.5 m outside).
  Trajectory base = restToRest(a, b, 10.0);
  Trajectory::Coeffs c = base.coeffs()[0];
  const double T = 10.0, h = 1.5;
  c(1, 2) += 16 * h / std::pow(T, 2);
  c(1, 3) += -32 * h / std::pow(T, 3);
  c(1, 4) += 16 * h / std::pow(T, 4);
  const auto rep = checkTrajectory(Trajectory({T}, {c}), f.target, f.limits, f.params);
  EXPECT_FALSE(rep.ok);
  EXPECT_EQ(rep.failed, "corridor");
  ASSERT_NE(rep.find("corridor"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("corridor")->worst, 0.5, 1e-6);
  EXPECT_NEAR(rep.find("corridor")->time, 5.0, 1e-3);
  // A second polytope covering the bulge makes it pass the corridor check (union).
  Fixture g(a, b);
  g.corridor.polytopes.push_back(Polytope::fromBox({Vec3(-1, 0, 0), Vec3(11, 2, 3)}));
  const auto rep2 = checkTrajectory(Trajectory({T}, {c}), g.target, g.limits, g.params);
  ASSERT_NE(rep2.find("corridor"), nullptr) << rep2.message;
  EXPECT_TRUE(rep2.find("corridor")->ok) << rep2.message;
}

TEST(TrajectoryCheck, CatchesTiltBodyRateAndThrust) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  f.limits.v_max = 100.0;  // isolate the attitude checks
  // 10 m in 2.5 s: peak acceleration 5.77 * 10 / 2.5^2 = 9.2 m/s^2 -> tilt ~ 43 deg.
  const Trajectory fast = restToRest(a, b, 2.5);
  f.limits.tilt_max = 0.5;
  f.limits.body_rate_max = 1e3;
  auto rep = checkTrajectory(fast, f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "tilt");
  ASSERT_NE(rep.find("tilt"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("tilt")->worst, std::atan(5.7735 * 10 / 6.25 / 9.81), 2e-3);
  f.limits.tilt_max = 1.05;
  f.limits.body_rate_max = 2.1;
  rep = checkTrajectory(fast, f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "body_rate");
  ASSERT_NE(rep.find("body_rate"), nullptr) << rep.message;
  EXPECT_GT(rep.find("body_rate")->worst, 2.1 * 1.05);
  // Vertical: 4 m down in 1.2 s needs less than 2 N of thrust at the start.
  const Vec3 top(0, 0, 5), bottom(0, 0, 1);
  Fixture v(top, bottom);
  v.corridor.polytopes[0] = Polytope::fromBox({Vec3(-1, -1, 0), Vec3(1, 1, 6)});
  v.limits.v_max = 100.0;
  v.limits.thrust_min_floor = 2.0;  // GCOPTER's planning floor (the vehicle's own is 0.24 N)
  rep = checkTrajectory(restToRest(top, bottom, 1.2), v.target, v.limits, v.params);
  ASSERT_NE(rep.find("thrust_min"), nullptr) << rep.message;
  EXPECT_FALSE(rep.find("thrust_min")->ok);  // free fall in the first half
  EXPECT_LT(rep.find("thrust_min")->worst, 2.0 * 0.95);
  ASSERT_NE(rep.find("thrust_max"), nullptr) << rep.message;
  EXPECT_FALSE(rep.find("thrust_max")->ok);  // 38.7 N braking in the second half
  rep = checkTrajectory(restToRest(bottom, top, 1.2), v.target, v.limits, v.params);
  EXPECT_FALSE(rep.ok);  // goal/start swapped, and thrust above 4 k_f rpm_max^2 = 30.75 N
  ASSERT_NE(rep.find("thrust_max"), nullptr) << rep.message;
  EXPECT_FALSE(rep.find("thrust_max")->ok);
}

TEST(TrajectoryCheck, CatchesMapCollisionGoalAndNonFinite) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  GridSpec spec;
  spec.origin = Vec3(-2, -2, 0);
  spec.size = Vec3(14, 4, 3);
  spec.resolution = 0.1;
  auto grid = VoxelGrid::create(spec);
  ASSERT_TRUE(grid.ok());
  grid.value.insertPoints({Vec3(5.0, 0.0, 1.0)});
  f.target.map = &grid.value;
  auto rep = checkTrajectory(restToRest(a, b, 10.0), f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "map");
  ASSERT_NE(rep.find("map"), nullptr) << rep.message;
  EXPECT_GT(rep.find("map")->worst, 0.0);
  EXPECT_NEAR(rep.find("map")->time, 5.0, 0.1);
  f.params.check_map = false;
  EXPECT_TRUE(checkTrajectory(restToRest(a, b, 10.0), f.target, f.limits, f.params).ok);
  // Ends 0.5 m short of the goal.
  rep = checkTrajectory(restToRest(a, Vec3(9.5, 0, 1), 10.0), f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "goal");
  ASSERT_NE(rep.find("goal"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("goal")->worst, 0.5, 1e-9);
  Trajectory::Coeffs bad = Trajectory::Coeffs::Zero(3, 6);
  bad(0, 2) = std::nan("");
  rep = checkTrajectory(Trajectory({1.0}, {bad}), f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "finite");
  EXPECT_FALSE(checkTrajectory(Trajectory(), f.target, f.limits, f.params).ok);
  f.params.sample_dt = 0.0;
  EXPECT_EQ(checkTrajectory(restToRest(a, b, 10.0), f.target, f.limits, f.params).failed, "params");
}
