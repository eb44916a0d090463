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

// The three routines below are written once over raw row pointers (row i's diagonal at
// a + i * w + lower; entry (i, j) at that + j - i) and instantiated for MINCO's bandwidths
// 6/6 as compile-time constants, so the inner loops unroll: the generic (i, j) indexing was
// a quarter of the cost function's instructions. Same operations in the same order as the
// textbook loops, so the results are bitwise those of the generic instance.
namespace {

template <int kLower, int kUpper>
bool bandFactorize(double* a, int n, int lower, int upper, double min_pivot) {
  const int L = kLower >= 0 ? kLower : lower, U = kUpper >= 0 ? kUpper : upper, w = L + U + 1;
  for (int k = 0; k < n; ++k) {
    const double* rk = a + static_cast<size_t>(k) * w + L;
    const double pivot = rk[0];
    if (!std::isfinite(pivot) || std::abs(pivot) <= min_pivot) return false;
    const int i_end = std::min(n - 1, k + L);
    const int j_cnt = std::min(n - 1, k + U) - k;
    for (int i = k + 1; i <= i_end; ++i) {
      double* ri = a + static_cast<size_t>(i) * w + L - i;  // ri[j] = entry (i, j)
      double& lik = ri[k];
      if (lik == 0.0) continue;
      lik /= pivot;
      const double l = lik;
      if (j_cnt == U) {
        for (int jj = 1; jj <= U; ++jj) ri[k + jj] -= l * rk[jj];
      } else {
        for (int jj = 1; jj <= j_cnt; ++jj) ri[k + jj] -= l * rk[jj];
      }
    }
  }
  return true;
}

// Solves for the three right-hand sides (columns x, y, z) together so that every matrix
// entry is loaded once; each column sees the same operations in the same order as alone.
template <int kLower, int kUpper>
void bandSolve(const double* a, int n, int lower, int upper, double* x, double* y, double* z) {
  const int L = kLower >= 0 ? kLower : lower, U = kUpper >= 0 ? kUpper : upper, w = L + U + 1;
  for (int i = 0; i < n; ++i) {  // L y = b (unit diagonal), j ascending
    const double* ri = a + static_cast<size_t>(i) * w + L - i;
    double u = x[i], v = y[i], t = z[i];
    if (i >= L) {
      for (int jj = L; jj >= 1; --jj) {
        const double e = ri[i - jj];
        u -= e * x[i - jj];
        v -= e * y[i - jj];
        t -= e * z[i - jj];
      }
    } else {
      for (int j = 0; j < i; ++j) {
        u -= ri[j] * x[j];
        v -= ri[j] * y[j];
        t -= ri[j] * z[j];
      }
    }
    x[i] = u;
    y[i] = v;
    z[i] = t;
  }
  for (int i = n - 1; i >= 0; --i) {  // U x = y, j ascending
    const double* ri = a + static_cast<size_t>(i) * w + L - i;
    const int j_end = std::min(n - 1, i + U);
    double u = x[i], v = y[i], t = z[i];
    if (j_end == i + U) {
      for (int jj = 1; jj <= U; ++jj) {
        const double e = ri[i + jj];
        u -= e * x[i + jj];
        v -= e * y[i + jj];
        t -= e * z[i + jj];
      }
    } else {
      for (int j = i + 1; j <= j_end; ++j) {
        u -= ri[j] * x[j];
        v -= ri[j] * y[j];
        t -= ri[j] * z[j];
      }
    }
    const double d = ri[i];
    x[i] = u / d;
    y[i] = v / d;
    z[i] = t / d;
  }
}

template <int kLower, int kUpper>
void bandSolveTranspose(const double* a, int n, int lower, int upper, double* x, double* y,
                        double* z) {
  const int L = kLower >= 0 ? kLower : lower, U = kUpper >= 0 ? kUpper : upper, w = L + U + 1;
  // Entry (j, i) of row j at a[j * w + L + i - j]: walking down column i steps by w - 1.
  const int down = w - 1;
  for (int i = 0; i < n; ++i) {  // U^T y = b, j ascending
    const int j0 = std::max(0, i - U);
    const double* e = a + static_cast<size_t>(j0) * w + L + i - j0;  // entry (j0, i)
    double u = x[i], v = y[i], t = z[i];
    for (int j = j0; j < i; ++j, e += down) {
      u -= *e * x[j];
      v -= *e * y[j];
      t -= *e * z[j];
    }
    const double d = *e;  // entry (i, i)
    x[i] = u / d;
    y[i] = v / d;
    z[i] = t / d;
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y, j ascending
    const int j_end = std::min(n - 1, i + L);
    if (j_end == i) continue;
    const double* e = a + static_cast<size_t>(i + 1) * w + L - 1;  // entry (i + 1, i)
    double u = x[i], v = y[i], t = z[i];
    for (int j = i + 1; j <= j_end; ++j, e += down) {
      u -= *e * x[j];
      v -= *e * y[j];
      t -= *e * z[j];
    }
    x[i] = u;
    y[i] = v;
    z[i] = t;
  }
}

}  // namespace

bool BandedSystem::factorize(double min_pivot) {
  if (lower_ == kBandwidth && upper_ == kBandwidth)
    return bandFactorize<kBandwidth, kBandwidth>(data_.data(), n_, lower_, upper_, min_pivot);
  return bandFactorize<-1, -1>(data_.data(), n_, lower_, upper_, min_pivot);
}

void BandedSystem::solve(Eigen::MatrixX3d* bp) const {
  double *x = bp->col(0).data(), *y = bp->col(1).data(), *z = bp->col(2).data();
  if (lower_ == kBandwidth && upper_ == kBandwidth)
    bandSolve<kBandwidth, kBandwidth>(data_.data(), n_, lower_, upper_, x, y, z);
  else
    bandSolve<-1, -1>(data_.data(), n_, lower_, upper_, x, y, z);
}

void BandedSystem::solveTranspose(Eigen::MatrixX3d* bp) const {
  double *x = bp->col(0).data(), *y = bp->col(1).data(), *z = bp->col(2).data();
  if (lower_ == kBandwidth && upper_ == kBandwidth)
    bandSolveTranspose<kBandwidth, kBandwidth>(data_.data(), n_, lower_, upper_, x, y, z);
  else
    bandSolveTranspose<-1, -1>(data_.data(), n_, lower_, upper_, x, y, z);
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

// quinticBasis(t, d) for d = 0..5 at once (row d), from one power table: the system and
// its gradient need six rows per knot, and building each row alone was 3 % of the cost
// function. Same products as quinticBasis, so the entries are bitwise equal.
struct BasisRows {
  explicit BasisRows(double t) {
    double pw[kCoeffs];
    pw[0] = 1.0;
    for (int k = 1; k < kCoeffs; ++k) pw[k] = pw[k - 1] * t;
    for (int d = 0; d < kCoeffs; ++d) {
      for (int k = 0; k < d; ++k) rows[d](k) = 0.0;
      for (int k = d; k < kCoeffs; ++k) {
        double f = 1.0;
        for (int j = 0; j < d; ++j) f *= static_cast<double>(k - j);
        rows[d](k) = f * pw[k - d];
      }
    }
  }
  Eigen::Matrix<double, 1, 6> rows[kCoeffs];
};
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
    const BasisRows basis(T(i));
    for (int k = 0; k < 6; ++k) {
      const int d = kKnotRowDerivative[k];
      const auto& beta = basis.rows[d];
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
  const BasisRows last(T(n_ - 1));
  for (int d = 0; d < 3; ++d) {
    const auto& beta = last.rows[d];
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
    const BasisRows basis(T_(i));
    double s = 0.0;
    for (int k = 0; k < 6; ++k)
      s += g.row(r0 + k).dot(basis.rows[kKnotRowDerivative[k] + 1] * ci);
    (*grad_t)(i) -= s;
  }
  const int rl = kCoeffs * n_ - 3;
  const auto cl = c_.middleRows<kCoeffs>(kCoeffs * (n_ - 1));
  const BasisRows last(T_(n_ - 1));
  double s = 0.0;
  for (int d = 0; d < 3; ++d) s += g.row(rl + d).dot(last.rows[d + 1] * cl);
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
