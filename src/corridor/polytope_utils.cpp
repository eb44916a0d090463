#include "quadplan/corridor/polytope_utils.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace quadplan {

bool clipSegment(const Polytope& poly, const Vec3& p, const Vec3& q, double* t0, double* t1,
                 double tol) {
  double lo = 0.0, hi = 1.0;
  const Vec3 d = q - p;
  for (int i = 0; i < poly.numFaces(); ++i) {
    const double num = poly.b(i) + tol - poly.A.row(i).dot(p);
    const double den = poly.A.row(i).dot(d);
    if (std::abs(den) < 1e-15) {
      if (num < 0.0) return false;
      continue;
    }
    const double t = num / den;
    if (den > 0.0)
      hi = std::min(hi, t);
    else
      lo = std::max(lo, t);
    if (lo > hi) return false;
  }
  *t0 = lo;
  *t1 = hi;
  return true;
}

namespace {
constexpr double kPivotEps = 1e-12;
constexpr int kMaxPivots = 5000;
}  // namespace

ChebyshevBall chebyshevCenter(const Polytope& poly, double radius_cap, const Vec3& hint) {
  ChebyshevBall out;
  const int m = poly.numFaces();
  if (m == 0) return out;
  // Slacks at the hint, and r0 strictly below all of them so z = 0 is feasible.
  Eigen::VectorXd q = poly.b - poly.A * hint;
  const double r0 = std::min(0.0, q.minCoeff()) - 1.0;
  // Variables z = (c+ (3), c- (3), r'), all >= 0; rows: m faces + the cap on r'.
  const int nv = 7, rows = m + 1, cols = nv + rows + 1, rhs = cols - 1;
  std::vector<double> T(static_cast<size_t>((rows + 1) * cols), 0.0);
  auto at = [&](int i, int j) -> double& { return T[static_cast<size_t>(i) * cols + j]; };
  for (int i = 0; i < m; ++i) {
    for (int k = 0; k < 3; ++k) {
      at(i, k) = poly.A(i, k);
      at(i, 3 + k) = -poly.A(i, k);
    }
    at(i, 6) = 1.0;
    at(i, nv + i) = 1.0;
    at(i, rhs) = q(i) - r0;
  }
  at(m, 6) = 1.0;
  at(m, nv + m) = 1.0;
  at(m, rhs) = std::max(radius_cap - r0, 0.0);
  at(rows, 6) = -1.0;  // objective row: maximise r'
  std::vector<int> basis(rows), nz;
  nz.reserve(cols);
  for (int i = 0; i < rows; ++i) basis[i] = nv + i;

  for (int it = 0;; ++it) {
    if (it >= kMaxPivots) return out;
    int enter = -1;
    for (int j = 0; j < cols - 1; ++j)
      if (at(rows, j) < -kPivotEps) {
        enter = j;  // Bland: smallest index
        break;
      }
    if (enter < 0) break;
    int leave = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < rows; ++i) {
      const double a = at(i, enter);
      if (a <= kPivotEps) continue;
      const double ratio = at(i, rhs) / a;
      if (ratio < best - 1e-15 ||
          (ratio <= best + 1e-15 && leave >= 0 && basis[i] < basis[leave])) {
        best = std::min(best, ratio);
        leave = i;
      }
    }
    if (leave < 0) return out;  // unbounded: cannot happen with the cap
    const double piv = at(leave, enter);
    // The pivot row is mostly zeros (its slack columns): the other rows are updated only in
    // its non-zero columns (x - f * 0 is x, up to the sign of a zero).
    nz.clear();
    for (int j = 0; j < cols; ++j) {
      at(leave, j) /= piv;
      if (at(leave, j) != 0.0) nz.push_back(j);
    }
    const double* lr = &at(leave, 0);
    for (int i = 0; i <= rows; ++i) {
      if (i == leave) continue;
      const double f = at(i, enter);
      if (f == 0.0) continue;
      double* row = &at(i, 0);
      for (int j : nz) row[j] -= f * lr[j];
    }
    basis[leave] = enter;
  }
  double z[7] = {0, 0, 0, 0, 0, 0, 0};
  for (int i = 0; i < rows; ++i)
    if (basis[i] < nv) z[basis[i]] = at(i, rhs);
  out.center = hint + Vec3(z[0] - z[3], z[1] - z[4], z[2] - z[5]);
  // Report the radius actually achieved by the centre (robust to round-off in the tableau).
  out.radius = std::min(radius_cap, -poly.violation(out.center));
  out.ok = true;
  return out;
}

}  // namespace quadplan
