// Differential-flatness map of a quadrotor (flat outputs: position and yaw) and its
// reverse-mode gradient.
//
// Model: m a = f zb - m g e3 - D v, with collective thrust f [N] along the body z axis zb, and
// an optional linear drag D = diag(d_h, d_h, d_v) [kg/s] acting on the world-frame velocity
// (0 by default), taken from the vehicle model's drag (horizontal = mean of its body x and y
// coefficients, vertical = its z coefficient: exact for a level vehicle with d_x = d_y). Hence the thrust vector z = m (a + g e3) + D v, f = |z|, zb = z / f, and
// its time derivative dz = m j + D a gives d(zb)/dt = (I - zb zb^T) dz / f.
//
// Attitude and body rates use the Hopf-fibration parametrisation of SO(3) (Watterson & Kumar,
// 2020): with zb = (a, b, c),
//   q = q_tilt(zb) (x) q_z(yaw),  q_tilt = [(1+c), -b, a, 0] / sqrt(2 (1+c)),
//   w1 = sin(yaw) a' - cos(yaw) b' - (a sin(yaw) - b cos(yaw)) c' / (1+c)
//   w2 = cos(yaw) a' + sin(yaw) b' - (a cos(yaw) + b sin(yaw)) c' / (1+c)
//   w3 = (b a' - a b') / (1+c) + yaw'
// (body-frame rates). It is singular only upside down (c = -1); there the map clamps 1+c to
// kMinOnePlusCos so that it never returns NaN.
//
// This is the project's one flatness map and its one attitude convention: the GCOPTER-style
// penalties, the trajectory check, the tracker's feed-forward and the simulator tests use it.
//
// Usage: forward() caches the intermediates, backward() then maps gradients of any scalar
// loss with respect to the outputs (thrust, zb, quaternion, body rate) back to the flat
// inputs (velocity, acceleration, jerk, yaw, yaw rate).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "quadplan/core/types.h"
#include "quadplan/dynamics/vehicle_model.h"

namespace quadplan {

// Outputs of the flatness map at one instant.
struct FlatState {
  double thrust = 0.0;                                         // [N] collective thrust
  Vec3 z_body = Vec3::UnitZ();                                 // body z axis in world
  Eigen::Vector4d quat = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  // (w, x, y, z) body->world
  Vec3 body_rate = Vec3::Zero();                               // [rad/s] body frame
  double cosTilt() const { return z_body.z(); }                // cos of angle to world z
  Eigen::Quaterniond attitude() const { return Eigen::Quaterniond(quat(0), quat(1), quat(2), quat(3)); }
};

class FlatnessMap {
 public:
  // Numerical guards (not physical parameters).
  static constexpr double kMinThrustNorm = 1e-9;   // [N] floor on |z| (free-fall guard)
  static constexpr double kMinOnePlusCos = 1e-6;   // [-] floor on 1 + cos(tilt)

  FlatnessMap() : FlatnessMap(VehicleModel()) {}
  explicit FlatnessMap(const VehicleModel& vehicle);
  double mass() const { return mass_; }

  // Thrust, attitude and body rate from velocity, acceleration, jerk, yaw and yaw rate.
  FlatState forward(const Vec3& vel, const Vec3& acc, const Vec3& jerk, double yaw = 0.0,
                    double yaw_rate = 0.0);

  // Reverse mode through the last forward(): given dL/d(thrust, z_body, quat, body_rate),
  // writes dL/d(vel, acc, jerk, yaw, yaw_rate). Any output pointer may be null.
  void backward(double grad_thrust, const Vec3& grad_z_body, const Eigen::Vector4d& grad_quat,
                const Vec3& grad_body_rate, Vec3* grad_vel, Vec3* grad_acc, Vec3* grad_jerk,
                double* grad_yaw = nullptr, double* grad_yaw_rate = nullptr) const;

 private:
  double mass_ = 0.0, gravity_ = 0.0, drag_h_ = 0.0, drag_v_ = 0.0;
  // Intermediates of the last forward().
  Vec3 z_ = Vec3::Zero();                             // thrust vector m (a + g e3) + D v
  Vec3 dz_ = Vec3::Zero();                            // its time derivative
  double f_ = 0.0;                                    // max(|z|, min_thrust_norm)
  Vec3 n_ = Vec3::UnitZ();                            // z_ / f_
  Vec3 dn_ = Vec3::Zero();                            // d n / dt
  double opc_ = 2.0;                                  // max(1 + n_z, min_one_plus_cos)
  double s_ = 2.0;                                    // sqrt(2 opc_)
  double cy_ = 1.0, sy_ = 0.0, ch_ = 1.0, sh_ = 0.0;  // cos/sin of yaw and yaw/2
  Vec3 w_ = Vec3::Zero();
};

}  // namespace quadplan
