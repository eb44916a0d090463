#include "quadplan/map/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace quadplan {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
// Dimension along one axis: size/res rounded when it is within 1e-6 voxels of an integer
// (20 m / 0.1 m must give 200, not 201), else rounded up so the box is covered.
int axisDim(double size, double res) {
  const double n = size / res;
  const double r = std::round(n);
  return static_cast<int>(std::abs(n - r) < 1e-6 ? r : std::ceil(n));
}
}  // namespace

std::string GridSpec::validate() const {
  std::ostringstream os;
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    os << "resolution must be positive and finite (got " << resolution << ")";
    return os.str();
  }
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(origin(a))) return "origin must be finite";
    if (!std::isfinite(size(a)) || size(a) <= 0.0) {
      os << "box size must be positive and finite (got " << size.transpose() << ")";
      return os.str();
    }
  }
  const double voxels = std::ceil(size.x() / resolution) * std::ceil(size.y() / resolution) *
                        std::ceil(size.z() / resolution);
  if (voxels > static_cast<double>(max_voxels)) {
    os << "box too large for memory: " << voxels << " voxels exceeds the limit of " << max_voxels
       << " (increase resolution or shrink the box)";
    return os.str();
  }
  return "";
}

GridSpec GridSpec::wholeVoxels() const {
  GridSpec s = *this;
  for (int a = 0; a < 3; ++a) {
    const double n = size(a) / resolution;
    if (std::abs(n - std::round(n)) >= 1e-6) s.size(a) = axisDim(size(a), resolution) * resolution;
  }
  return s;
}

Result<VoxelGrid> VoxelGrid::create(const GridSpec& spec) {
  const std::string err = spec.validate();
  if (!err.empty()) return Result<VoxelGrid>::failure(Status::kInvalidInput, err);
  VoxelGrid g;
  g.spec_ = spec.wholeVoxels();  // the box the voxels cover (partial voxels rounded up)
  g.dims_ = Vec3i(axisDim(spec.size.x(), spec.resolution), axisDim(spec.size.y(), spec.resolution),
                  axisDim(spec.size.z(), spec.resolution));
  g.occ_.assign(static_cast<size_t>(g.dims_.x()) * g.dims_.y() * g.dims_.z(), 0);
  return Result<VoxelGrid>::success(std::move(g));
}

Vec3i VoxelGrid::toIndex(const Vec3& p) const {
  const Vec3 q = (p - spec_.origin) / spec_.resolution;
  return Vec3i(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
               static_cast<int>(std::floor(q.z())));
}

Vec3 VoxelGrid::center(const Vec3i& ijk) const {
  return spec_.origin + (ijk.cast<double>() + Vec3::Constant(0.5)) * spec_.resolution;
}

bool VoxelGrid::inBounds(const Vec3& p) const {
  if (!p.allFinite()) return false;
  const Vec3 q = (p - spec_.origin) / spec_.resolution;
  return q.x() >= 0 && q.y() >= 0 && q.z() >= 0 && q.x() < dims_.x() && q.y() < dims_.y() &&
         q.z() < dims_.z();
}

Vec3i VoxelGrid::unlinear(int64_t idx) const {
  const int64_t nx = dims_.x(), ny = dims_.y();
  return Vec3i(static_cast<int>(idx % nx), static_cast<int>((idx / nx) % ny),
               static_cast<int>(idx / (nx * ny)));
}

int64_t VoxelGrid::countOccupied() const {
  return std::count_if(occ_.begin(), occ_.end(), [](uint8_t v) { return v != 0; });
}

InsertStats VoxelGrid::insertPoints(const std::vector<Vec3>& points) {
  InsertStats s;
  // toIndex() and inBounds() spelled out: the exported member calls are not inlined in a
  // shared library, and this loop runs over every point of a cloud. floor(q) is in [0, n) iff
  // q is (n an integer), so the bounds test runs before the integer conversion.
  const double nx = dims_.x(), ny = dims_.y(), nz = dims_.z();
  for (const Vec3& p : points) {
    if (!p.allFinite()) {
      ++s.non_finite;
      continue;
    }
    const Vec3 q = (p - spec_.origin) / spec_.resolution;
    if (!(q.x() >= 0 && q.y() >= 0 && q.z() >= 0 && q.x() < nx && q.y() < ny && q.z() < nz)) {
      ++s.outside;
      continue;
    }
    const int64_t i = static_cast<int64_t>(q.x()), j = static_cast<int64_t>(q.y()),
                  k = static_cast<int64_t>(q.z());  // truncation = floor for q >= 0
    occ_[static_cast<size_t>((k * dims_.y() + j) * dims_.x() + i)] = 1;
    ++s.inserted;
  }
  return s;
}

void distanceTransform1d(const float* f, int n, float* out, int* v, float* z) {
  // Lower envelope of parabolas rooted at the finite sites.
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == kInf) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    float s;
    while (true) {  // z[0] = -inf ends the loop at k = 0 at the latest
      const int p = v[k];
      s = ((f[q] + static_cast<float>(q) * q) - (f[p] + static_cast<float>(p) * p)) /
          (2.0f * static_cast<float>(q - p));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  if (k < 0) {
    std::fill(out, out + n, kInf);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < static_cast<float>(q)) ++j;
    const float d = static_cast<float>(q - v[j]);
    out[q] = d * d + f[v[j]];
  }
}

std::vector<float> VoxelGrid::distanceField() const {
  std::vector<float> d = squaredDistanceField();
  const float res = static_cast<float>(spec_.resolution);
  for (float& x : d) x = (x == kInf) ? kInf : std::sqrt(x) * res;
  return d;
}

std::vector<float> VoxelGrid::squaredDistanceField() const {
  const int nx = dims_.x(), ny = dims_.y(), nz = dims_.z();
  std::vector<float> d(occ_.size());
  for (size_t i = 0; i < occ_.size(); ++i) d[i] = occ_[i] ? 0.0f : kInf;
  const int nmax = std::max(nx, std::max(ny, nz));
  std::vector<float> f(nmax), out(nmax), z(nmax + 1);
  std::vector<int> v(nmax);
  // x: on binary input the 1-D transform is the squared distance to the nearest occupied
  // voxel in the row, found by a forward and a backward sweep (much cheaper than the
  // parabola envelope used for the next two axes).
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      float* row = &d[linear(Vec3i(0, j, k))];
      int last = -1;
      for (int i = 0; i < nx; ++i) {
        if (row[i] == 0.0f) last = i;
        out[i] = last < 0 ? kInf : static_cast<float>(i - last);
      }
      last = -1;
      for (int i = nx - 1; i >= 0; --i) {
        if (row[i] == 0.0f) last = i;
        const float b = last < 0 ? kInf : static_cast<float>(last - i);
        const float m = std::min(out[i], b);
        row[i] = m == kInf ? kInf : m * m;
      }
    }
  // y.
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) {
      const int64_t base = linear(Vec3i(i, 0, k));
      for (int j = 0; j < ny; ++j) f[j] = d[base + static_cast<int64_t>(j) * nx];
      distanceTransform1d(f.data(), ny, out.data(), v.data(), z.data());
      for (int j = 0; j < ny; ++j) d[base + static_cast<int64_t>(j) * nx] = out[j];
    }
  // z: columns are strided by a whole plane, so gather one x-row slab per j into a small
  // transposed buffer (rows read contiguously) instead of touching a cache line per voxel.
  const int64_t plane = static_cast<int64_t>(nx) * ny;
  std::vector<float> slab(static_cast<size_t>(nx) * nz);
  for (int j = 0; j < ny; ++j) {
    for (int k = 0; k < nz; ++k) {
      const float* row = &d[k * plane + static_cast<int64_t>(j) * nx];
      for (int i = 0; i < nx; ++i) slab[static_cast<size_t>(i) * nz + k] = row[i];
    }
    for (int i = 0; i < nx; ++i) {
      float* col = &slab[static_cast<size_t>(i) * nz];
      distanceTransform1d(col, nz, out.data(), v.data(), z.data());
      std::copy(out.begin(), out.begin() + nz, col);
    }
    for (int k = 0; k < nz; ++k) {
      float* row = &d[k * plane + static_cast<int64_t>(j) * nx];
      for (int i = 0; i < nx; ++i) row[i] = slab[static_cast<size_t>(i) * nz + k];
    }
  }
  return d;
}

VoxelGrid VoxelGrid::inflated(double radius) const {
  if (!(radius > 0.0)) return *this;
  return inflated(radius, distanceField());
}

VoxelGrid VoxelGrid::inflated(double radius, const std::vector<float>& distance) const {
  VoxelGrid g = *this;
  if (!(radius > 0.0) || static_cast<int64_t>(distance.size()) != numVoxels()) return g;
  // Compare in float with a relative epsilon so exact lattice distances (e.g. 3 voxels for
  // r = 0.3 m at 0.1 m) are included despite rounding.
  const float r = static_cast<float>(radius) * (1.0f + 1e-5f);
  for (size_t i = 0; i < distance.size(); ++i) g.occ_[i] = distance[i] <= r ? 1 : 0;
  return g;
}

VoxelGrid VoxelGrid::clearanceGrid(double radius, bool floor_is_obstacle) const {
  // min over e in {-1,0,1}^3 of |d - e|^2 = sum_a max(0, |d_a| - 1)^2 is the squared
  // cube-to-cube distance (voxel units) of voxels d apart, so the cube dilation is a centre
  // dilation of the occupancy grown by one voxel in every direction (26-neighbourhood).
  VoxelGrid grown = *this;
  const int nx = dims_.x(), ny = dims_.y(), nz = dims_.z();
  std::vector<uint8_t> tmp(occ_.size());
  const int64_t stride[3] = {1, nx, static_cast<int64_t>(nx) * ny};
  for (int ax = 0; ax < 3; ++ax) {  // separable max filter of width 3
    const int n = dims_(ax);
    const int64_t st = stride[ax];
    const uint8_t* src = grown.occ_.data();
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const int64_t row = linear(Vec3i(0, j, k));
        const int base = ax == 1 ? j : ax == 2 ? k : 0;
        for (int i = 0; i < nx; ++i) {
          const int64_t idx = row + i;
          const int c = ax == 0 ? i : base;
          uint8_t m = src[idx];
          if (c > 0) m |= src[idx - st];
          if (c + 1 < n) m |= src[idx + st];
          tmp[idx] = m;
        }
      }
    grown.occ_.swap(tmp);
  }
  VoxelGrid g = *this;
  if (radius > 0.0) {
    const std::vector<float> dist = truncatedDistanceField(grown, radius);
    // Strict: a cube distance of exactly `radius` still leaves that clearance. The relative
    // epsilon keeps lattice distances that equal the radius (e.g. 2 voxels for 0.2 m at
    // 0.1 m) out despite rounding.
    const float r = static_cast<float>(radius) * (1.0f - 1e-5f);
    for (size_t i = 0; i < dist.size(); ++i)
      if (dist[i] < r) g.occ_[i] = 1;
  }
  if (floor_is_obstacle && radius > 0.0) {
    // Voxel layer k holds heights [k, k + 1) * resolution above the floor.
    const double layers = radius / spec_.resolution * (1.0 - 1e-9);
    for (int k = 0; k < dims_.z() && k < layers; ++k)
      for (int j = 0; j < dims_.y(); ++j)
        for (int i = 0; i < dims_.x(); ++i) g.occ_[linear(Vec3i(i, j, k))] = 1;
  }
  return g;
}

void VoxelGrid::markFloor(double clearance) {
  const double c = clearance * (1.0 + 1e-5);
  for (int k = 0; k < dims_.z() && (k + 0.5) * spec_.resolution <= c; ++k)
    for (int j = 0; j < dims_.y(); ++j)
      for (int i = 0; i < dims_.x(); ++i) occ_[linear(Vec3i(i, j, k))] = 1;
}

bool VoxelGrid::pointCollides(const Vec3& p) const {
  if (!inBounds(p)) return true;
  return occupied(toIndex(p));
}

bool VoxelGrid::segmentCollides(const Vec3& a, const Vec3& b) const {
  if (!inBounds(a) || !inBounds(b)) return true;
  Vec3i cur = toIndex(a);
  const Vec3i last = toIndex(b);
  if (occupied(cur)) return true;
  const Vec3 dir = b - a;
  Vec3i step;
  Vec3 t_max, t_delta;
  for (int ax = 0; ax < 3; ++ax) {
    if (dir(ax) > 0) {
      step(ax) = 1;
      const double boundary = spec_.origin(ax) + (cur(ax) + 1) * spec_.resolution;
      t_max(ax) = (boundary - a(ax)) / dir(ax);
      t_delta(ax) = spec_.resolution / dir(ax);
    } else if (dir(ax) < 0) {
      step(ax) = -1;
      const double boundary = spec_.origin(ax) + cur(ax) * spec_.resolution;
      t_max(ax) = (boundary - a(ax)) / dir(ax);
      t_delta(ax) = -spec_.resolution / dir(ax);
    } else {
      step(ax) = 0;
      t_max(ax) = std::numeric_limits<double>::infinity();
      t_delta(ax) = std::numeric_limits<double>::infinity();
    }
  }
  // At most |di|+|dj|+|dk| steps; the bound guards against rounding at exact corners.
  const int max_steps = (last - cur).cwiseAbs().sum() + 3;
  for (int n = 0; n < max_steps && cur != last; ++n) {
    int ax = 0;
    if (t_max(1) < t_max(ax)) ax = 1;
    if (t_max(2) < t_max(ax)) ax = 2;
    if (t_max(ax) > 1.0) break;
    cur(ax) += step(ax);
    t_max(ax) += t_delta(ax);
    if (!inBounds(cur)) return true;
    if (occupied(cur)) return true;
  }
  return occupied(last);
}

std::vector<Vec3> VoxelGrid::occupiedCenters() const {
  std::vector<Vec3> out;
  for (int64_t i = 0; i < numVoxels(); ++i)
    if (occ_[i]) out.push_back(center(unlinear(i)));
  return out;
}

std::vector<Vec3> VoxelGrid::surfaceCenters() const {
  std::vector<Vec3> out;
  static const int kN[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int64_t i = 0; i < numVoxels(); ++i) {
    if (!occ_[i]) continue;
    const Vec3i c = unlinear(i);
    for (const auto& n : kN) {
      const Vec3i q = c + Vec3i(n[0], n[1], n[2]);
      if (inBounds(q) && !occupied(q)) {
        out.push_back(center(c));
        break;
      }
    }
  }
  return out;
}

}  // namespace quadplan
