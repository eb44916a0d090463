#include "quadplan/backend/gcopter/geometry.h"

#include <algorithm>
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
  // Faces as contiguous rows: the line clipping below is O(m^3) and was a third of the
  // back-end's instructions. Dot products keep Eigen's order (x + (y + z)) so the vertices are
  // bit-identical to the column-major form's.
  std::vector<double> f(4 * static_cast<size_t>(m));
  for (int l = 0; l < m; ++l) {
    f[4 * l] = p.A(l, 0);
    f[4 * l + 1] = p.A(l, 1);
    f[4 * l + 2] = p.A(l, 2);
    f[4 * l + 3] = p.b(l);
  }
  // Faces tightest around a rough centre (least squares A c ~ b) first: they empty most lines
  // within a few tests, the far ones (the closing box) rarely do.
  std::vector<int> order(m);
  {
    const Vec3 c = (p.A.transpose() * p.A).ldlt().solve(p.A.transpose() * p.b);
    std::vector<double> slack(m);
    for (int l = 0; l < m; ++l) {
      order[l] = l;
      slack[l] = p.b(l) - p.A.row(l).dot(c);
    }
    std::sort(order.begin(), order.end(), [&](int x, int y) { return slack[x] < slack[y]; });
  }
  std::vector<Vec3> verts;
  const double inf = std::numeric_limits<double>::infinity();
  // The two faces that emptied the last empty line are tried first: neighbouring lines tend
  // to die on the same pair. lo only grows and hi only shrinks, so the order of the faces
  // changes neither the emptiness test nor the end points.
  int hint_lo = -1, hint_hi = -1;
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
      int arg_lo = -1, arg_hi = -1;
      bool empty = false;
      auto clip = [&](int l) {
        const double* r = &f[4 * l];
        const double a = r[0] * u.x() + (r[1] * u.y() + r[2] * u.z());
        const double c = r[3] - (r[0] * x0.x() + (r[1] * x0.y() + r[2] * x0.z()));
        if (std::abs(a) < kParallelSin) {
          if (c < -tol) empty = true;
        } else if (a > 0.0) {
          const double t = c / a;
          if (t < hi) hi = t, arg_hi = l;
        } else {
          const double t = c / a;
          if (t > lo) lo = t, arg_lo = l;
        }
        if (lo > hi + tol) empty = true;
      };
      for (int l : {hint_lo, hint_hi})
        if (l >= 0 && l != j && l != k && !empty) clip(l);
      for (int i = 0; i < m && !empty; ++i) {
        const int l = order[i];
        if (l != j && l != k) clip(l);
      }
      if (empty) {
        if (arg_lo >= 0 && arg_hi >= 0) hint_lo = arg_lo, hint_hi = arg_hi;
        continue;
      }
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
