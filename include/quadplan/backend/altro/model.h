// Full quadrotor dynamics for the ALTRO-style back-end, discretised by RK4, with analytic
// Jacobians and the quaternion error state used by the iLQR backward pass.
//
// State x (13) = [p (3) m, q (4) body->world unit quaternion (w, x, y, z), v (3) m/s,
// w (3) rad/s body rates]; input u (4) = rotor thrusts [N] (rotor order of rotorGeometry()).
// With the allocation [F, M] = A u of the vehicle model (mass m, inertia J, gravity g):
//   p' = v,   q' = 1/2 q (x) (0, w),   v' = R(q) e3 F / m - g e3,   J w' = M - w x J w.
// Linear drag is not modelled (the default vehicle has none; the back-end refuses a vehicle
// with drag rather than plan with a model that differs from the check's).
// Discrete map: x+ = phi(x, u) = normalise_q(RK4_h(x, u)); the quaternion is renormalised
// after each step so every knot has a unit quaternion, and the Jacobian includes that
// projection: d(q/|q|)/dq = (I - q^ q^T) / |q|.
// Error state (12) = [dp, phi, dv, dw] with q = qbar (x) cay(phi), cay(phi) = (1, phi) /
// sqrt(1 + |phi|^2), so dq/dphi at 0 is G(q) = L(q) H (4 x 3, G^T G = I). Error Jacobians:
// A_e = E(x+)^T A E(x), B_e = E(x+)^T B with E(x) = diag(I, G(q), I, I).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadplan/dynamics/vehicle_model.h"

namespace quadplan {
namespace altro {

constexpr int kNx = 13;  // state
constexpr int kNe = 12;  // error state (tangent)
constexpr int kNu = 4;   // input
using StateVec = Eigen::Matrix<double, kNx, 1>;
using ErrVec = Eigen::Matrix<double, kNe, 1>;
using InputVec = Eigen::Matrix<double, kNu, 1>;
using MatXX = Eigen::Matrix<double, kNx, kNx>;
using MatXU = Eigen::Matrix<double, kNx, kNu>;
using MatEE = Eigen::Matrix<double, kNe, kNe>;
using MatEU = Eigen::Matrix<double, kNe, kNu>;
using MatUU = Eigen::Matrix<double, kNu, kNu>;
using MatUE = Eigen::Matrix<double, kNu, kNe>;
using MatXE = Eigen::Matrix<double, kNx, kNe>;

// Index of each block in x.
constexpr int kP = 0, kQ = 3, kV = 7, kW = 10;

Eigen::Quaterniond quatOf(const StateVec& x);
// G(q) = dq/dphi of q (x) cay(phi) at phi = 0 (q as (w, x, y, z)).
Eigen::Matrix<double, 4, 3> attitudeJacobian(const Eigen::Vector4d& q);
// E(x) = diag(I3, G(q), I3, I3).
MatXE errorJacobian(const StateVec& x);
// x (+) dx and its inverse x (-) xbar (the dx with xbar (+) dx = x; phi = vec / w of
// qbar^-1 (x) q).
StateVec retract(const StateVec& xbar, const ErrVec& dx);
ErrVec difference(const StateVec& x, const StateVec& xbar);

class QuadModel {
 public:
  QuadModel() = default;
  // `vehicle` must be valid (VehicleModel::validate() == "").
  explicit QuadModel(const VehicleModel& vehicle);

  // Continuous dynamics and their Jacobians (A = df/dx, B = df/du; either may be null).
  StateVec f(const StateVec& x, const InputVec& u, MatXX* A = nullptr, MatXU* B = nullptr) const;
  // Discrete map phi with Jacobians in the full 13-dim coordinates.
  StateVec step(const StateVec& x, const InputVec& u, double dt, MatXX* A = nullptr,
                MatXU* B = nullptr) const;

  // The discrete map with its Jacobians in the error state, A_e = E(x+)^T A E(x) and
  // B_e = E(x+)^T B, computed directly: the RK4 chain runs on the 6 error columns of q and w
  // (q columns G(q)), and E(x+)^T on the normalisation's projection reduces to G(q+)^T / |y_q|
  // (G(q+)^T q+ = 0), so no 13 x 13 matrix is formed. Same values as projecting step()'s A, B.
  StateVec stepError(const StateVec& x, const InputVec& u, double dt, MatEE* Ae,
                     MatEU* Be) const;

  // Hover: rest at p with identity attitude and equal rotor thrusts m g / 4.
  StateVec hoverState(const Vec3& p) const;
  InputVec hoverInput() const { return InputVec::Constant(vehicle_.weight() / 4.0); }
  // World acceleration R(q) e3 F / m - g e3 of input u at state x [m/s^2].
  Vec3 acceleration(const StateVec& x, const InputVec& u) const;
  const VehicleModel& vehicle() const { return vehicle_; }

 private:
  StateVec fSparse(const StateVec& x, const InputVec& u, void* jacobian_blocks) const;
  VehicleModel vehicle_;
  Eigen::Matrix4d alloc_ = Eigen::Matrix4d::Zero();  // u -> [F, Mx, My, Mz]
  Eigen::Matrix3d inertia_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d inertia_inv_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> torque_accel_ = Eigen::Matrix<double, 3, 4>::Zero();  // J^-1 A_M
};

}  // namespace altro
}  // namespace quadplan
