#include "quadplan/dynamics/flatness.h"

#include <algorithm>
#include <cmath>

namespace quadplan {

FlatnessMap::FlatnessMap(const VehicleModel& vehicle)
    : mass_(vehicle.mass),
      gravity_(vehicle.gravity),
      drag_h_(0.5 * (vehicle.drag_coefficient.x() + vehicle.drag_coefficient.y())),
      drag_v_(vehicle.drag_coefficient.z()) {}

FlatState FlatnessMap::forward(const Vec3& vel, const Vec3& acc, const Vec3& jerk, double yaw,
                               double yaw_rate) {
  const Vec3 drag(drag_h_, drag_h_, drag_v_);
  z_ = mass_ * (acc + gravity_ * Vec3::UnitZ()) + drag.cwiseProduct(vel);
  dz_ = mass_ * jerk + drag.cwiseProduct(acc);
  const double norm = z_.norm();
  if (norm >= kMinThrustNorm) {
    f_ = norm;
    n_ = z_ / f_;
    dn_ = (dz_ - n_ * n_.dot(dz_)) / f_;
  } else {
    // Free fall: the attitude is undefined; report level attitude and no rate (the thrust
    // penalties keep optimisers away from here).
    f_ = norm;
    n_ = Vec3::UnitZ();
    dn_.setZero();
  }
  opc_ = std::max(1.0 + n_.z(), kMinOnePlusCos);
  s_ = std::sqrt(2.0 * opc_);
  if (yaw == 0.0) {  // the back-ends' case: skip four trigonometric calls per sample
    cy_ = ch_ = 1.0;
    sy_ = sh_ = 0.0;
  } else {
    cy_ = std::cos(yaw);
    sy_ = std::sin(yaw);
    ch_ = std::cos(0.5 * yaw);
    sh_ = std::sin(0.5 * yaw);
  }

  const double a = n_.x(), b = n_.y();
  const double da = dn_.x(), db = dn_.y(), dc = dn_.z();
  const double r = dc / opc_;
  w_.x() = sy_ * da - cy_ * db - (a * sy_ - b * cy_) * r;
  w_.y() = cy_ * da + sy_ * db - (a * cy_ + b * sy_) * r;
  w_.z() = (b * da - a * db) / opc_ + yaw_rate;

  const double t0 = 0.5 * s_, t1 = -b / s_, t2 = a / s_;
  FlatState out;
  out.thrust = f_;
  out.z_body = n_;
  out.quat = Eigen::Vector4d(t0 * ch_, t1 * ch_ + t2 * sh_, t2 * ch_ - t1 * sh_, t0 * sh_);
  out.body_rate = w_;
  return out;
}

void FlatnessMap::backward(double grad_thrust, const Vec3& grad_z_body,
                           const Eigen::Vector4d& grad_quat, const Vec3& grad_body_rate,
                           Vec3* grad_vel, Vec3* grad_acc, Vec3* grad_jerk, double* grad_yaw,
                           double* grad_yaw_rate) const {
  const double a = n_.x(), b = n_.y();
  const double da = dn_.x(), db = dn_.y(), dc = dn_.z();
  const double r = dc / opc_;
  const double g1 = grad_body_rate.x(), g2 = grad_body_rate.y(), g3 = grad_body_rate.z();
  const bool clamped = 1.0 + n_.z() < kMinOnePlusCos;

  // Body rate -> (n, dn, yaw, yaw rate).
  Vec3 gn = grad_z_body;
  Vec3 gdn;
  gdn.x() = g1 * sy_ + g2 * cy_ + g3 * b / opc_;
  gdn.y() = -g1 * cy_ + g2 * sy_ - g3 * a / opc_;
  const double u1 = a * sy_ - b * cy_, u2 = a * cy_ + b * sy_;
  gdn.z() = -(g1 * u1 + g2 * u2) / opc_;
  gn.x() += -(g1 * sy_ + g2 * cy_) * r - g3 * db / opc_;
  gn.y() += (g1 * cy_ - g2 * sy_) * r + g3 * da / opc_;
  double g_opc = (g1 * u1 + g2 * u2) * r / opc_ - g3 * (b * da - a * db) / (opc_ * opc_);
  double g_yaw = g1 * w_.y() - g2 * w_.x();

  // Quaternion -> (t0, t1, t2, yaw) -> (n, opc).
  const double t0 = 0.5 * s_, t1 = -b / s_, t2 = a / s_;
  const double gt0 = grad_quat(0) * ch_ + grad_quat(3) * sh_;
  const double gt1 = grad_quat(1) * ch_ - grad_quat(2) * sh_;
  const double gt2 = grad_quat(1) * sh_ + grad_quat(2) * ch_;
  g_yaw += 0.5 * (-grad_quat(0) * t0 * sh_ + grad_quat(1) * (t2 * ch_ - t1 * sh_) -
                  grad_quat(2) * (t2 * sh_ + t1 * ch_) + grad_quat(3) * t0 * ch_);
  gn.x() += gt2 / s_;
  gn.y() += -gt1 / s_;
  // s = sqrt(2 opc): ds/dopc = 1 / s.
  const double g_s = 0.5 * gt0 + (gt1 * b - gt2 * a) / (s_ * s_);
  g_opc += g_s / s_;
  if (!clamped) gn.z() += g_opc;

  // (n, dn) -> (z, dz).
  Vec3 gz = Vec3::Zero(), gdz = Vec3::Zero();
  const double norm = z_.norm();
  if (norm >= kMinThrustNorm) {
    double gf = grad_thrust - dn_.dot(gdn) / f_;
    gdz = (gdn - n_ * n_.dot(gdn)) / f_;
    gn -= (dz_ * n_.dot(gdn) + n_.dot(dz_) * gdn) / f_;
    gz = (gn - n_ * n_.dot(gn)) / f_ + gf * n_;
  } else if (norm > 0.0) {
    gz = grad_thrust * z_ / norm;
  }

  // (z, dz) -> (v, a, j).
  const Vec3 drag(drag_h_, drag_h_, drag_v_);
  if (grad_vel) *grad_vel = drag.cwiseProduct(gz);
  if (grad_acc) *grad_acc = mass_ * gz + drag.cwiseProduct(gdz);
  if (grad_jerk) *grad_jerk = mass_ * gdz;
  if (grad_yaw) *grad_yaw = g_yaw;
  if (grad_yaw_rate) *grad_yaw_rate = g3;
}

}  // namespace quadplan
