#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/core/rng.h"
#include "quadplan/dynamics/flatness.h"

using namespace quadplan;

namespace {

Vec3 randomVec(Rng& rng, double scale) {
  return Vec3(rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-scale, scale));
}

// Hamilton product (w, x, y, z).
Eigen::Vector4d quatMul(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return Eigen::Vector4d(a(0) * b(0) - a(1) * b(1) - a(2) * b(2) - a(3) * b(3),
                         a(0) * b(1) + a(1) * b(0) + a(2) * b(3) - a(3) * b(2),
                         a(0) * b(2) - a(1) * b(3) + a(2) * b(0) + a(3) * b(1),
                         a(0) * b(3) + a(1) * b(2) - a(2) * b(1) + a(3) * b(0));
}

Vec3 rotate(const Eigen::Vector4d& q, const Vec3& v) {
  const Eigen::Vector4d qv(0.0, v.x(), v.y(), v.z());
  const Eigen::Vector4d qc(q(0), -q(1), -q(2), -q(3));
  const Eigen::Vector4d r = quatMul(quatMul(q, qv), qc);
  return r.tail<3>();
}

struct Loss {
  double gf;
  Vec3 gz, gw;
  Eigen::Vector4d gq;
  double operator()(const FlatState& s) const {
    return gf * s.thrust + gz.dot(s.z_body) + gq.dot(s.quat) + gw.dot(s.body_rate);
  }
};

}  // namespace

TEST(Flatness, HoverAndKnownTilt) {
  VehicleModel p;
  FlatnessMap map(p);
  FlatState s = map.forward(Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
  EXPECT_NEAR(s.thrust, p.mass * p.gravity, 1e-12);
  EXPECT_NEAR(s.cosTilt(), 1.0, 1e-15);
  EXPECT_NEAR((s.quat - Eigen::Vector4d(1, 0, 0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(s.body_rate.norm(), 0.0, 1e-15);
  // Accelerating at g along x: thrust vector m (g, 0, g), 45 degrees about +y.
  s = map.forward(Vec3::Zero(), Vec3(p.gravity, 0, 0), Vec3::Zero());
  EXPECT_NEAR(s.thrust, p.mass * p.gravity * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(std::acos(s.cosTilt()), M_PI / 4.0, 1e-12);
  EXPECT_NEAR((rotate(s.quat, Vec3::UnitZ()) - s.z_body).norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.quat.norm(), 1.0, 1e-12);
  // Yaw rotates the body x axis about world z when level.
  s = map.forward(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), 0.7, 0.3);
  EXPECT_NEAR((rotate(s.quat, Vec3::UnitX()) - Vec3(std::cos(0.7), std::sin(0.7), 0)).norm(), 0.0,
              1e-12);
  EXPECT_NEAR(s.body_rate.z(), 0.3, 1e-12);
  // Linear drag adds D v to the thrust vector.
  p.drag_coefficient = Vec3(0.2, 0.2, 0.1);
  FlatnessMap drag(p);
  s = drag.forward(Vec3(1.0, 0.0, 0.0), Vec3::Zero(), Vec3::Zero());
  EXPECT_NEAR(s.thrust, std::hypot(0.2, p.mass * p.gravity), 1e-12);
}

// The body rate returned by the map equals 2 vec(q^* dq/dt) of its own attitude along a
// smooth trajectory (finite differences in time): checks the Hopf-fibration formulas
// independently of their derivation.
TEST(Flatness, BodyRateMatchesAttitudeDerivative) {
  VehicleModel p;
  p.drag_coefficient = Vec3(0.3, 0.3, 0.2);
  FlatnessMap map(p);
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    // Quintic position p(t) = sum c_k t^k and yaw(t) = y0 + y1 t + y2 t^2.
    Eigen::Matrix<double, 3, 6> c;
    for (int k = 0; k < 6; ++k) c.col(k) = randomVec(rng, 1.5);
    const double y0 = rng.uniform(-3, 3), y1 = rng.uniform(-1, 1), y2 = rng.uniform(-1, 1);
    auto state = [&](double t) {
      Vec3 v = Vec3::Zero(), a = Vec3::Zero(), j = Vec3::Zero();
      for (int k = 1; k < 6; ++k) v += k * std::pow(t, k - 1) * c.col(k);
      for (int k = 2; k < 6; ++k) a += k * (k - 1) * std::pow(t, k - 2) * c.col(k);
      for (int k = 3; k < 6; ++k) j += k * (k - 1) * (k - 2) * std::pow(t, k - 3) * c.col(k);
      return map.forward(v, a, j, y0 + y1 * t + y2 * t * t, y1 + 2 * y2 * t);
    };
    const double t = rng.uniform(0.0, 0.5), h = 1e-6;
    const FlatState s0 = state(t);
    if (s0.cosTilt() < 0.2) continue;  // far from the singular upside-down attitude
    const FlatState sp = state(t + h), sm = state(t - h);
    const Eigen::Vector4d dq = (sp.quat - sm.quat) / (2 * h);
    const Eigen::Vector4d qc(s0.quat(0), -s0.quat(1), -s0.quat(2), -s0.quat(3));
    const Vec3 w = 2.0 * quatMul(qc, dq).tail<3>();
    EXPECT_NEAR((w - s0.body_rate).norm(), 0.0, 1e-6 * (1.0 + w.norm())) << "trial " << trial;
    EXPECT_NEAR((rotate(s0.quat, Vec3::UnitZ()) - s0.z_body).norm(), 0.0, 1e-12);
  }
}

TEST(Flatness, BackwardMatchesFiniteDifferences) {
  VehicleModel p;
  p.drag_coefficient = Vec3(0.25, 0.25, 0.15);
  FlatnessMap map(p);
  Rng rng(11);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    Vec3 v = randomVec(rng, 3.0), a = randomVec(rng, 4.0), j = randomVec(rng, 10.0);
    const double yaw = rng.uniform(-3, 3), yaw_rate = rng.uniform(-1, 1);
    Loss loss{rng.uniform(-1, 1), randomVec(rng, 1), randomVec(rng, 1),
              Eigen::Vector4d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1),
                              rng.uniform(-1, 1))};
    map.forward(v, a, j, yaw, yaw_rate);
    Vec3 gv, ga, gj;
    double gyaw = 0, grate = 0;
    map.backward(loss.gf, loss.gz, loss.gq, loss.gw, &gv, &ga, &gj, &gyaw, &grate);
    auto f = [&](const Vec3& vv, const Vec3& aa, const Vec3& jj, double y, double yr) {
      FlatnessMap m(p);
      return loss(m.forward(vv, aa, jj, y, yr));
    };
    for (int k = 0; k < 3; ++k) {
      const Vec3 e = Vec3::Unit(k) * h;
      const double fv = (f(v + e, a, j, yaw, yaw_rate) - f(v - e, a, j, yaw, yaw_rate)) / (2 * h);
      const double fa = (f(v, a + e, j, yaw, yaw_rate) - f(v, a - e, j, yaw, yaw_rate)) / (2 * h);
      const double fj = (f(v, a, j + e, yaw, yaw_rate) - f(v, a, j - e, yaw, yaw_rate)) / (2 * h);
      EXPECT_NEAR(gv(k), fv, 1e-6 * (1 + std::abs(fv))) << "trial " << trial;
      EXPECT_NEAR(ga(k), fa, 1e-6 * (1 + std::abs(fa))) << "trial " << trial;
      EXPECT_NEAR(gj(k), fj, 1e-6 * (1 + std::abs(fj))) << "trial " << trial;
    }
    const double fy = (f(v, a, j, yaw + h, yaw_rate) - f(v, a, j, yaw - h, yaw_rate)) / (2 * h);
    const double fr = (f(v, a, j, yaw, yaw_rate + h) - f(v, a, j, yaw, yaw_rate - h)) / (2 * h);
    EXPECT_NEAR(gyaw, fy, 1e-6 * (1 + std::abs(fy)));
    EXPECT_NEAR(grate, fr, 1e-6 * (1 + std::abs(fr)));
  }
}

TEST(Flatness, FreeFallAndUpsideDownStayFinite) {
  VehicleModel p;
  FlatnessMap map(p);
  const Vec3 g(0, 0, -p.gravity);
  for (const Vec3& acc : {g, Vec3(0, 0, -2 * p.gravity), Vec3(1e-12, 0, -p.gravity)}) {
    const FlatState s = map.forward(Vec3(1, 2, 3), acc, Vec3(4, 5, 6), 0.3, 0.1);
    EXPECT_TRUE(std::isfinite(s.thrust));
    EXPECT_TRUE(s.quat.allFinite());
    EXPECT_TRUE(s.body_rate.allFinite());
    Vec3 gv, ga, gj;
    map.backward(1.0, Vec3::Ones(), Eigen::Vector4d::Ones(), Vec3::Ones(), &gv, &ga, &gj);
    EXPECT_TRUE(gv.allFinite() && ga.allFinite() && gj.allFinite());
  }
}
