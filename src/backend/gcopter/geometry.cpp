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

namespace {
// Four faces per operation (GCC vector extensions: 256-bit in the AVX2 clone, two SSE2
// operations in the baseline one). The products and sums are written in the scalar order
// and the AVX2 target has no FMA to contract them, so every t is the scalar loop's.
typedef double V4 __attribute__((vector_size(32), aligned(8)));
typedef long long M4 __attribute__((vector_size(32), aligned(8)));

struct LineClip {
  double lo, hi;
  int arg_lo, arg_hi;  // faces (positions in the face blocks) that set lo / hi, -1 if none
  bool empty;
};

// Clips the line x0 + t u against the faces in `blocks` blocks of four (x[4] y[4] z[4] b[4];
// padding faces have a zero normal and b = 1, so they never cut), skipping faces j and k (the
// line's own), from the state in *lc; stops after the first block that empties the line. lo
// only grows and hi only shrinks, so testing after a block instead of after each face gives
// the same verdict and the same end points.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void clipBlocks(const double* faces, int blocks, const Vec3& x0, const Vec3& u, int j, int k,
                double tol, LineClip* lc) {
  const double inf = std::numeric_limits<double>::infinity();
  V4 lo = {lc->lo, -inf, -inf, -inf}, hi = {lc->hi, inf, inf, inf};
  V4 arg_lo = {static_cast<double>(lc->arg_lo), -1, -1, -1},
     arg_hi = {static_cast<double>(lc->arg_hi), -1, -1, -1};
  V4 idx = {0, 1, 2, 3};
  const V4 zero = {0, 0, 0, 0};
  const double dj = j, dk = k;
  for (int blk = 0; blk < blocks; ++blk, idx += 4.0) {
    const double* f = faces + 16 * blk;
    const V4 ax = *reinterpret_cast<const V4*>(f), ay = *reinterpret_cast<const V4*>(f + 4),
             az = *reinterpret_cast<const V4*>(f + 8), b = *reinterpret_cast<const V4*>(f + 12);
    const V4 a = ax * u.x() + (ay * u.y() + az * u.z());
    const V4 c = b - (ax * x0.x() + (ay * x0.y() + az * x0.z()));
    const V4 t = c / a;
    const M4 own = (idx == dj) | (idx == dk);
    const M4 parallel = (a < zero ? -a : a) < kParallelSin;
    const M4 cuts = ~own & ~parallel;
    const M4 tighter_hi = cuts & (a > zero) & (t < hi);
    const M4 tighter_lo = cuts & (a < zero) & (t > lo);
    hi = tighter_hi ? t : hi;
    arg_hi = tighter_hi ? idx : arg_hi;
    lo = tighter_lo ? t : lo;
    arg_lo = tighter_lo ? idx : arg_lo;
    const M4 outside = ~own & parallel & (c < -tol);
    double lo_max = lo[0], hi_min = hi[0];
    for (int l = 1; l < 4; ++l) {
      lo_max = std::max(lo_max, lo[l]);
      hi_min = std::min(hi_min, hi[l]);
    }
    if ((outside[0] | outside[1] | outside[2] | outside[3]) || lo_max > hi_min + tol) {
      lc->empty = true;
      break;
    }
  }
  lc->lo = lo[0];
  lc->hi = hi[0];
  lc->arg_lo = static_cast<int>(arg_lo[0]);
  lc->arg_hi = static_cast<int>(arg_hi[0]);
  for (int l = 1; l < 4; ++l) {
    if (lo[l] > lc->lo) lc->lo = lo[l], lc->arg_lo = static_cast<int>(arg_lo[l]);
    if (hi[l] < lc->hi) lc->hi = hi[l], lc->arg_hi = static_cast<int>(arg_hi[l]);
  }
}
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
  // Faces in blocks of four (clipBlocks), tightest around a rough centre (least squares
  // A c ~ b) first: they empty most lines within a few tests, the far ones (the closing box)
  // rarely do. The line clipping below is O(m^3) and was a fifth of the back-end's time. Dot
  // products keep Eigen's order (x + (y + z)) so the vertices are bit-identical to the
  // column-major form's.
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
  std::vector<int> rank(m);  // position of face l in order
  for (int i = 0; i < m; ++i) rank[order[i]] = i;
  const int blocks = (m + 3) / 4;
  std::vector<double> f(16 * static_cast<size_t>(blocks), 0.0);
  for (int i = 0; i < 4 * blocks; ++i) {
    double* blk = &f[16 * (i / 4) + i % 4];
    if (i >= m) {
      blk[12] = 1.0;  // padding: 0 . x <= 1
      continue;
    }
    const int l = order[i];
    blk[0] = p.A(l, 0);
    blk[4] = p.A(l, 1);
    blk[8] = p.A(l, 2);
    blk[12] = p.b(l);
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
      LineClip lc{-inf, inf, -1, -1, false};
      // The hint faces one by one, then all faces four at a time.
      for (int i : {hint_lo, hint_hi}) {
        if (i < 0 || i == rank[j] || i == rank[k] || lc.empty) continue;
        const double* r = &f[16 * (i / 4) + i % 4];
        const double a = r[0] * u.x() + (r[4] * u.y() + r[8] * u.z());
        const double c = r[12] - (r[0] * x0.x() + (r[4] * x0.y() + r[8] * x0.z()));
        if (std::abs(a) < kParallelSin) {
          if (c < -tol) lc.empty = true;
        } else if (a > 0.0) {
          const double t = c / a;
          if (t < lc.hi) lc.hi = t, lc.arg_hi = i;
        } else {
          const double t = c / a;
          if (t > lc.lo) lc.lo = t, lc.arg_lo = i;
        }
        if (lc.lo > lc.hi + tol) lc.empty = true;
      }
      if (!lc.empty) clipBlocks(f.data(), blocks, x0, u, rank[j], rank[k], tol, &lc);
      if (lc.empty) {
        if (lc.arg_lo >= 0 && lc.arg_hi >= 0) hint_lo = lc.arg_lo, hint_hi = lc.arg_hi;
        continue;
      }
      const double lo = lc.lo, hi = lc.hi;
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
