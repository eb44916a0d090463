// Time-integrated constraint penalties of GCOPTER: every piece is sampled at K+1 equally
// spaced instants (trapezoidal weights) and each constraint violation g(x) > 0 is charged
// w * L_mu(g) with the C^2 smoothed exact penalty
//   L_mu(x) = 0                       x <= 0
//           = (mu - x/2) (x / mu)^3   0 < x < mu
//           = x - mu/2                x >= mu.
// Violations (piece i uses polytope i):
//   corridor  A_h p - b_h                      [m]        per face h
//   speed     |v|^2 - v_max^2                 [m^2/s^2]
//   thrust    f - f_max and f_min - f         [N]        f from the flatness map
//   body rate |w|^2 - w_max^2                 [rad^2/s^2]
//   tilt      cos(tilt_max) - cos(tilt)       [-]        (cos form: smooth at hover)
// The partial gradients with respect to the coefficients and the durations are added to the
// caller's buffers; d/dT includes the motion of the sample instants (t_j = j T / K).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "quadplan/core/types.h"
#include "quadplan/dynamics/flatness.h"

namespace quadplan {
namespace gcopter {

// Value and derivative of L_mu at x.
double smoothedL1(double x, double mu, double* grad);

struct PenaltySetup {
  int samples = 16;         // K: intervals per piece
  double smoothing = 1e-2;  // mu
  double w_corridor = 1e4, w_speed = 1e4, w_thrust = 1e5, w_body_rate = 1e4, w_tilt = 1e4;
  double v_max = 3.0;          // [m/s]
  double thrust_min = 2.0;                                // [N] planner floor / vehicle
  double thrust_max = VehicleModel().maxTotalThrust();    // [N] set from the vehicle
  double body_rate_max = 2.1;  // [rad/s]
  double tilt_max = 1.05;      // [rad]
  VehicleModel vehicle;
};

// Each term already weighted and time-integrated.
struct PenaltyTerms {
  double corridor = 0.0, speed = 0.0, thrust = 0.0, body_rate = 0.0, tilt = 0.0;
  double total() const { return corridor + speed + thrust + body_rate + tilt; }
};

// Adds the penalties of all pieces (coeffs: 6N x 3 MINCO layout, durations N, polytopes N)
// to the return value and their partial gradients to *grad_c / *grad_t.
double addSampledPenalties(const PenaltySetup& setup, const std::vector<Polytope>& polytopes,
                           const Eigen::MatrixX3d& coeffs, const Eigen::VectorXd& durations,
                           Eigen::MatrixX3d* grad_c, Eigen::VectorXd* grad_t,
                           PenaltyTerms* terms = nullptr);

}  // namespace gcopter
}  // namespace quadplan
