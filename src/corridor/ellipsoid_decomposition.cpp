#include "quadplan/corridor/ellipsoid_decomposition.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <type_traits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <vector>

#include "../frontend/configure_yaml.h"
#include "quadplan/corridor/polytope_utils.h"
#include "quadplan/map/path_utils.h"

namespace quadplan {

std::string EllipsoidDecompositionParams::validate() const {
  return checkRanges(*this);
}

namespace {

constexpr double kInsideEps = 1e-12;       // ellipsoid distance^2 below 1 - eps counts as inside
constexpr double kPointSeed = 1e-9;        // [m] seed segments shorter than this are points
constexpr double kContainTol = 1e-9;       // [m] path containment tolerance
constexpr double kCollinearTol = 1e-9;     // [m] sampled points this close to a line are on it
constexpr double kCentreClearance = 1e-6;  // [m] planes pass this far inside obstacle centres
constexpr double kRadiusCapFactor = 1.0;   // Chebyshev cap: the local box half-size (xy)
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int64_t kOnePassVoxels = 200000;  // larger local boxes: one streaming pass

struct Ellipsoid {
  Vec3 c = Vec3::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // columns: axes
  Vec3 r = Vec3::Ones();                            // semi-axes
  Vec3 local(const Vec3& p) const { return R.transpose() * (p - c); }
  double dist2(const Vec3& p) const { return local(p).cwiseQuotient(r).squaredNorm(); }
};

// Obstacle points in structure-of-arrays form: the per-point loops below (ball test,
// ellipsoid distance, plane filtering) then run over contiguous doubles and vectorise. The
// first n entries of x, y, z are the points; the storage only grows (it lives across the seeds
// of a path), so a push is one capacity test and shrinking zero-fills nothing.
struct Points {
  std::vector<double> x, y, z;
  size_t n = 0;
  size_t size() const { return n; }
  void clear() { n = 0; }
  void reserve(size_t m) {
    if (x.size() >= m) return;
    x.resize(m);
    y.resize(m);
    z.resize(m);
  }
  void push(double px, double py, double pz) {
    if (n == x.size()) reserve(std::max<size_t>(256, 2 * n));
    x[n] = px;
    y[n] = py;
    z[n] = pz;
    ++n;
  }
  void truncate(size_t k) { n = std::min(n, k); }
  void erase(size_t i) {  // order kept
    for (size_t t = i; t + 1 < n; ++t) x[t] = x[t + 1], y[t] = y[t + 1], z[t] = z[t + 1];
    --n;
  }
  Vec3 at(size_t i) const { return Vec3(x[i], y[i], z[i]); }
};

// n voxels of a row: out[t] = 0 free, 1 surface (occupied with a free 6-neighbour), 2 interior.
// c points at the row (c[-1], c[n] readable), a, b, d, e at its four y/z neighbour rows. With a
// compile-time n (std::integral_constant) and restrict the loop is one vector without alias
// checks.
// Returns whether some voxel is interior.
template <typename Len>
inline uint8_t classifyRun(const uint8_t* __restrict c, const uint8_t* __restrict a,
                           const uint8_t* __restrict b, const uint8_t* __restrict d,
                           const uint8_t* __restrict e, uint8_t* __restrict out, Len n) {
  uint8_t any_interior = 0;
  for (int t = 0; t < static_cast<int>(n); ++t) {
    const uint8_t o = c[t] != 0;
    const uint8_t all = (c[t - 1] != 0) & (c[t + 1] != 0) & (a[t] != 0) & (b[t] != 0) &
                        (d[t] != 0) & (e[t] != 0);
    out[t] = static_cast<uint8_t>(o * (1 + all));
    any_interior |= o & all;
  }
  return any_interior;
}

// Inclusive x-index interval of one box row; empty when lo > hi.
struct Span {
  int lo = 1, hi = 0;
  bool empty() const { return lo > hi; }
};

// Classified map rows, shared by the seeds of one generate() call (consecutive seeds' local
// boxes overlap): flags 0 free, 1 surface, 2 interior for the hull of the x-ranges classified
// so far in each row, stored per row on first use.
class RowCache {
 public:
  explicit RowCache(const VoxelGrid& map)
      : map_(map), dims_(map.dims()),
        slot_(static_cast<size_t>(std::max(dims_.y(), 0)) * std::max(dims_.z(), 0), -1),
        ones_(static_cast<size_t>(std::max(dims_.x(), 0)) + 2, 1),
        cur_(static_cast<size_t>(std::max(dims_.x(), 0)) + 2) {
    // Room for every row: growing the pool reallocated and copied it, and each fresh block
    // page-faulted again (measured: +0.3 ms on the real windows, whose boxes span the map).
    // Left uninitialised (only classified flags are read unmasked) with 8 bytes of padding
    // for the last row's word reads.
    pool_.reset(new uint8_t[static_cast<size_t>(std::max<int64_t>(map.numVoxels(), 0)) + 8]);
  }

  // Flags of map row (j, k) with x indices [u, v] classified (and the rest of the hull); a row
  // whose hull is farther from [u, v] than `keep_gap` voxels restarts at [u, v] instead of
  // classifying the gap. Returns the flags of x = 0 of the row.
  const uint8_t* ensure(int j, int k, int u, int v, int keep_gap) {
    const size_t r = static_cast<size_t>(k) * dims_.y() + j;
    if (slot_[r] < 0) {
      slot_[r] = static_cast<int>(done_.size());
      done_.emplace_back();
      interior_.push_back(0);
    }
    const size_t sl = static_cast<size_t>(slot_[r]);
    Span& d = done_[sl];
    if (!d.empty() && (u > d.hi + keep_gap || v < d.lo - keep_gap)) {
      d = Span();
      interior_[sl] = 0;
    }
    if (d.empty()) {
      classify(j, k, u, v, sl);
      d.lo = u;
      d.hi = v;
    } else {
      // One hull per row: a gap between spans is classified too.
      if (u < d.lo) classify(j, k, u, d.lo - 1, sl);
      if (v > d.hi) classify(j, k, d.hi + 1, v, sl);
      d.lo = std::min(d.lo, u);
      d.hi = std::max(d.hi, v);
    }
    return pool_.get() + sl * dims_.x();
  }
  // Whether row (j, k) may have an interior voxel in x indices s: false only if the classified
  // part of the row covers s and has no interior voxel.
  bool mayHaveInterior(int j, int k, Span s) const {
    const int sl = slot_[static_cast<size_t>(k) * dims_.y() + j];
    if (sl < 0) return true;
    const Span& d = done_[sl];
    return interior_[sl] != 0 || d.empty() || s.lo < d.lo || s.hi > d.hi;
  }

 private:
  // Classifies x indices [u, v] of row (j, k) into slot sl.
  void classify(int j, int k, int u, int v, size_t sl) {
    const uint8_t* occ = map_.data().data();
    const int64_t sy = dims_.x(), sz = static_cast<int64_t>(dims_.x()) * dims_.y();
    const int64_t base = k * sz + j * sy;
    const int n = v - u + 1;
    uint8_t* __restrict out = pool_.get() + sl * dims_.x() + u;
    {
      // A span without an occupied voxel is free. Words of 8 voxels, the last one moved back
      // to end at n (a vector loop's set-up and tail cost more on these short spans).
      const uint8_t* __restrict r = occ + base + u;
      uint64_t any = 0;
      if (n >= 8) {
        for (int t = 0; t < n; t += 8) {
          uint64_t w;
          std::memcpy(&w, r + std::min(t, n - 8), 8);
          any |= w;
        }
      } else {
        for (int t = 0; t < n; ++t) any |= r[t];
      }
      if (!any) {
        std::memset(out, 0, n);
        return;
      }
    }
    // Neighbours outside the map count as occupied (only an in-map free neighbour makes a
    // surface voxel): rows beyond the map read a row of ones.
    const uint8_t* ym = j > 0 ? occ + base - sy : ones_.data() + 1;
    const uint8_t* yp = j + 1 < dims_.y() ? occ + base + sy : ones_.data() + 1;
    const uint8_t* zm = k > 0 ? occ + base - sz : ones_.data() + 1;
    const uint8_t* zp = k + 1 < dims_.z() ? occ + base + sz : ones_.data() + 1;
    // cur_[t + 1] is voxel u + t, with its x neighbours (ones beyond the map).
    cur_[0] = u > 0 ? occ[base + u - 1] : 1;
    std::memcpy(cur_.data() + 1, occ + base + u, n);
    cur_[n + 1] = v + 1 < dims_.x() ? occ[base + v + 1] : 1;
    // Local restrict pointers: uint8_t stores alias everything otherwise and the loop would
    // reload its bounds and not vectorise.
    const uint8_t* __restrict c = cur_.data() + 1;
    const uint8_t* __restrict a = ym + u;
    const uint8_t* __restrict b = yp + u;
    const uint8_t* __restrict d = zm + u;
    const uint8_t* __restrict e = zp + u;
    uint8_t any_interior = 0;
    // Blocks of 16 voxels (one vector each); the last block is moved back to end at n and
    // recomputes a few voxels (same values) instead of a scalar tail, which on short rows
    // cost as much as the vector part.
    if (n >= 16) {
      for (int t0 = 0; t0 < n; t0 += 16) {
        const int s0 = std::min(t0, n - 16);
        any_interior |= classifyRun(c + s0, a + s0, b + s0, d + s0, e + s0, out + s0,
                                    std::integral_constant<int, 16>());
      }
    } else {
      any_interior |= classifyRun(c, a, b, d, e, out, n);
    }
    interior_[sl] |= any_interior;
  }

  const VoxelGrid& map_;
  Vec3i dims_;
  std::vector<int> slot_;  // per map row: its index in done_ / interior_ / pool_, or -1
  std::vector<Span> done_;
  std::vector<uint8_t> interior_, ones_, cur_;
  std::unique_ptr<uint8_t[]> pool_;  // the flags of row slot sl at sl * dims_.x()
};

// Indices of the points of p kept as seed vertices: from each kept point i, the farthest j
// such that every point between lies within tol of the chord [p_i, p_j] and the chord is free
// on the map (tested in that order: the distances are cheaper). The distance of a polyline
// from a segment is largest at a vertex, so the whole dropped piece lies within tol. A chord
// spans at most kMaxSeedSpan points, which bounds the work by n * kMaxSeedSpan^2 for any input
// (a dense recorded path within tol of one line would otherwise cost n^3).
constexpr int kMaxSeedSpan = 64;
std::vector<int> simplifySeeds(const std::vector<Vec3>& p, const VoxelGrid& map, double tol) {
  const int n = static_cast<int>(p.size());
  std::vector<int> keep;
  if (n == 0) return keep;
  keep.push_back(0);
  const double tol2 = tol * tol;
  for (int i = 0; i + 1 < n;) {
    int best = i + 1;
    for (int j = i + 2; j < n && j - i <= kMaxSeedSpan; ++j) {
      const Vec3 ab = p[j] - p[i];
      const double L2 = ab.squaredNorm();
      bool close = true;
      for (int m = i + 1; m < j && close; ++m) {
        const Vec3 am = p[m] - p[i];
        const double t = L2 > 0.0 ? std::clamp(am.dot(ab) / L2, 0.0, 1.0) : 0.0;
        close = (am - t * ab).squaredNorm() <= tol2;
      }
      if (!close || map.segmentCollides(p[i], p[j])) break;
      best = j;
    }
    keep.push_back(best);
    i = best;
  }
  return keep;
}

// One seed's local box [lo, hi] (voxel indices) over a RowCache.
class LocalBox {
 public:
  LocalBox(RowCache* cache, const VoxelGrid& map, const Vec3i& lo, const Vec3i& hi)
      : cache_(*cache), lo_(lo), hi_(hi) {
    res_ = map.resolution();
    inv_res_ = 1.0 / res_;
    c0_ = map.origin() + Vec3::Constant(0.5 * res_);
  }
  double res() const { return res_; }
  const Vec3& firstCentre() const { return c0_; }  // centre of voxel (0, 0, 0)

  // Index interval of the voxel centres x with xlo <= x <= xhi (widened by one voxel against
  // rounding: callers test the points exactly, so a product by 1 / res instead of the
  // division is as good), clipped to the box. Two divisions and the floor / ceil sequences
  // per row were a fifth of the gathering's time.
  Span span(double xlo, double xhi) const {
    Span s;
    if (!(xlo <= xhi)) return s;
    // Clamped in double before the cast: bounds from near-zero normals are far outside int.
    // floor(t) - 1 clipped to [lo, hi + 1], ceil(t) + 1 clipped to [lo - 1, hi].
    const double tl = std::clamp((xlo - c0_.x()) * inv_res_, lo_.x() + 1.0, hi_.x() + 2.0);
    const double th = std::clamp((xhi - c0_.x()) * inv_res_, lo_.x() - 2.0, hi_.x() - 1.0);
    int il = static_cast<int>(tl), ih = static_cast<int>(th);  // truncation towards zero
    il -= il > tl;
    ih += ih < th;
    s.lo = il - 1;
    s.hi = ih + 1;
    return s;
  }
  bool mayHaveInterior(int j, int k, Span s) const { return cache_.mayHaveInterior(j, k, s); }

  // Calls f(x, y, z) for every voxel of row (j, k) in s with flag `want` (1 surface, 2
  // interior), x ascending, classifying what is not yet classified.
  template <class F>
  void visit(int j, int k, Span s, uint8_t want, F&& f) {
    if (s.empty()) return;
    // Within one seed every span lies in the box, so no row restarts (the interior pass
    // relies on the hull holding the last shell's spans).
    const uint8_t* fl = cache_.ensure(j, k, s.lo, s.hi, hi_.x() - lo_.x() + 1);
    const double y = c0_.y() + j * res_, z = c0_.z() + k * res_;
    // Flags are 0, 1, 2: bit want - 1 of every byte, 8 bytes at a time; the last word's bytes
    // past s.hi (the next flags, or the pool's padding) are masked off.
    const uint64_t mask = 0x0101010101010101ULL << (want - 1);
    for (int i = s.lo; i <= s.hi; i += 8) {
      uint64_t w;
      std::memcpy(&w, fl + i, 8);
      w &= mask;
      const int left = s.hi + 1 - i;
      if (left < 8) w &= (uint64_t{1} << (8 * left)) - 1;
      while (w) {
        const int t = i + __builtin_ctzll(w) / 8;
        f(c0_.x() + t * res_, y, z);
        w &= w - 1;
      }
    }
  }

 private:
  RowCache& cache_;
  Vec3i lo_, hi_;
  double res_ = 1.0, inv_res_ = 1.0;
  Vec3 c0_;
};

// x-interval of the row (y, z) inside the quadric (p - c)^T M (p - c) <= D (M symmetric
// positive definite, ia = 1 / M(0, 0)); false if the row misses it.
bool quadricRow(const Eigen::Matrix3d& M, double ia, const Vec3& c, double D, double y, double z,
                double* xlo, double* xhi) {
  const double dy = y - c.y(), dz = z - c.z();
  const double a = M(0, 0), b = M(0, 1) * dy + M(0, 2) * dz;
  const double q = M(1, 1) * dy * dy + 2.0 * M(1, 2) * dy * dz + M(2, 2) * dz * dz - D;
  const double disc = b * b - a * q;
  if (!(disc >= 0.0)) return false;
  const double s = std::sqrt(disc);
  *xlo = c.x() + (-b - s) * ia;
  *xhi = c.x() + (-b + s) * ia;
  return true;
}

// Planes n . p < lim, in structure-of-arrays form for the per-point filters.
struct Planes {
  std::vector<Vec3> normal;
  std::vector<double> offset, support, lim;  // lim = offset - kInsideEps + support
  size_t size() const { return normal.size(); }
  void clear() {
    normal.clear(), offset.clear(), support.clear(), lim.clear();
  }

  // Row bounds, prepared by prepare() for the planes then present: x < a + b y + c z for the
  // planes with n.x >= kMinNx (upper), x > a + b y + c z for n.x <= -kMinNx (lower), and the
  // direct test of row() for the rest (a near-zero n.x would amplify rounding).
  static constexpr double kMinNx = 1e-6;
  std::vector<double> ua, ub, uc, la, lb, lc;
  std::vector<size_t> flat;
  // The rows come slice by slice (z fixed): uz = ua + uc z and lz = la + lc z are formed once
  // per slice, and a row costs one product and one sum per plane.
  std::vector<double> uz, lz;
  double slice_z = kInf;
  void prepare() {
    ua.clear(), ub.clear(), uc.clear(), la.clear(), lb.clear(), lc.clear(), flat.clear();
    slice_z = kInf;
    for (size_t pl = 0; pl < normal.size(); ++pl) {
      const Vec3& n = normal[pl];
      const double r = lim[pl] + kRowSlack;
      if (n.x() >= kMinNx) {
        ua.push_back(r / n.x()), ub.push_back(-n.y() / n.x()), uc.push_back(-n.z() / n.x());
      } else if (n.x() <= -kMinNx) {
        la.push_back(r / n.x()), lb.push_back(-n.y() / n.x()), lc.push_back(-n.z() / n.x());
      } else {
        flat.push_back(pl);
      }
    }
  }
  // x-interval of the row (y, z) admitted by every prepared plane, widened by kRowSlack (and
  // the rounding of the prepared form, < 1e-7 m) so it holds every point the exact test keeps;
  // false if empty. An interval narrower than its rounding comes back as one point. Callers
  // widen it by a voxel and test every point they keep exactly, so the rounding of the bound
  // (here: the order of the sums) never changes which points are kept.
  // On false, *excess is by how much the row misses: lo - hi - 1e-6, or -r for a plane with
  // n.x = 0 (either is >= 0). Along the rows of one z slice the exact excess (the computed
  // terms evaluated without rounding) is a convex function of y, the maximum of affine ones.
  bool row(double y, double z, double* xlo, double* xhi, double* excess) {
    if (z != slice_z) {
      slice_z = z;
      uz.resize(ua.size());
      lz.resize(la.size());
      for (size_t i = 0; i < ua.size(); ++i) uz[i] = ua[i] + uc[i] * z;
      for (size_t i = 0; i < la.size(); ++i) lz[i] = la[i] + lc[i] * z;
    }
    double lo = -kInf, hi = kInf;
    for (size_t pl : flat) {
      const Vec3& n = normal[pl];
      const double r = lim[pl] + kRowSlack - n.y() * y - n.z() * z;
      if (n.x() > 0.0)
        hi = std::min(hi, r / n.x());
      else if (n.x() < 0.0)
        lo = std::max(lo, r / n.x());
      else if (!(r > 0.0)) {
        *excess = -r;
        return false;
      }
    }
    const size_t nu = uz.size(), nl = lz.size();
    const double* __restrict u0 = uz.data();
    const double* __restrict u1 = ub.data();
    const double* __restrict l0 = lz.data();
    const double* __restrict l1 = lb.data();
    for (size_t i = 0; i < nu; ++i) hi = std::min(hi, u0[i] + u1[i] * y);
    for (size_t i = 0; i < nl; ++i) lo = std::max(lo, l0[i] + l1[i] * y);
    if (!(lo <= hi + 1e-6)) {
      *excess = lo - hi - 1e-6;
      return false;
    }
    if (lo > hi) lo = hi = 0.5 * (lo + hi);
    *xlo = lo;
    *xhi = hi;
    return true;
  }
  static constexpr double kRowSlack = 1e-9;  // [m]
};

// Per-seed buffers, kept across the seeds of one generate() call: fresh vectors per seed
// regrew (and page-faulted) the same few thousand points each time.
struct Scratch {
  Points all, ball, inside, pts, reached;
  std::vector<double> dist, fit_dist;
  std::vector<double> keep;
  std::vector<size_t> cut;
  Planes planes, grown;
};

// Squared ellipsoid distances of all points, d[i] = |R^T (p_i - c) ./ r|^2 for i < P.size()
// (the same operations as Ellipsoid::dist2, so ties break the same way), written per
// coordinate so the loop vectorises.
void ellipsoidDist2(const Ellipsoid& E, const Points& P, std::vector<double>* d) {
  const size_t n = P.size();
  if (d->size() < n) d->resize(n);  // never shrunk: regrowing zero-filled it per seed
  const Eigen::Matrix3d& R = E.R;
  const double r00 = R(0, 0), r10 = R(1, 0), r20 = R(2, 0), r01 = R(0, 1), r11 = R(1, 1),
               r21 = R(2, 1), r02 = R(0, 2), r12 = R(1, 2), r22 = R(2, 2);
  const double s0 = E.r(0), s1 = E.r(1), s2 = E.r(2);
  const double cx = E.c.x(), cy = E.c.y(), cz = E.c.z();
  const double* __restrict px = P.x.data();
  const double* __restrict py = P.y.data();
  const double* __restrict pz = P.z.data();
  double* __restrict out = d->data();
  for (size_t i = 0; i < n; ++i) {
    const double dx = px[i] - cx, dy = py[i] - cy, dz = pz[i] - cz;
    const double u = (r00 * dx + r10 * dy + r20 * dz) / s0;
    const double v = (r01 * dx + r11 * dy + r21 * dz) / s1;
    const double w = (r02 * dx + r12 * dy + r22 * dz) / s2;
    out[i] = u * u + v * v + w * w;
  }
}

// Liu et al.'s ellipsoid for a segment seed [a, b] (|b - a| >= kPointSeed): the ball on
// [a, b], shrunk until no obstacle is strictly inside. `inside` holds the obstacles strictly
// inside that ball (a plain distance test, ballRadius2()), in gathering order; the shrinking
// loop only ever looks at these (E only shrinks: no obstacle re-enters).
double ballRadius2(double len) { return 0.25 * len * len * (1.0 - kInsideEps); }

Ellipsoid fitSegmentEllipsoid(const Vec3& a, const Vec3& b, Points& inside,
                               std::vector<double>& d) {
  Ellipsoid E;
  E.c = 0.5 * (a + b);
  const double len = (b - a).norm();
  const Vec3 e1 = (b - a) / len;
  Vec3 e2 = e1.unitOrthogonal();
  E.R.col(0) = e1;
  E.R.col(1) = e2;
  E.R.col(2) = e1.cross(e2);
  E.r = Vec3::Constant(0.5 * len);
  // The closest point strictly inside E (first on ties) after dropping those on or outside
  // its boundary; -1 if none is left.
  auto refilter = [&]() {
    ellipsoidDist2(E, inside, &d);
    size_t k = 0;
    int nearest = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < inside.size(); ++i) {
      if (!(d[i] < 1.0 - kInsideEps)) continue;
      if (d[i] < bd) {
        bd = d[i];
        nearest = static_cast<int>(k);
      }
      inside.x[k] = inside.x[i];
      inside.y[k] = inside.y[i];
      inside.z[k] = inside.z[i];
      ++k;
    }
    inside.truncate(k);
    return nearest;
  };
  // The obstacle that defined the last shrink lies on the boundary; rounding may leave it a
  // hair inside, so it is dropped explicitly.
  auto drop = [&](int i) { inside.erase(static_cast<size_t>(i)); };
  int p = refilter();
  if (p >= 0) {
    // Axis 2 towards the closest obstacle, shrunk to put it on the boundary.
    const Vec3 q = E.local(inside.at(p));
    const double rho = std::max(std::hypot(q.y(), q.z()), kPointSeed);
    e2 = (q.y() * E.R.col(1) + q.z() * E.R.col(2)) / rho;
    E.R.col(1) = e2;
    E.R.col(2) = e1.cross(e2);
    const double r2 = rho / std::sqrt(std::max(1.0 - (q.x() / E.r(0)) * (q.x() / E.r(0)), 1e-18));
    E.r(1) = E.r(2) = std::min(r2, E.r(0));
    drop(p);
    p = refilter();
  }
  while (p >= 0) {
    // Shrink axis 3 (or axis 2, whichever keeps the larger cross-section r2 r3).
    const Vec3 q = E.local(inside.at(p));
    const double ux = (q.x() / E.r(0)) * (q.x() / E.r(0));
    const double d12 = 1.0 - ux - (q.y() / E.r(1)) * (q.y() / E.r(1));
    const double d13 = 1.0 - ux - (q.z() / E.r(2)) * (q.z() / E.r(2));
    const double r3 = d12 > 0.0 ? std::abs(q.z()) / std::sqrt(d12) : 0.0;
    const double r2 = d13 > 0.0 ? std::abs(q.y()) / std::sqrt(d13) : 0.0;
    if (E.r(1) * r3 >= r2 * E.r(2))
      E.r(2) = std::max(std::min(r3, E.r(2)), kPointSeed);
    else
      E.r(1) = std::max(std::min(r2, E.r(1)), kPointSeed);
    drop(p);
    p = refilter();
  }
  return E;
}

// A point seed: the largest obstacle-free ball around it, at most default_radius.
Ellipsoid fitPointBall(const Vec3& a, const Vec3& b, const Points& obs, double default_radius) {
  Ellipsoid E;
  E.c = 0.5 * (a + b);
  double r2min = default_radius * default_radius;
  for (size_t i = 0; i < obs.size(); ++i) {
    const double dx = obs.x[i] - E.c.x(), dy = obs.y[i] - E.c.y(), dz = obs.z[i] - E.c.z();
    r2min = std::min(r2min, dx * dx + dy * dy + dz * dz);
  }
  E.r = Vec3::Constant(std::max(std::sqrt(r2min), kPointSeed));
  return E;
}

}  // namespace

std::string EllipsoidDecomposition::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> EllipsoidDecomposition::paramInfo() const { return describeParams(params_); }

std::string EllipsoidDecomposition::configure(const std::string& yaml) {
  return detail::configureFromYaml(yaml, &params_);
}

// decomposeSegment() over a row cache shared by the seeds of one path.
static Polytope decomposeInBox(const EllipsoidDecompositionParams& p, const Vec3& a,
                               const Vec3& b, const VoxelGrid& map, RowCache* cache,
                               Scratch* ws, int* obstacles, bool in_shells) {
  Box box;
  box.lo = a.cwiseMin(b) - Vec3(p.local_xy_half, p.local_xy_half, p.local_z_down);
  box.hi = a.cwiseMax(b) + Vec3(p.local_xy_half, p.local_xy_half, p.local_z_up);
  // Clamp to the map box shrunk by map_margin (but never cutting off the segment), so a
  // trajectory that a back-end lets leave the corridor by its tolerance stays in the map.
  const Box mb = map.box();
  const Vec3 m = Vec3::Constant(p.map_margin);
  box.lo = box.lo.cwiseMax((mb.lo + m).cwiseMin(a.cwiseMin(b)));
  box.hi = box.hi.cwiseMin((mb.hi - m).cwiseMax(a.cwiseMax(b)));
  const Vec3i lo = map.toIndex(box.lo).cwiseMax(Vec3i::Zero());
  const Vec3i hi = map.toIndex(box.hi).cwiseMin(map.dims() - Vec3i::Ones());
  LocalBox local(cache, map, lo, hi);
  const double res = local.res();
  const Vec3 c0 = local.firstCentre();
  constexpr double inf = std::numeric_limits<double>::infinity();
  // f(j, k, y, z) for every row of the box whose centre line has y in [ylo, yhi] and z in
  // [zlo, zhi] (widened by a voxel), except the rows that the planes provably reject: f returns
  // -inf where Planes::row() admitted the row, its excess where it rejected it (NaN where it
  // was not asked). Along a slice the exact excess is convex in y, so once it has been <= 0
  // (up to rounding) and then exceeds kStopExcess, it exceeds 0 at every later row of the
  // slice: the rest of the slice is skipped. The margin is far above the rounding of the
  // excess (< 1e-7 m for the extreme prepared coefficients of |n.x| = 1e-6), so the skipped
  // rows are exactly rows that row() would reject; on mazes a third to half of a box's rows
  // lie beyond the polytope's. With `probe` (the planes f asks, if any), the rows before a
  // slice's first admitted one are skipped the same way: from the previous slice's first
  // admitted row (first: the row of y = hint_y), if the probe admits it, downwards until the
  // excess exceeds kStopExcess. f still sees the rows in increasing j.
  // in_shells = false (the tests' reference) visits every row.
  constexpr double kStopExcess = 1e-3;  // [m]
  const bool skip_rows = in_shells;
  auto forRows = [&](auto&& f, double ylo = -kInf, double yhi = kInf, double zlo = -kInf,
                     double zhi = kInf, Planes* probe = nullptr, double hint_y = 0.0) {
    auto range = [&](double l, double h, double o, int il, int ih, int* a, int* b) {
      *a = static_cast<int>(std::clamp(std::floor((l - o) / res) - 1.0, double(il), ih + 1.0));
      *b = static_cast<int>(std::clamp(std::ceil((h - o) / res) + 1.0, il - 1.0, double(ih)));
    };
    int j0, j1, k0, k1;
    range(ylo, yhi, c0.y(), lo.y(), hi.y(), &j0, &j1);
    range(zlo, zhi, c0.z(), lo.z(), hi.z(), &k0, &k1);
    const bool probing = skip_rows && probe && probe->size() > 0;
    int hint = probing ? static_cast<int>(std::clamp(std::floor((hint_y - c0.y()) * (1.0 / res)),
                                                     double(j0), double(j1)))
                       : j0;
    for (int k = k0; k <= k1; ++k) {
      const double z = c0.z() + k * res;
      int start = j0;
      double xl, xh, e;
      if (probing && hint > j0 && probe->row(c0.y() + hint * res, z, &xl, &xh, &e)) {
        start = hint - 1;
        while (start >= j0 && (probe->row(c0.y() + start * res, z, &xl, &xh, &e) ||
                               !(e > kStopExcess)))
          --start;
        ++start;
      }
      bool admitted = false;
      for (int j = start; j <= j1; ++j) {
        e = f(j, k, c0.y() + j * res, z);
        if (e > kStopExcess) {
          if (admitted && skip_rows) break;
        } else if (e == -kInf) {
          if (!admitted) hint = j;
          admitted = true;
        }
      }
    }
  };
  Planes& planes = ws->planes;
  planes.clear();
  // Surface voxel centres of the rows' parts inside the quadric (p - c)^T Q (p - c) <= D
  // (enlarged against rounding; D = inf: whole rows) and admitted by every plane so far.
  // Qi: the diagonal of Q's inverse (the quadric's y and z extents are sqrt(D Qi)).
  auto gather = [&](const Eigen::Matrix3d& Q, const Vec3& Qi, const Vec3& c, double D,
                    Points* out) {
    out->clear();
    planes.prepare();
    const double Dq = D * (1.0 + 1e-6) + 1e-9;
    const double Qia = 1.0 / Q(0, 0);
    const double ey = std::sqrt(Dq * Qi.y()) * (1.0 + 1e-9), ez = std::sqrt(Dq * Qi.z()) * (1.0 + 1e-9);
    forRows(
        [&](int j, int k, double y, double z) {
          double xlo = -inf, xhi = inf;
          if (std::isfinite(D) && !quadricRow(Q, Qia, c, Dq, y, z, &xlo, &xhi))
            return std::numeric_limits<double>::quiet_NaN();
          double plo, phi, excess;
          if (!planes.row(y, z, &plo, &phi, &excess)) return excess;
          local.visit(j, k, local.span(std::max(xlo, plo), std::min(xhi, phi)), 1,
                      [&](double x, double yy, double zz) { out->push(x, yy, zz); });
          return -kInf;
        },
        c.y() - ey, c.y() + ey, c.z() - ez, c.z() + ez, &planes, c.y());
  };

  const double len = (b - a).norm();
  // Large boxes (long segments in open space, e.g. the real windows) are classified in one
  // streaming pass: there the ball already covers most of the box and the planes cut little,
  // and revisiting rows pass after pass cost twice the time of one sweep (measured).
  const int64_t box_voxels = static_cast<int64_t>(std::max(hi.x() - lo.x() + 1, 0)) *
                             std::max(hi.y() - lo.y() + 1, 0) * std::max(hi.z() - lo.z() + 1, 0);
  const bool one_pass = !in_shells || len < kPointSeed || box_voxels > kOnePassVoxels;
  Points& all = ws->all;  // one_pass: every surface voxel centre of the box, in z, y, x order
  all.clear();
  Ellipsoid E;
  if (one_pass) gather(Eigen::Matrix3d::Identity(), Vec3::Ones(), a, inf, &all);
  if (len < kPointSeed) {
    E = fitPointBall(a, b, all, 0.5 * box.size().minCoeff());
  } else {
    // The obstacles strictly inside the ball on [a, b] (else gathered in its rows only).
    Points &ball = ws->ball, &inside = ws->inside;
    ball.clear();
    inside.clear();
    const Vec3 c = 0.5 * (a + b);
    const double r2 = ballRadius2(len);
    if (!one_pass) gather(Eigen::Matrix3d::Identity(), Vec3::Ones(), c, r2, &ball);
    const Points& from = one_pass ? all : ball;
    inside.reserve(from.size() / 4);
    for (size_t i = 0; i < from.size(); ++i) {
      const double dx = from.x[i] - c.x(), dy = from.y[i] - c.y(), dz = from.z[i] - c.z();
      if (dx * dx + dy * dy + dz * dz < r2) inside.push(from.x[i], from.y[i], from.z[i]);
    }
    E = fitSegmentEllipsoid(a, b, inside, ws->fit_dist);
  }

  const double h = 0.5 * map.resolution();
  const Eigen::Matrix3d M = E.R * E.r.cwiseInverse().cwiseAbs2().asDiagonal() * E.R.transpose();
  // The rows of a very flat ellipsoid's quadric are ill-conditioned: then the shells are
  // skipped (one pass over what the planes admit, i.e. the whole box).
  const bool shells = in_shells && E.r.minCoeff() >= 1e-3 * E.r.maxCoeff();
  const Vec3 Mi = (E.R.array().square().matrix() * E.r.array().square().matrix());  // diag(M^-1)
  // Repeatedly the closest obstacle (ellipsoid distance, first in gathering order on ties) not
  // cut off yet adds a plane; each plane typically cuts off most of the rest, so this beats
  // sorting. The live points are compacted in place, order kept.
  // whole_voxels: the points are voxel centres to keep out with their whole cube (the
  // half-cube support along n), as voxel_margin does for every obstacle.
  auto addPlanes = [&](Points& pts, std::vector<double>& dist, bool whole_voxels) {
    size_t n = pts.size();
    double* __restrict px = pts.x.data();
    double* __restrict py = pts.y.data();
    double* __restrict pz = pts.z.data();
    double* __restrict pd = dist.data();
    size_t best = 0;
    for (size_t i = 1; i < n; ++i)
      if (pd[i] < pd[best]) best = i;
    while (n > 0) {
      const Vec3 o(px[best], py[best], pz[best]);
      Vec3 nrm = M * (o - E.c);
      const double nn = nrm.norm();
      double nx = 0.0, ny = 0.0, nz = 0.0, lim = inf;  // no plane: only o is consumed
      if (nn > 0.0) {
        nrm /= nn;
        // Half-cube support along n (voxel_margin), or a hair so the centre is strictly
        // outside; never cut the seed segment.
        const double support =
            p.voxel_margin || whole_voxels ? h * nrm.cwiseAbs().sum() : kCentreClearance;
        const double off = std::max(nrm.dot(o) - support, std::max(nrm.dot(a), nrm.dot(b)));
        nx = nrm.x();
        ny = nrm.y();
        nz = nrm.z();
        lim = off - kInsideEps + support;
        planes.normal.push_back(nrm);
        planes.offset.push_back(off);
        planes.support.push_back(support);
        planes.lim.push_back(lim);
      }
      // Keep the obstacles this plane does not cut off except o, and find the closest.
      size_t k = 0, next = 0;
      double best_d = inf;
      for (size_t i = 0; i < n; ++i) {
        const double x = px[i], y = py[i], z = pz[i], dd = pd[i];
        const bool keep = (nx * x + ny * y + nz * z < lim) & (i != best);
        px[k] = x;
        py[k] = y;
        pz[k] = z;
        pd[k] = dd;
        if (keep && dd < best_d) {
          best_d = dd;
          next = k;
        }
        k += keep;
      }
      n = k;
      best = next;
    }
  };
  // The greedy takes obstacles in increasing ellipsoid distance, so it can run shell by shell:
  // all obstacles with distance^2 <= 4 first, then the rest of the box, gathered only where
  // the planes so far admit it (the obstacles they cut off could never add a plane). This
  // gives the planes of one pass over the whole box (test
  // Corridor.ShellGatheringGivesTheSinglePassPlanes) from a fraction of its voxels.
  constexpr double kShells[] = {4.0, std::numeric_limits<double>::infinity()};
  Points& pts = ws->pts;
  std::vector<double>& dist = ws->dist;
  size_t examined = 0;
  double inner = -inf;
  for (double D : kShells) {
    if (!shells || one_pass) D = inf;
    if (one_pass)
      std::swap(pts, all);
    else
      gather(M, Mi, E.c, D, &pts);
    ellipsoidDist2(E, pts, &dist);
    // Exactly this shell's obstacles that no plane cuts off. Plane by plane over all points
    // (the loop vectorises): the points come from rows bounded by these planes, so nearly all
    // pass every plane and a per-point early exit saved little but mispredicted.
    const size_t np = pts.size();
    // The flags are doubles (1 keep, 0 not) selected by the compares: GCC 12 vectorises that
    // with SSE2 but not compares into integer flags.
    std::vector<double>& keep = ws->keep;
    if (keep.size() < np) keep.resize(np);
    {
      const double* __restrict px = pts.x.data();
      const double* __restrict py = pts.y.data();
      const double* __restrict pz = pts.z.data();
      const double* __restrict pd = dist.data();
      double* __restrict kp = keep.data();
      for (size_t i = 0; i < np; ++i) kp[i] = pd[i] > inner ? (pd[i] <= D ? 1.0 : 0.0) : 0.0;
      for (size_t pl = 0; pl < planes.size(); ++pl) {
        const double nx = planes.normal[pl].x(), ny = planes.normal[pl].y(),
                     nz = planes.normal[pl].z(), lim = planes.lim[pl];
        for (size_t i = 0; i < np; ++i)
          kp[i] = nx * px[i] + ny * py[i] + nz * pz[i] < lim ? kp[i] : 0.0;
      }
    }
    size_t k = 0;
    for (size_t i = 0; i < np; ++i) {
      pts.x[k] = pts.x[i];
      pts.y[k] = pts.y[i];
      pts.z[k] = pts.z[i];
      dist[k] = dist[i];
      k += keep[i] != 0.0;
    }
    pts.truncate(k);
    examined += k;
    addPlanes(pts, dist, false);
    if (!std::isfinite(D)) break;
    inner = D;
  }
  if (obstacles) *obstacles = static_cast<int>(examined);

  // Interior voxels (all six neighbours occupied) are kept out whole, not only their centres.
  // They are normally behind the surface planes, but a polytope can reach into one: through a
  // staircase edge between two surface voxels, or, since the surface planes only keep voxel
  // centres out, past a convex corner of the inflated obstacle (measured: 8 mm into a voxel two
  // diagonal steps from a raw voxel, rrt_star on an obstacle map). The check's collision grid
  // (clearanceGrid of the robot radius) marks such voxels, so a back-end trajectory inside the
  // corridor failed it. Every voxel the collision grid marks is interior in the inflated map
  // whenever inflation >= (1 + sqrt(3)) resolution (its neighbours' centres lie within
  // radius + (1 + sqrt(3)) resolution of a raw voxel centre), e.g. 0.3 m >= 0.27 m at the
  // paper's 0.1 m; keeping interior cubes out thus keeps the corridor (up to the seed clamp)
  // in the voxels the check calls free. Unlike voxel_margin on the surface voxels, which the
  // path grazes, interior cubes touch free voxels at most at edges and corners, so the
  // overlaps of consecutive polytopes stay thick (measured, 40 JPS / RRT* corridors on maze
  // and obstacle maps: 33 reached a collision voxel before, none after; mean overlap radius
  // 0.083 -> 0.080 m, minimum 0.020 -> 0.021 m; the cost is more faces, +24 % on obstacle maps
  // and +36 % on mazes in bench_corridor). Rows are bounded by the planes grown by the
  // half-cube support (every cube that meets the polytope), and rows whose classified part
  // has no interior voxel but covers that bound are skipped.
  Points& reached = ws->reached;
  reached.clear();
  Planes& grown = ws->grown;
  grown = planes;  // copy-assigned: reuses the buffers of the previous seed
  for (size_t pl = 0; pl < grown.size(); ++pl)
    grown.lim[pl] = grown.offset[pl] - kInsideEps + h * grown.normal[pl].cwiseAbs().sum();
  grown.prepare();
  forRows([&](int j, int k, double y, double z) {
    double xlo, xhi, excess;
    if (!grown.row(y, z, &xlo, &xhi, &excess)) return excess;
    const Span s = local.span(xlo, xhi);
    if (!local.mayHaveInterior(j, k, s)) return -kInf;
    local.visit(j, k, s, 2, [&](double x, double yy, double zz) {
      const Vec3 q(x, yy, zz);
      bool meets = true;
      for (size_t pl = 0; pl < grown.size() && meets; ++pl)
        meets = grown.normal[pl].dot(q) < grown.lim[pl];
      if (meets && box.contains(q, h)) reached.push(q.x(), q.y(), q.z());
    });
    return -kInf;
  }, -kInf, kInf, -kInf, kInf, &grown, E.c.y());
  ellipsoidDist2(E, reached, &dist);
  addPlanes(reached, dist, true);
  // The planes that cut the local box (some corner violates them), then the six box faces:
  // the faces of intersect(those planes, Polytope::fromBox(box)) as Polytope::addHalfspace
  // writes them, in one allocation.
  std::vector<size_t>& cut = ws->cut;
  cut.clear();
  for (size_t f = 0; f < planes.size(); ++f) {
    const double nn = planes.normal[f].norm();
    if (!(nn > 0.0) || !std::isfinite(nn)) continue;  // addHalfspace would drop it
    bool cuts = false;
    for (int c = 0; c < 8 && !cuts; ++c) {
      const Vec3 corner((c & 1) ? box.hi.x() : box.lo.x(), (c & 2) ? box.hi.y() : box.lo.y(),
                        (c & 4) ? box.hi.z() : box.lo.z());
      cuts = planes.normal[f].dot(corner) > planes.offset[f];
    }
    if (cuts) cut.push_back(f);
  }
  Polytope poly;
  const int nc = static_cast<int>(cut.size());
  poly.A.resize(nc + 6, 3);
  poly.b.resize(nc + 6);
  for (int r = 0; r < nc; ++r) {
    const Vec3& n = planes.normal[cut[r]];
    const double nn = n.norm();
    poly.A.row(r) = (n / nn).transpose();
    poly.b(r) = planes.offset[cut[r]] / nn;
  }
  for (int a = 0; a < 3; ++a) {
    poly.A.row(nc + 2 * a) = Vec3::Unit(a).transpose();
    poly.b(nc + 2 * a) = box.hi(a);
    poly.A.row(nc + 2 * a + 1) = -Vec3::Unit(a).transpose();
    poly.b(nc + 2 * a + 1) = -box.lo(a);
  }
  return poly;
}

Polytope EllipsoidDecomposition::decomposeSegment(const Vec3& a, const Vec3& b,
                                                  const VoxelGrid& map, int* obstacles,
                                                  bool in_shells) const {
  RowCache cache(map);
  Scratch ws;
  return decomposeInBox(params_, a, b, map, &cache, &ws, obstacles, in_shells);
}

Result<Corridor> EllipsoidDecomposition::generate(const Path& path, const VoxelGrid& map,
                                                  const StopCondition& stop) {
  using R = Result<Corridor>;
  Stopwatch watch;
  const std::string perr = params_.validate();
  if (!perr.empty()) return R::failure(Status::kInvalidInput, perr);
  if (path.empty()) return R::failure(Status::kInvalidInput, "corridor: empty path");
  std::vector<Vec3> pts;
  for (size_t i = 0; i < path.size(); ++i) {
    const Vec3& q = path.positions[i];
    // The message stream only on failure: constructing one per point (its locale set-up) was
    // 5 % of the corridor's instructions on SST's 600-point references.
    auto fail = [&](Status st, const char* what) {
      std::ostringstream os;
      os << "corridor: path point " << i << " " << q.transpose() << what;
      return R::failure(st, os.str());
    };
    if (!q.allFinite()) return R::failure(Status::kInvalidInput, "corridor: non-finite point");
    if (!map.inBounds(q)) return fail(Status::kOutOfBounds, " is outside the map");
    if (map.pointCollides(q)) return fail(Status::kInvalidInput, " is in collision");
    if (!pts.empty() && map.segmentCollides(pts.back(), q)) {
      std::ostringstream os;
      os << "corridor: path segment ending at point " << i << " collides with the map";
      return R::failure(Status::kInvalidInput, os.str());
    }
    if (pts.empty() || (q - pts.back()).norm() > kPointSeed) pts.push_back(q);
  }
  // Seeds come from the geometric polyline: a densely sampled (timed) reference would seed
  // many small polytopes. Dropping collinear points keeps the geometry and the arclength.
  {
    Path poly;
    poly.positions = pts;
    pts = removeCollinear(poly, kCollinearTol).positions;
  }
  // path_s[i]: arclength of seed vertex i along the path (collinear removal keeps it).
  std::vector<double> path_s(pts.size(), 0.0);
  for (size_t i = 1; i < pts.size(); ++i) path_s[i] = path_s[i - 1] + (pts[i] - pts[i - 1]).norm();
  Stopwatch seed_watch;
  if (params_.seed_tolerance > 0.0 && pts.size() > 2) {
    const std::vector<int> keep = simplifySeeds(pts, map, params_.seed_tolerance);
    std::vector<Vec3> kept_pts;
    std::vector<double> kept_s;
    for (int i : keep) kept_pts.push_back(pts[i]), kept_s.push_back(path_s[i]);
    pts = std::move(kept_pts);
    path_s = std::move(kept_s);
  }
  const double seed_time = seed_watch.seconds();
  const int nseg = static_cast<int>(pts.size()) - 1;
  std::vector<double> cum(pts.size(), 0.0);
  for (int i = 0; i < nseg; ++i) cum[i + 1] = cum[i] + (pts[i + 1] - pts[i]).norm();
  // Seed-polyline arclength -> path arclength (by the fraction along the chord).
  auto pathArclength = [&](double s) -> double {
    if (nseg <= 0) return path_s[0];
    const int i =
        std::clamp(static_cast<int>(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin()) - 1,
                   0, nseg - 1);
    const double L = cum[i + 1] - cum[i];
    const double t = L > 0.0 ? std::clamp((s - cum[i]) / L, 0.0, 1.0) : 0.0;
    return path_s[i] + t * (path_s[i + 1] - path_s[i]);
  };
  auto pointAt = [&](double s) -> Vec3 {
    if (nseg <= 0) return pts[0];
    const int i =
        std::clamp(static_cast<int>(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin()) - 1,
                   0, nseg - 1);
    const double L = cum[i + 1] - cum[i];
    const double t = L > 0.0 ? std::clamp((s - cum[i]) / L, 0.0, 1.0) : 0.0;
    return pts[i] + t * (pts[i + 1] - pts[i]);
  };

  std::map<std::string, double> stats;
  auto stopped = [&]() -> R {
    R r = stop.cancelled() ? R::failure(Status::kCancelled, "corridor cancelled")
                           : R::failure(Status::kTimeout, "corridor deadline reached");
    stats["time"] = watch.seconds();
    r.stats = stats;
    return r;
  };

  // How far the path stays inside P going forward from s (inside) / backward from s.
  auto reach = [&](const Polytope& P, double s, bool forward) {
    if (nseg <= 0) return s;
    int i =
        std::clamp(static_cast<int>(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin()) - 1,
                   0, nseg - 1);
    double cur = s;
    while (i >= 0 && i < nseg) {
      const double L = cum[i + 1] - cum[i];
      double t0, t1;
      if (!clipSegment(P, pts[i], pts[i + 1], &t0, &t1, kContainTol)) break;
      const double a = cum[i] + t0 * L, b = cum[i] + t1 * L;
      if (a > cur + kContainTol || b < cur - kContainTol) break;  // not connected to cur
      if (forward) {
        cur = std::max(cur, b);
        if (t1 < 1.0) break;
        ++i;
      } else {
        cur = std::min(cur, a);
        if (t0 > 0.0) break;
        --i;
      }
    }
    return cur;
  };
  const double cap = kRadiusCapFactor * params_.local_xy_half;
  // Greedy seeding: polytope k covers the path on [s_lo[k], s_hi[k]]. A seed's polytope, and
  // the last segment j it covers from its seed segment i on (every vertex up to j inside), are
  // computed once (the look-ahead below may ask for one twice).
  std::vector<Polytope> polys;
  std::vector<double> s_lo, s_hi;
  // overlap[k]: the Chebyshev radius of polys[k] and polys[k + 1] as the look-ahead or pruning
  // measured it at the switch point s_hi[k] (NaN: not measured). Both change only together
  // with the pair, so the final check reuses it (the same LP on the same input).
  std::vector<double> overlap;
  constexpr double kUnmeasured = std::numeric_limits<double>::quiet_NaN();
  int total_obstacles = 0, seeds_grown = 0, seeds_skipped = 0;
  RowCache cache(map);
  Scratch ws;
  struct Grown {
    Polytope P;
    int j = 0;
  };
  std::map<int, Grown> grown;
  auto grow = [&](int i) -> Grown& {
    auto it = grown.find(i);
    if (it != grown.end()) return it->second;
    int no = 0;
    Grown g;
    g.P = decomposeInBox(params_, pts[i], pts[i + 1], map, &cache, &ws, &no, true);
    total_obstacles += no;
    ++seeds_grown;
    g.j = i + 1;
    while (g.j < nseg && g.P.contains(pts[g.j + 1], kContainTol)) ++g.j;
    return grown.emplace(i, std::move(g)).first->second;
  };
  if (nseg == 0) {
    int no = 0;
    polys.push_back(decomposeInBox(params_, pts[0], pts[0], map, &cache, &ws, &no, true));
    total_obstacles += no;
    ++seeds_grown;
    s_lo.push_back(0.0);
    s_hi.push_back(0.0);
    overlap.push_back(kUnmeasured);
  }
  for (int i = 0; i < nseg;) {
    if (stop.shouldStop()) return stopped();
    // Look-ahead (with prune): segment i leaves the previous polytope. If that polytope and
    // the next segment's together cover segment i and overlap, segment i's own polytope would
    // likely be pruned later, so it is not grown. On mazes nearly every segment (a turn)
    // seeded a polytope and ~30 % of them were pruned. Tried only where segment i is shorter
    // than the next (a corner piece between two legs: 30 of 33 successful look-aheads on the
    // maze and obstacle benches), since a failed look-ahead grows the next polytope early,
    // wasted if segment i's polytope reaches past it, and a segment grown ahead is used as it
    // is (skipping it would save nothing; prune decides).
    if (look_ahead_ && params_.prune && !polys.empty() && i + 1 < nseg && !grown.count(i) &&
        cum[i + 1] - cum[i] < cum[i + 2] - cum[i + 1]) {
      Grown& next = grow(i + 1);
      const double r = reach(polys.back(), s_hi.back(), true);
      const double l = reach(next.P, cum[i + 1], false);
      if (l <= r) {
        const double lo = std::max(l, s_lo.back()), hi = std::min(r, cum[next.j]);
        const double split = 0.5 * (lo + hi);
        const ChebyshevBall ball =
            chebyshevCenter(intersect(polys.back(), next.P), cap, pointAt(split));
        if (ball.ok && ball.radius >= params_.min_overlap_radius) {
          ++seeds_skipped;
          s_hi.back() = split;
          overlap.back() = ball.radius;
          polys.push_back(std::move(next.P));
          s_lo.push_back(split);
          s_hi.push_back(cum[next.j]);
          overlap.push_back(kUnmeasured);
          const int j = next.j;
          grown.erase(i + 1);
          i = j;
          continue;
        }
      }
    }
    Grown& g = grow(i);
    polys.push_back(std::move(g.P));
    s_lo.push_back(cum[i]);
    s_hi.push_back(cum[g.j]);
    overlap.push_back(kUnmeasured);
    const int j = g.j;
    grown.erase(i);
    i = j;
  }
  const int unpruned = static_cast<int>(polys.size()) + seeds_skipped;

  if (params_.prune) {
    for (size_t k = 1; k + 1 < polys.size();) {
      if (stop.shouldStop()) return stopped();
      const double r = reach(polys[k - 1], s_hi[k - 1], true);
      const double l = reach(polys[k + 1], s_lo[k + 1], false);
      bool removed = false;
      if (l <= r) {
        // The new switch point: covered by both, inside both assigned ranges.
        const double lo = std::max(l, s_lo[k - 1]), hi = std::min(r, s_hi[k + 1]);
        const double split = 0.5 * (lo + hi);
        const ChebyshevBall ball =
            chebyshevCenter(intersect(polys[k - 1], polys[k + 1]), cap, pointAt(split));
        if (ball.ok && ball.radius >= params_.min_overlap_radius) {
          s_hi[k - 1] = split;
          s_lo[k + 1] = split;
          overlap[k - 1] = ball.radius;
          polys.erase(polys.begin() + k);
          s_lo.erase(s_lo.begin() + k);
          s_hi.erase(s_hi.begin() + k);
          overlap.erase(overlap.begin() + k);
          removed = true;
        }
      }
      if (!removed) ++k;
    }
  }

  double min_overlap = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < polys.size(); ++k) {
    if (!std::isnan(overlap[k])) {
      min_overlap = std::min(min_overlap, overlap[k]);
      continue;
    }
    const ChebyshevBall ball =
        chebyshevCenter(intersect(polys[k], polys[k + 1]), cap, pointAt(s_hi[k]));
    min_overlap = std::min(min_overlap, ball.ok ? ball.radius : -1.0);
  }
  int faces = 0;
  for (const Polytope& P : polys) faces += P.numFaces();
  stats["seeds"] = static_cast<double>(pts.size());
  stats["seed_time"] = seed_time;
  stats["polytopes"] = static_cast<double>(polys.size());
  stats["polytopes_unpruned"] = unpruned;
  stats["seeds_grown"] = seeds_grown;
  stats["faces"] = faces;
  stats["obstacles"] = total_obstacles;
  stats["min_overlap_radius"] = std::isfinite(min_overlap) ? min_overlap : 0.0;
  if (polys.size() > 1 && min_overlap < params_.min_overlap_radius) {
    std::ostringstream os;
    os << "corridor: consecutive polytopes overlap only by an inscribed radius of " << min_overlap
       << " m (< " << params_.min_overlap_radius << ")";
    R r = R::failure(Status::kInfeasible, os.str());
    stats["time"] = watch.seconds();
    r.stats = stats;
    return r;
  }

  Corridor corridor;
  corridor.polytopes = std::move(polys);
  if (path.timed()) {
    // Time at arclength s along the (original) timed path; the earliest time on a rest.
    std::vector<double> ocum(path.size(), 0.0);
    for (size_t i = 1; i < path.size(); ++i)
      ocum[i] = ocum[i - 1] + (path.positions[i] - path.positions[i - 1]).norm();
    auto timeAt = [&](double s) {
      const size_t i = std::lower_bound(ocum.begin(), ocum.end(), s) - ocum.begin();
      if (i == 0) return path.times.front();
      if (i >= ocum.size()) return path.times.back();
      const double L = ocum[i] - ocum[i - 1];
      const double t = L > 0.0 ? (s - ocum[i - 1]) / L : 1.0;
      return path.times[i - 1] + t * (path.times[i] - path.times[i - 1]);
    };
    const size_t n = corridor.polytopes.size();
    for (size_t k = 0; k < n; ++k) {
      const double t0 = k == 0 ? path.times.front() : timeAt(pathArclength(s_lo[k]));
      const double t1 = k + 1 == n ? path.times.back() : timeAt(pathArclength(s_hi[k]));
      corridor.time_windows.emplace_back(t0, t1);
    }
  }
  stats["time"] = watch.seconds();
  return R::success(std::move(corridor), std::move(stats));
}

QP_REGISTER(corridorRegistry(), "ellipsoid", EllipsoidDecomposition);

}  // namespace quadplan
