// The trajectory contract: the knot form interpolates as stated (Hermite positions exact for a
// quintic, slerped attitude, linear body rate, held inputs) and validates its input.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/core/types.h"

using namespace quadplan;

namespace {
// p(t) = c0 + c1 t + ... + c5 t^5 per axis, and its derivatives.
Vec3 quintic(const Eigen::Matrix<double, 3, 6>& c, double t, int d) {
  Vec3 out = Vec3::Zero();
  for (int k = d; k < 6; ++k) {
    double f = 1.0;
    for (int j = 0; j < d; ++j) f *= k - j;
    out += f * std::pow(t, k - d) * c.col(k);
  }
  return out;
}

KnotSequence knotsOf(const Eigen::Matrix<double, 3, 6>& c, double dt, int n) {
  KnotSequence k;
  k.dt = dt;
  for (int i = 0; i < n; ++i) {
    k.positions.push_back(quintic(c, i * dt, 0));
    k.velocities.push_back(quintic(c, i * dt, 1));
    k.accelerations.push_back(quintic(c, i * dt, 2));
  }
  return k;
}
}  // namespace

TEST(KnotTrajectory, HermiteInterpolationIsExactForAQuinticAndKeepsTheKnots) {
  Eigen::Matrix<double, 3, 6> c;
  c << 1, 0.5, -0.2, 0.03, -0.004, 0.0005, -2, 0.1, 0.3, -0.02, 0.001, -0.0001, 1, 0, 0.05,
      0.01, -0.002, 0.0001;
  auto t = Trajectory::fromKnots(knotsOf(c, 0.1, 31));
  ASSERT_TRUE(t.ok()) << t.message;
  EXPECT_STREQ(t.value.kind(), "knots");
  EXPECT_NEAR(t.value.duration(), 3.0, 1e-12);
  EXPECT_EQ(t.value.numPieces(), 30u);
  for (double s = 0.0; s <= 3.0; s += 0.0137) {
    const TrajectorySample x = t.value.sample(s);
    EXPECT_LT((x.pos - quintic(c, s, 0)).norm(), 1e-9) << s;
    EXPECT_LT((x.vel - quintic(c, s, 1)).norm(), 1e-8) << s;
    EXPECT_LT((x.acc - quintic(c, s, 2)).norm(), 1e-7) << s;
    EXPECT_LT((x.jerk - quintic(c, s, 3)).norm(), 1e-5) << s;
    EXPECT_LT((x.snap - quintic(c, s, 4)).norm(), 1e-3) << s;
    EXPECT_FALSE(x.attitude.has_value());
  }
  // A polynomial trajectory is the other form of the same contract.
  Trajectory poly({3.0}, {Trajectory::Coeffs(c)});
  EXPECT_STREQ(poly.kind(), "polynomial");
  EXPECT_EQ(poly.knots(), nullptr);
  EXPECT_LT((poly.sample(1.7).snap - quintic(c, 1.7, 4)).norm(), 1e-12);
}

TEST(KnotTrajectory, AttitudeRatesAndInputsInterpolateAsStated) {
  Eigen::Matrix<double, 3, 6> c = Eigen::Matrix<double, 3, 6>::Zero();
  c(0, 1) = 1.0;
  KnotSequence k = knotsOf(c, 0.1, 3);
  k.attitudes = {Eigen::Quaterniond::Identity(),
                 Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Vec3::UnitZ())),
                 Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Vec3::UnitZ()))};
  k.body_rates = {Vec3(0, 0, 0), Vec3(0, 0, 4), Vec3(0, 0, 2)};
  k.rotor_thrusts = {Eigen::Vector4d::Constant(3.0), Eigen::Vector4d::Constant(5.0)};
  auto t = Trajectory::fromKnots(k);
  ASSERT_TRUE(t.ok()) << t.message;
  const TrajectorySample s = t.value.sample(0.05);
  ASSERT_TRUE(s.attitude && s.body_rate && s.rotor_thrusts);
  EXPECT_NEAR(s.attitude->angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Vec3::UnitZ()))),
              0.0, 1e-12);
  EXPECT_NEAR(s.body_rate->z(), 2.0, 1e-12);
  EXPECT_DOUBLE_EQ((*s.rotor_thrusts)(0), 3.0);  // held over the first step
  EXPECT_DOUBLE_EQ((*t.value.sample(0.15).rotor_thrusts)(2), 5.0);
  EXPECT_DOUBLE_EQ((*t.value.sample(0.2).rotor_thrusts)(2), 5.0);  // the last input holds
  EXPECT_NEAR(t.value.sample(0.2).body_rate->z(), 2.0, 1e-12);
}

TEST(KnotTrajectory, InvalidKnotsAreRefused) {
  Eigen::Matrix<double, 3, 6> c = Eigen::Matrix<double, 3, 6>::Zero();
  const KnotSequence good = knotsOf(c, 0.1, 4);
  KnotSequence k = good;
  k.dt = 0.0;
  EXPECT_EQ(Trajectory::fromKnots(k).status, Status::kInvalidInput);
  k = good;
  k.velocities.pop_back();
  EXPECT_EQ(Trajectory::fromKnots(k).status, Status::kInvalidInput);
  k = good;
  k.rotor_thrusts.assign(4, Eigen::Vector4d::Zero());  // one per step = 3
  EXPECT_EQ(Trajectory::fromKnots(k).status, Status::kInvalidInput);
  k = good;
  k.positions[2].x() = NAN;
  EXPECT_EQ(Trajectory::fromKnots(k).status, Status::kInvalidInput);
  k = good;
  k.positions.resize(1);
  k.velocities.resize(1);
  k.accelerations.resize(1);
  EXPECT_EQ(Trajectory::fromKnots(k).status, Status::kInvalidInput);
}
