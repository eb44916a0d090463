// MINCO for s = 3 (Wang et al., T-RO 2022): the minimum-jerk piecewise quintic through fixed
// interior waypoints q_1..q_{N-1} with durations T_1..T_N, start/end position, velocity and
// acceleration fixed, and C^4 continuity at the interior knots. Its 6N x 3 coefficients solve
// one banded linear system M(T) c = b(q); the gradient of any cost K(c, T) with respect to q
// and T follows from the adjoint of the same system (M^T G = dK/dc), so both directions cost
// O(N).
//
// Row layout of M (bandwidth 6 below and above the diagonal): rows 0..2 fix the start
// position/velocity/acceleration of piece 0; for every interior knot i (end of piece i) rows
// 6i+3..6i+8 are: jerk continuity, snap continuity, position = waypoint, position, velocity
// and acceleration continuity; rows 6N-3..6N-1 fix the end state of the last piece. Ordering
// rows by the lowest derivative that appears keeps every entry within 6 of the diagonal.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "quadplan/core/types.h"

namespace quadplan {
namespace gcopter {

// Square banded matrix with `lower`/`upper` bandwidths, factorised by LU without pivoting
// (MINCO's matrix is non-singular for positive durations and needs no pivoting in practice;
// factorize() reports a vanishing pivot instead of dividing by it).
class BandedSystem {
 public:
  void resize(int n, int lower, int upper);
  void setZero();
  int size() const { return n_; }
  // Entry (i, j) with |i - j| within the band.
  double& operator()(int i, int j) { return data_[index(i, j)]; }
  double operator()(int i, int j) const { return data_[index(i, j)]; }
  // In-place LU; false if a pivot is not finite or its magnitude is <= min_pivot.
  bool factorize(double min_pivot = 1e-300);
  // Solves M X = B (or M^T X = B) in place after factorize().
  void solve(Eigen::MatrixX3d* b) const;
  void solveTranspose(Eigen::MatrixX3d* b) const;

 private:
  int index(int i, int j) const { return i * width_ + (j - i + lower_); }
  int n_ = 0, lower_ = 0, upper_ = 0, width_ = 1;
  std::vector<double> data_;  // row-major band storage: width_ = lower + upper + 1 per row
};

// Minimum-jerk MINCO. Coefficient block of piece i is rows 6i..6i+5 of coeffs(): row k
// multiplies tau^k, columns are x, y, z.
class MincoS3 {
 public:
  // head/tail columns: position, velocity, acceleration.
  void reset(const Eigen::Matrix3d& head, const Eigen::Matrix3d& tail, int pieces);
  int pieces() const { return n_; }

  // Builds and solves the system; waypoints 3 x (N-1), durations N (all > 0). Returns false
  // if the factorisation fails (e.g. a zero duration); coeffs() is then undefined.
  bool generate(const Eigen::Matrix3Xd& waypoints, const Eigen::VectorXd& durations);

  const Eigen::MatrixX3d& coeffs() const { return c_; }
  const Eigen::VectorXd& durations() const { return T_; }

  // Integral of |jerk|^2 over all pieces and its partial gradients (added to *grad_c,
  // 6N x 3, and *grad_t, N) for fixed coefficients.
  double energy() const;
  void addEnergyGradient(Eigen::MatrixX3d* grad_c, Eigen::VectorXd* grad_t) const;

  // Total gradient through the linear system: given the partials dK/dc (6N x 3) and
  // dK/dT (N) of a cost K(c(q, T), T), writes dK/dq (3 x (N-1)) and dK/dT (N).
  void propagateGradient(const Eigen::MatrixX3d& partial_c, const Eigen::VectorXd& partial_t,
                         Eigen::Matrix3Xd* grad_q, Eigen::VectorXd* grad_t) const;

  Trajectory toTrajectory() const;

 private:
  int n_ = 0;
  Eigen::Matrix3d head_ = Eigen::Matrix3d::Zero(), tail_ = Eigen::Matrix3d::Zero();
  Eigen::VectorXd T_;
  BandedSystem m_;
  Eigen::MatrixX3d c_;
};

// Row vector of the d-th derivative of (1, t, ..., t^5) at t.
Eigen::Matrix<double, 1, 6> quinticBasis(double t, int d);

}  // namespace gcopter
}  // namespace quadplan
