#include "quadplan/backend/gcopter/geometry.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <vector>

namespace quadplan {
namespace gcopter {

namespace {
// Faces whose normals differ by less than this angle [rad] (sin) are treated as parallel:
// their intersection line is ill-conditioned and any vertex on it is found from another pair.
constexpr double kParallelSin = 1e-9;
}  // namespace

Polytope clipToBox(const Polytope& p, const Box& box) {
  return intersect(p, Polytope::fromBox(box));
}

Result<Eigen::Matrix3Xd> enumerateVertices(const Polytope& p, double tol, double merge_tol) {
  using R = Result<Eigen::Matrix3Xd>;
  const int m = p.numFaces();
  if (m == 0 || p.A.rows() != p.b.size())
    return R::failure(Status::kInvalidInput, "polytope has no faces");
  if (!p.A.allFinite() || !p.b.allFinite())
    return R::failure(Status::kInvalidInput, "polytope has non-finite entries");
  {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(p.A);
    if (svd.singularValues().size() < 3 || svd.singularValues()(2) < kParallelSin)
      return R::failure(Status::kInvalidInput, "polytope is unbounded (normals span < 3-D)");
  }
  std::vector<Vec3> verts;
  const double inf = std::numeric_limits<double>::infinity();
  for (int j = 0; j < m; ++j) {
    const Vec3 nj = p.A.row(j).transpose();
    for (int k = j + 1; k < m; ++k) {
      const Vec3 nk = p.A.row(k).transpose();
      const Vec3 d = nj.cross(nk);
      const double dn2 = d.squaredNorm();
      if (dn2 < kParallelSin * kParallelSin) continue;
      // Point on both planes: (b_j (n_k x d) + b_k (d x n_j)) / |d|^2, direction d / |d|.
      const Vec3 x0 = (p.b(j) * nk.cross(d) + p.b(k) * d.cross(nj)) / dn2;
      const Vec3 u = d / std::sqrt(dn2);
      double lo = -inf, hi = inf;
      bool empty = false;
      for (int l = 0; l < m && !empty; ++l) {
        if (l == j || l == k) continue;
        const double a = p.A.row(l).dot(u);
        const double c = p.b(l) - p.A.row(l).dot(x0);
        if (std::abs(a) < kParallelSin) {
          if (c < -tol) empty = true;
        } else if (a > 0.0) {
          hi = std::min(hi, c / a);
        } else {
          lo = std::max(lo, c / a);
        }
        if (lo > hi + tol) empty = true;
      }
      if (empty) continue;
      if (!std::isfinite(lo) || !std::isfinite(hi))
        return R::failure(Status::kInvalidInput, "polytope is unbounded");
      verts.push_back(x0 + lo * u);
      verts.push_back(x0 + hi * u);
    }
  }
  // Merge duplicates (every vertex is found from each pair of its faces).
  std::vector<Vec3> unique;
  for (const Vec3& v : verts) {
    bool dup = false;
    for (const Vec3& w : unique) {
      if ((v - w).squaredNorm() <= merge_tol * merge_tol) {
        dup = true;
        break;
      }
    }
    if (!dup && p.violation(v) <= 10.0 * tol + merge_tol) unique.push_back(v);
  }
  if (unique.empty()) return R::failure(Status::kInfeasible, "polytope is empty");
  Eigen::Matrix3Xd out(3, static_cast<int>(unique.size()));
  for (size_t i = 0; i < unique.size(); ++i) out.col(static_cast<int>(i)) = unique[i];
  return R::success(out);
}

Vec3 sphereToHull(const Eigen::Matrix3Xd& V, const Eigen::Ref<const Eigen::VectorXd>& xi) {
  const double n2 = xi.squaredNorm();
  Vec3 q = V.col(0);
  for (int j = 1; j < V.cols(); ++j) q += (xi(j) * xi(j) / n2) * (V.col(j) - V.col(0));
  return q;
}

void sphereToHullGradient(const Eigen::Matrix3Xd& V, const Eigen::Ref<const Eigen::VectorXd>& xi,
                          const Vec3& grad_q, Eigen::Ref<Eigen::VectorXd> grad_xi) {
  // q = v0 + sum_j w_j e_j with w_j = xi_j^2 / |xi|^2:
  //   dw_j/dxi_i = 2 xi_j delta_ij / |xi|^2 - 2 xi_j^2 xi_i / |xi|^4.
  // Two passes over g_j = grad_q . e_j instead of a temporary: this runs for every waypoint
  // in every cost evaluation.
  const int k = static_cast<int>(V.cols());
  const double n2 = xi.squaredNorm();
  const Vec3 v0 = V.col(0);
  double s = 0.0;  // sum_j g_j w_j
  for (int j = 1; j < k; ++j) s += grad_q.dot(V.col(j) - v0) * xi(j) * xi(j) / n2;
  grad_xi(0) += 2.0 * xi(0) * (0.0 - s) / n2;
  for (int i = 1; i < k; ++i) grad_xi(i) += 2.0 * xi(i) * (grad_q.dot(V.col(i) - v0) - s) / n2;
}

Eigen::VectorXd centroidSphereCoords(int k) {
  return Eigen::VectorXd::Constant(k, 1.0 / std::sqrt(static_cast<double>(k)));
}

double timeFromTau(double tau) {
  return tau > 0.0 ? (0.5 * tau + 1.0) * tau + 1.0 : 1.0 / ((0.5 * tau - 1.0) * tau + 1.0);
}

double dTimeDTau(double tau) {
  if (tau > 0.0) return tau + 1.0;
  const double den = (0.5 * tau - 1.0) * tau + 1.0;
  return (1.0 - tau) / (den * den);
}

double tauFromTime(double T) {
  return T > 1.0 ? std::sqrt(2.0 * T - 1.0) - 1.0 : 1.0 - std::sqrt(2.0 / T - 1.0);
}

}  // namespace gcopter
}  // namespace quadplan
