#include "quadplan/corridor/ellipsoid_decomposition.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <type_traits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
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

struct Ellipsoid {
  Vec3 c = Vec3::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // columns: axes
  Vec3 r = Vec3::Ones();                            // semi-axes
  Vec3 local(const Vec3& p) const { return R.transpose() * (p - c); }
  double dist2(const Vec3& p) const { return local(p).cwiseQuotient(r).squaredNorm(); }
};

// Obstacle points in structure-of-arrays form: the per-point loops below (ball test,
// ellipsoid distance, plane filtering) then run over contiguous doubles and vectorise.
struct Points {
  std::vector<double> x, y, z;
  size_t size() const { return x.size(); }
  void clear() {
    x.clear();
    y.clear();
    z.clear();
  }
  void reserve(size_t n) {
    x.reserve(n);
    y.reserve(n);
    z.reserve(n);
  }
  void push(double px, double py, double pz) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
  }
  Vec3 at(size_t i) const { return Vec3(x[i], y[i], z[i]); }
};

// n voxels of a row: flags as in classifyOccupied; bit 0 of the result = some surface voxel,
// bit 1 = some interior voxel. c points at the row (c[-1], c[n] readable), a, b, d, e at its
// four y/z neighbour rows. With a compile-time n (std::integral_constant) and restrict the
// loop is one vector without alias checks.
template <typename Len>
inline uint8_t classifyRun(const uint8_t* __restrict c, const uint8_t* __restrict a,
                           const uint8_t* __restrict b, const uint8_t* __restrict d,
                           const uint8_t* __restrict e, uint8_t* __restrict out, Len n) {
  uint8_t any_surface = 0, any_interior = 0;
  for (int t = 0; t < static_cast<int>(n); ++t) {
    const uint8_t o = c[t] != 0;
    const uint8_t all = (c[t - 1] != 0) & (c[t + 1] != 0) & (a[t] != 0) & (b[t] != 0) &
                        (d[t] != 0) & (e[t] != 0);
    out[t] = static_cast<uint8_t>(o * (1 + all));
    any_surface |= o & (all ^ 1);
    any_interior |= o & all;
  }
  return static_cast<uint8_t>(any_surface | (any_interior << 1));
}

// Occupied voxels of `map` in the index range [lo, hi], classified in one pass: flag 1 =
// surface (some in-map 6-neighbour free), 2 = interior, 0 = free; flags are stored x-fastest
// for the range; (*interior_rows)[row] says whether that row of the range has an interior
// voxel. Surface centres are appended to *surface in z, y, x order. The inner loop
// has no branches so the compiler vectorises it (the scan of a long segment's box visits
// ~10^5 voxels; the per-voxel branches of a naive scan dominated the corridor's time).
void classifyOccupied(const VoxelGrid& map, const Vec3i& lo, const Vec3i& hi, Points* surface,
                      std::vector<uint8_t>* flags, std::vector<uint8_t>* interior_rows) {
  surface->clear();
  const Vec3i& dims = map.dims();
  const int nx = hi.x() - lo.x() + 1, ny = hi.y() - lo.y() + 1, nz = hi.z() - lo.z() + 1;
  flags->assign(static_cast<size_t>(std::max(nx, 0)) * std::max(ny, 0) * std::max(nz, 0), 0);
  interior_rows->assign(static_cast<size_t>(std::max(ny, 0)) * std::max(nz, 0), 0);
  if (nx <= 0 || ny <= 0 || nz <= 0) return;
  // Surface voxels are a few per cent of the box: one reservation instead of regrowth.
  surface->reserve(flags->size() / 16 + 64);
  const uint8_t* occ = map.data().data();
  const int64_t sy = dims.x(), sz = static_cast<int64_t>(dims.x()) * dims.y();
  // Neighbours outside the map count as occupied (only an in-map free neighbour makes a
  // surface voxel): rows beyond the map read this row of ones.
  const std::vector<uint8_t> ones(dims.x() + 2, 1);
  // This row's x-range [lo.x - 1, hi.x + 1] (ones beyond the map): only the box's part of
  // the row is copied, not the whole map row.
  std::vector<uint8_t> cur(nx + 2);
  const int copy_lo = std::max(lo.x() - 1, 0), copy_hi = std::min(hi.x() + 1, dims.x() - 1);
  const double res = map.resolution();
  const Vec3 c0 = map.origin() + Vec3::Constant(0.5 * res);
  uint8_t* f = flags->data();
  uint8_t* has_interior = interior_rows->data();
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j, f += nx, ++has_interior) {
      const int64_t row = k * sz + j * sy;
      // A row without an occupied voxel in the range has only free flags (already 0).
      {
        const uint8_t* __restrict r = occ + row + lo.x();
        uint8_t any = 0;
        for (int t = 0; t < nx; ++t) any |= r[t];
        if (!any) continue;
      }
      const uint8_t* ym = j > 0 ? occ + row - sy : ones.data();
      const uint8_t* yp = j + 1 < dims.y() ? occ + row + sy : ones.data();
      const uint8_t* zm = k > 0 ? occ + row - sz : ones.data();
      const uint8_t* zp = k + 1 < dims.z() ? occ + row + sz : ones.data();
      // cur[t + 1] is voxel lo.x + t of this row, with a one on either side at the map edge.
      cur.front() = 1;
      cur.back() = 1;
      std::copy(occ + row + copy_lo, occ + row + copy_hi + 1, cur.begin() + (copy_lo - lo.x() + 1));
      // Local restrict pointers and bounds: uint8_t stores alias everything otherwise and
      // the loop would reload its bounds and not vectorise.
      const uint8_t* __restrict c = cur.data() + 1;
      const uint8_t* __restrict a = ym + lo.x();
      const uint8_t* __restrict b = yp + lo.x();
      const uint8_t* __restrict d = zm + lo.x();
      const uint8_t* __restrict e = zp + lo.x();
      uint8_t* __restrict out = f;
      uint8_t any_surface = 0, any_interior = 0;
      // Blocks of 16 voxels (one vector each); the last block is moved back to end at nx
      // and recomputes a few voxels (same values) instead of a scalar tail, which for box
      // rows of ~90 voxels cost as much as the vector part.
      if (nx >= 16) {
        for (int t0 = 0; t0 < nx; t0 += 16) {
          const int s0 = std::min(t0, nx - 16);
          const uint8_t any = classifyRun(c + s0, a + s0, b + s0, d + s0, e + s0, out + s0,
                                          std::integral_constant<int, 16>());
          any_surface |= any & 1;
          any_interior |= any >> 1;
        }
      } else {
        const uint8_t any = classifyRun(c, a, b, d, e, out, nx);
        any_surface |= any & 1;
        any_interior |= any >> 1;
      }
      *has_interior = any_interior;
      if (!any_surface) continue;
      const double y = c0.y() + j * res, z = c0.z() + k * res;
      // Surface flags are the bytes with bit 0 set (flags are 0, 1, 2): 8 at a time.
      int t = 0;
      for (; t + 8 <= nx; t += 8) {
        uint64_t w;
        std::memcpy(&w, f + t, 8);
        w &= 0x0101010101010101ULL;
        while (w) {
          const int i = t + __builtin_ctzll(w) / 8;
          surface->push(c0.x() + (lo.x() + i) * res, y, z);
          w &= w - 1;
        }
      }
      for (; t < nx; ++t)
        if (f[t] == 1) surface->push(c0.x() + (lo.x() + t) * res, y, z);
    }
}

// Squared ellipsoid distances of all points, d[i] = |R^T (p_i - c) ./ r|^2 (the same
// operations as Ellipsoid::dist2, so ties break the same way), written per coordinate so the
// loop vectorises.
void ellipsoidDist2(const Ellipsoid& E, const Points& P, std::vector<double>* d) {
  const size_t n = P.size();
  d->resize(n);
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

// Liu et al.'s ellipsoid: the ball on [a, b], shrunk until no obstacle is strictly inside.
Ellipsoid fitEllipsoid(const Vec3& a, const Vec3& b, const Points& obs, double default_radius) {
  Ellipsoid E;
  E.c = 0.5 * (a + b);
  const double len = (b - a).norm();
  const size_t n = obs.size();
  if (len < kPointSeed) {
    double r2min = default_radius * default_radius;
    for (size_t i = 0; i < n; ++i) {
      const double dx = obs.x[i] - E.c.x(), dy = obs.y[i] - E.c.y(), dz = obs.z[i] - E.c.z();
      r2min = std::min(r2min, dx * dx + dy * dy + dz * dz);
    }
    E.r = Vec3::Constant(std::max(std::sqrt(r2min), kPointSeed));
    return E;
  }
  const Vec3 e1 = (b - a) / len;
  Vec3 e2 = e1.unitOrthogonal();
  E.R.col(0) = e1;
  E.R.col(1) = e2;
  E.R.col(2) = e1.cross(e2);
  E.r = Vec3::Constant(0.5 * len);
  // Obstacles strictly inside the starting ball (a plain distance test), copied out: the
  // shrinking loop only ever looks at these (E only shrinks: no obstacle re-enters).
  Points inside;
  {
    const double r2 = 0.25 * len * len * (1.0 - kInsideEps);
    for (size_t i = 0; i < n; ++i) {
      const double dx = obs.x[i] - E.c.x(), dy = obs.y[i] - E.c.y(), dz = obs.z[i] - E.c.z();
      if (dx * dx + dy * dy + dz * dz < r2) inside.push(obs.x[i], obs.y[i], obs.z[i]);
    }
  }
  std::vector<double> d;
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
    inside.x.resize(k);
    inside.y.resize(k);
    inside.z.resize(k);
    return nearest;
  };
  // The obstacle that defined the last shrink lies on the boundary; rounding may leave it a
  // hair inside, so it is dropped explicitly.
  auto drop = [&](int i) {
    inside.x.erase(inside.x.begin() + i);
    inside.y.erase(inside.y.begin() + i);
    inside.z.erase(inside.z.begin() + i);
  };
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

}  // namespace

std::string EllipsoidDecomposition::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> EllipsoidDecomposition::paramInfo() const { return describeParams(params_); }

std::string EllipsoidDecomposition::configure(const std::string& yaml) {
  return detail::configureFromYaml(yaml, &params_);
}

Polytope EllipsoidDecomposition::decomposeSegment(const Vec3& a, const Vec3& b,
                                                  const VoxelGrid& map, int* obstacles) const {
  const EllipsoidDecompositionParams& p = params_;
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
  Points obs;
  std::vector<uint8_t> flags, interior_rows;
  classifyOccupied(map, lo, hi, &obs, &flags, &interior_rows);
  if (obstacles) *obstacles = static_cast<int>(obs.size());
  const Ellipsoid E = fitEllipsoid(a, b, obs, 0.5 * box.size().minCoeff());

  const double h = 0.5 * map.resolution();
  const Eigen::Matrix3d M = E.R * E.r.cwiseInverse().cwiseAbs2().asDiagonal() * E.R.transpose();
  std::vector<Vec3> normals;
  std::vector<double> offsets, supports;
  // Repeatedly the closest obstacle (ellipsoid distance) not cut off yet adds a plane; each
  // plane typically cuts off most of the rest, so this beats sorting. The live points are
  // compacted in place (points consumed, order kept otherwise).
  std::vector<double> dist;
  auto addPlanes = [&](Points& pts) {
    ellipsoidDist2(E, pts, &dist);
    size_t n = pts.size();
    double* __restrict px = pts.x.data();
    double* __restrict py = pts.y.data();
    double* __restrict pz = pts.z.data();
    double* __restrict pd = dist.data();
    auto argmin = [&]() {
      size_t best = 0;
      for (size_t i = 1; i < n; ++i)
        if (pd[i] < pd[best]) best = i;
      return best;
    };
    size_t best = argmin();
    while (n > 0) {
      const Vec3 o(px[best], py[best], pz[best]);
      --n;
      px[best] = px[n];
      py[best] = py[n];
      pz[best] = pz[n];
      pd[best] = pd[n];
      Vec3 nrm = M * (o - E.c);
      const double nn = nrm.norm();
      if (!(nn > 0.0)) {
        if (n > 0) best = argmin();
        continue;
      }
      nrm /= nn;
      // Half-cube support along n (voxel_margin), or a hair so the centre is strictly
      // outside; never cut the seed segment.
      const double support = p.voxel_margin ? h * nrm.cwiseAbs().sum() : kCentreClearance;
      const double off = std::max(nrm.dot(o) - support, std::max(nrm.dot(a), nrm.dot(b)));
      normals.push_back(nrm);
      offsets.push_back(off);
      supports.push_back(support);
      // Keep the obstacles this plane does not cut off (order kept) and find the closest.
      const double nx = nrm.x(), ny = nrm.y(), nz = nrm.z(), lim = off - kInsideEps + support;
      size_t k = 0;
      best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < n; ++i) {
        const double x = px[i], y = py[i], z = pz[i], dd = pd[i];
        const bool keep = nx * x + ny * y + nz * z < lim;
        px[k] = x;
        py[k] = y;
        pz[k] = z;
        pd[k] = dd;
        if (keep && dd < best_d) {
          best_d = dd;
          best = k;
        }
        k += keep;
      }
      n = k;
    }
  };
  addPlanes(obs);
  // Interior voxels are normally behind the surface planes, but a sliver polytope can reach
  // one through a staircase edge between two surface voxels: cut those off as well.
  // Only the x-interval of each row that every plane admits is tested (widened by a voxel
  // against rounding; the exact test follows), so walls behind the planes cost one interval
  // per row; rows without an interior voxel (most of the box) are skipped outright.
  Points reached;
  {
    const int nx = hi.x() - lo.x() + 1;
    const double res = map.resolution();
    const Vec3 c0 = map.origin() + Vec3::Constant(0.5 * res);
    const uint8_t* f = flags.data();
    const uint8_t* has_interior = interior_rows.data();
    for (int k = lo.z(); k <= hi.z(); ++k)
      for (int j = lo.y(); j <= hi.y(); ++j, f += nx, ++has_interior) {
        if (!*has_interior) continue;  // most rows: free space or surface only
        const double y = c0.y() + j * res, z = c0.z() + k * res;
        double xlo = -std::numeric_limits<double>::infinity(), xhi = -xlo;
        for (size_t pl = 0; pl < normals.size() && xlo <= xhi; ++pl) {
          const Vec3& n = normals[pl];
          const double r = offsets[pl] - kInsideEps + supports[pl] - n.y() * y - n.z() * z;
          if (n.x() > 0.0)
            xhi = std::min(xhi, r / n.x());
          else if (n.x() < 0.0)
            xlo = std::max(xlo, r / n.x());
          else if (!(r > 0.0))
            xhi = -std::numeric_limits<double>::infinity();
        }
        if (!(xlo <= xhi)) continue;
        // Clamped in double before the cast: a near-zero n.x() gives bounds far outside int.
        const double ilo = std::clamp(std::floor((xlo - c0.x()) / res) - 1.0, double(lo.x()),
                                      double(hi.x()) + 1.0);
        const double ihi = std::clamp(std::ceil((xhi - c0.x()) / res) + 1.0,
                                      double(lo.x()) - 1.0, double(hi.x()));
        for (int i = static_cast<int>(ilo); i <= static_cast<int>(ihi); ++i) {
          if (f[i - lo.x()] != 2) continue;
          const Vec3 q(c0.x() + i * res, y, z);
          bool inside = true;
          for (size_t pl = 0; pl < normals.size() && inside; ++pl)
            inside = normals[pl].dot(q) - supports[pl] < offsets[pl] - kInsideEps;
          if (inside && box.contains(q)) reached.push(q.x(), q.y(), q.z());
        }
      }
  }
  addPlanes(reached);
  Polytope poly;
  for (size_t f = 0; f < normals.size(); ++f) {
    // Drop planes that do not cut the local box (every corner satisfies them).
    bool cuts = false;
    for (int c = 0; c < 8 && !cuts; ++c) {
      const Vec3 corner((c & 1) ? box.hi.x() : box.lo.x(), (c & 2) ? box.hi.y() : box.lo.y(),
                        (c & 4) ? box.hi.z() : box.lo.z());
      cuts = normals[f].dot(corner) > offsets[f];
    }
    if (cuts) poly.addHalfspace(normals[f], offsets[f]);
  }
  const Polytope bp = Polytope::fromBox(box);
  return intersect(poly, bp);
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
    std::ostringstream os;
    if (!q.allFinite()) return R::failure(Status::kInvalidInput, "corridor: non-finite point");
    if (!map.inBounds(q)) {
      os << "corridor: path point " << i << " " << q.transpose() << " is outside the map";
      return R::failure(Status::kOutOfBounds, os.str());
    }
    if (map.pointCollides(q)) {
      os << "corridor: path point " << i << " " << q.transpose() << " is in collision";
      return R::failure(Status::kInvalidInput, os.str());
    }
    if (!pts.empty() && map.segmentCollides(pts.back(), q)) {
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
  const int nseg = static_cast<int>(pts.size()) - 1;
  std::vector<double> cum(pts.size(), 0.0);
  for (int i = 0; i < nseg; ++i) cum[i + 1] = cum[i] + (pts[i + 1] - pts[i]).norm();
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

  // Greedy seeding: polytope k covers the path on [s_lo[k], s_hi[k]].
  std::vector<Polytope> polys;
  std::vector<double> s_lo, s_hi;
  int total_obstacles = 0;
  if (nseg == 0) {
    int no = 0;
    polys.push_back(decomposeSegment(pts[0], pts[0], map, &no));
    total_obstacles += no;
    s_lo.push_back(0.0);
    s_hi.push_back(0.0);
  }
  for (int i = 0; i < nseg;) {
    if (stop.shouldStop()) return stopped();
    int no = 0;
    Polytope P = decomposeSegment(pts[i], pts[i + 1], map, &no);
    total_obstacles += no;
    int j = i + 1;
    while (j < nseg && P.contains(pts[j + 1], kContainTol)) ++j;
    polys.push_back(std::move(P));
    s_lo.push_back(cum[i]);
    s_hi.push_back(cum[j]);
    i = j;
  }
  const int unpruned = static_cast<int>(polys.size());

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
          polys.erase(polys.begin() + k);
          s_lo.erase(s_lo.begin() + k);
          s_hi.erase(s_hi.begin() + k);
          removed = true;
        }
      }
      if (!removed) ++k;
    }
  }

  double min_overlap = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < polys.size(); ++k) {
    const ChebyshevBall ball =
        chebyshevCenter(intersect(polys[k], polys[k + 1]), cap, pointAt(s_hi[k]));
    min_overlap = std::min(min_overlap, ball.ok ? ball.radius : -1.0);
  }
  int faces = 0;
  for (const Polytope& P : polys) faces += P.numFaces();
  stats["polytopes"] = static_cast<double>(polys.size());
  stats["polytopes_unpruned"] = unpruned;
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
      const double t0 = k == 0 ? path.times.front() : timeAt(s_lo[k]);
      const double t1 = k + 1 == n ? path.times.back() : timeAt(s_hi[k]);
      corridor.time_windows.emplace_back(t0, t1);
    }
  }
  stats["time"] = watch.seconds();
  return R::success(std::move(corridor), std::move(stats));
}

QP_REGISTER(corridorRegistry(), "ellipsoid", EllipsoidDecomposition);

}  // namespace quadplan
