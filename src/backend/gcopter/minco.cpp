#include "quadplan/backend/gcopter/minco.h"

#include <algorithm>
#include <cmath>

namespace quadplan {
namespace gcopter {

namespace {
constexpr int kCoeffs = 6;     // quintic: 2s coefficients per piece, s = 3
constexpr int kBandwidth = 6;  // see the row layout in minco.h
}  // namespace

// ----------------------------------------------------------------------------- banded LU

void BandedSystem::resize(int n, int lower, int upper) {
  n_ = n;
  lower_ = lower;
  upper_ = upper;
  width_ = lower + upper + 1;
  data_.assign(static_cast<size_t>(n) * width_, 0.0);
}

void BandedSystem::setZero() { std::fill(data_.begin(), data_.end(), 0.0); }

bool BandedSystem::factorize(double min_pivot) {
  for (int k = 0; k < n_; ++k) {
    const double pivot = (*this)(k, k);
    if (!std::isfinite(pivot) || std::abs(pivot) <= min_pivot) return false;
    const int i_end = std::min(n_ - 1, k + lower_);
    const int j_end = std::min(n_ - 1, k + upper_);
    for (int i = k + 1; i <= i_end; ++i) {
      double& lik = (*this)(i, k);
      if (lik == 0.0) continue;
      lik /= pivot;
      for (int j = k + 1; j <= j_end; ++j) (*this)(i, j) -= lik * (*this)(k, j);
    }
  }
  return true;
}

void BandedSystem::solve(Eigen::MatrixX3d* bp) const {
  Eigen::MatrixX3d& b = *bp;
  for (int i = 0; i < n_; ++i) {  // L y = b (unit diagonal)
    for (int j = std::max(0, i - lower_); j < i; ++j) b.row(i) -= (*this)(i, j) * b.row(j);
  }
  for (int i = n_ - 1; i >= 0; --i) {  // U x = y
    const int j_end = std::min(n_ - 1, i + upper_);
    for (int j = i + 1; j <= j_end; ++j) b.row(i) -= (*this)(i, j) * b.row(j);
    b.row(i) /= (*this)(i, i);
  }
}

void BandedSystem::solveTranspose(Eigen::MatrixX3d* bp) const {
  Eigen::MatrixX3d& b = *bp;
  for (int i = 0; i < n_; ++i) {  // U^T y = b
    for (int j = std::max(0, i - upper_); j < i; ++j) b.row(i) -= (*this)(j, i) * b.row(j);
    b.row(i) /= (*this)(i, i);
  }
  for (int i = n_ - 1; i >= 0; --i) {  // L^T x = y
    const int j_end = std::min(n_ - 1, i + lower_);
    for (int j = i + 1; j <= j_end; ++j) b.row(i) -= (*this)(j, i) * b.row(j);
  }
}

// ----------------------------------------------------------------------------- MINCO

Eigen::Matrix<double, 1, 6> quinticBasis(double t, int d) {
  Eigen::Matrix<double, 1, 6> r = Eigen::Matrix<double, 1, 6>::Zero();
  double pw = 1.0;  // t^(k-d)
  for (int k = d; k < kCoeffs; ++k) {
    double f = 1.0;
    for (int j = 0; j < d; ++j) f *= static_cast<double>(k - j);
    r(k) = f * pw;
    pw *= t;
  }
  return r;
}

void MincoS3::reset(const Eigen::Matrix3d& head, const Eigen::Matrix3d& tail, int pieces) {
  n_ = pieces;
  head_ = head;
  tail_ = tail;
  m_.resize(kCoeffs * n_, kBandwidth, kBandwidth);
  c_.setZero(kCoeffs * n_, 3);
  T_.setZero(n_);
}

namespace {
// Which end-of-piece derivative each row of knot block evaluates (see minco.h).
constexpr int kKnotRowDerivative[6] = {3, 4, 0, 0, 1, 2};
}  // namespace

bool MincoS3::generate(const Eigen::Matrix3Xd& q, const Eigen::VectorXd& T) {
  if (n_ < 1 || T.size() != n_ || q.cols() != n_ - 1) return false;
  T_ = T;
  m_.setZero();
  c_.setZero(kCoeffs * n_, 3);
  // Start state of piece 0: p = c0, v = c1, a = 2 c2.
  m_(0, 0) = 1.0;
  m_(1, 1) = 1.0;
  m_(2, 2) = 2.0;
  c_.row(0) = head_.col(0).transpose();
  c_.row(1) = head_.col(1).transpose();
  c_.row(2) = head_.col(2).transpose();
  for (int i = 0; i + 1 < n_; ++i) {
    const int r0 = kCoeffs * i + 3, c0 = kCoeffs * i, c1 = kCoeffs * (i + 1);
    for (int k = 0; k < 6; ++k) {
      const int d = kKnotRowDerivative[k];
      const auto beta = quinticBasis(T(i), d);
      for (int j = d; j < kCoeffs; ++j) m_(r0 + k, c0 + j) = beta(j);
    }
    // Continuity rows subtract the next piece's derivative at tau = 0 (d! c_d).
    m_(r0 + 0, c1 + 3) = -6.0;
    m_(r0 + 1, c1 + 4) = -24.0;
    m_(r0 + 3, c1 + 0) = -1.0;
    m_(r0 + 4, c1 + 1) = -1.0;
    m_(r0 + 5, c1 + 2) = -2.0;
    c_.row(r0 + 2) = q.col(i).transpose();
  }
  const int rl = kCoeffs * n_ - 3, cl = kCoeffs * (n_ - 1);
  for (int d = 0; d < 3; ++d) {
    const auto beta = quinticBasis(T(n_ - 1), d);
    for (int j = d; j < kCoeffs; ++j) m_(rl + d, cl + j) = beta(j);
    c_.row(rl + d) = tail_.col(d).transpose();
  }
  if (!m_.factorize()) return false;
  m_.solve(&c_);
  return c_.allFinite();
}

double MincoS3::energy() const {
  double e = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double t1 = T_(i), t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
    const auto c3 = c_.row(kCoeffs * i + 3), c4 = c_.row(kCoeffs * i + 4),
               c5 = c_.row(kCoeffs * i + 5);
    e += 36.0 * c3.squaredNorm() * t1 + 144.0 * c3.dot(c4) * t2 +
         (192.0 * c4.squaredNorm() + 240.0 * c3.dot(c5)) * t3 + 720.0 * c4.dot(c5) * t4 +
         720.0 * c5.squaredNorm() * t5;
  }
  return e;
}

void MincoS3::addEnergyGradient(Eigen::MatrixX3d* grad_c, Eigen::VectorXd* grad_t) const {
  for (int i = 0; i < n_; ++i) {
    const double t1 = T_(i), t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
    const int r = kCoeffs * i;
    const Eigen::RowVector3d c3 = c_.row(r + 3), c4 = c_.row(r + 4), c5 = c_.row(r + 5);
    grad_c->row(r + 3) += 72.0 * t1 * c3 + 144.0 * t2 * c4 + 240.0 * t3 * c5;
    grad_c->row(r + 4) += 144.0 * t2 * c3 + 384.0 * t3 * c4 + 720.0 * t4 * c5;
    grad_c->row(r + 5) += 240.0 * t3 * c3 + 720.0 * t4 * c4 + 1440.0 * t5 * c5;
    (*grad_t)(i) += 36.0 * c3.squaredNorm() + 288.0 * t1 * c3.dot(c4) +
                    3.0 * t2 * (192.0 * c4.squaredNorm() + 240.0 * c3.dot(c5)) +
                    2880.0 * t3 * c4.dot(c5) + 3600.0 * t4 * c5.squaredNorm();
  }
}

void MincoS3::propagateGradient(const Eigen::MatrixX3d& partial_c, const Eigen::VectorXd& partial_t,
                                Eigen::Matrix3Xd* grad_q, Eigen::VectorXd* grad_t) const {
  Eigen::MatrixX3d g = partial_c;
  m_.solveTranspose(&g);  // adjoint: M^T G = dK/dc
  grad_q->resize(3, n_ - 1);
  *grad_t = partial_t;
  // dK/dT_i = partial - G^T (dM/dT_i) c; row (piece i end, derivative d) changes by
  // beta_{d+1}(T_i) c_i.
  for (int i = 0; i + 1 < n_; ++i) {
    const int r0 = kCoeffs * i + 3;
    const auto ci = c_.middleRows<kCoeffs>(kCoeffs * i);
    grad_q->col(i) = g.row(r0 + 2).transpose();
    double s = 0.0;
    for (int k = 0; k < 6; ++k) {
      const auto beta = quinticBasis(T_(i), kKnotRowDerivative[k] + 1);
      s += g.row(r0 + k).dot(beta * ci);
    }
    (*grad_t)(i) -= s;
  }
  const int rl = kCoeffs * n_ - 3;
  const auto cl = c_.middleRows<kCoeffs>(kCoeffs * (n_ - 1));
  double s = 0.0;
  for (int d = 0; d < 3; ++d) s += g.row(rl + d).dot(quinticBasis(T_(n_ - 1), d + 1) * cl);
  (*grad_t)(n_ - 1) -= s;
}

Trajectory MincoS3::toTrajectory() const {
  std::vector<double> durations(n_);
  std::vector<Trajectory::Coeffs> coeffs(n_);
  for (int i = 0; i < n_; ++i) {
    durations[i] = T_(i);
    coeffs[i] = c_.middleRows<kCoeffs>(kCoeffs * i).transpose();
  }
  return Trajectory(std::move(durations), std::move(coeffs));
}

}  // namespace gcopter
}  // namespace quadplan
