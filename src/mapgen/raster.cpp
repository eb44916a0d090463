#include "quadplan/mapgen/raster.h"

#include <sstream>

namespace quadplan {

namespace {
// Tolerance (in voxels) for lattice-aligned bounds: far above the rounding error of
// (a - origin) / spacing for any map size, far below a voxel.
constexpr double kLatticeEps = 1e-9;

int clampToInt(double v, int lo, int hi) {
  if (!(v >= lo)) return lo;  // also catches NaN
  if (v > hi) return hi;
  return static_cast<int>(v);
}
}  // namespace

IndexRange centreRange(double a, double b, double origin, double spacing, int n) {
  IndexRange r;
  if (!(a <= b) || n <= 0) return r;
  r.first = clampToInt(std::ceil((a - origin) / spacing - 0.5 - kLatticeEps), 0, n);
  r.last = clampToInt(std::floor((b - origin) / spacing - 0.5 + kLatticeEps), -1, n - 1);
  return r;
}

IndexRange centreRangeHalfOpen(double a, double b, double origin, double spacing, int n) {
  IndexRange r;
  if (!(a < b) || n <= 0) return r;
  r.first = clampToInt(std::ceil((a - origin) / spacing - 0.5 - kLatticeEps), 0, n);
  r.last = clampToInt(std::ceil((b - origin) / spacing - 0.5 - kLatticeEps) - 1.0, -1, n - 1);
  return r;
}

Result<VoxelGrid> makeLatticeGrid(const GridSpec& box, double spacing) {
  if (!std::isfinite(spacing) || spacing <= 0.0) {
    std::ostringstream os;
    os << "point spacing must be positive and finite (got " << spacing << ")";
    return Result<VoxelGrid>::failure(Status::kInvalidInput, os.str());
  }
  const std::string err = box.validate();
  if (!err.empty()) return Result<VoxelGrid>::failure(Status::kInvalidInput, "box: " + err);
  GridSpec spec = box;
  spec.resolution = spacing;
  for (int a = 0; a < 3; ++a) {
    // Number of centres origin + (i + 0.5) s < origin + size, counted without a grid.
    const double count = std::ceil(box.size(a) / spacing - 0.5 - kLatticeEps);
    if (count < 1.0) {
      std::ostringstream os;
      os << "point spacing " << spacing << " m exceeds twice the box size " << box.size(a)
         << " m along axis " << a;
      return Result<VoxelGrid>::failure(Status::kInvalidInput, os.str());
    }
    spec.size(a) = count * spacing;
  }
  return VoxelGrid::create(spec);
}

void fillBox(VoxelGrid* grid, const Box& box) {
  IndexRange r[3];
  for (int a = 0; a < 3; ++a)
    r[a] = centreRangeHalfOpen(box.lo(a), box.hi(a), grid->origin()(a), grid->resolution(),
                               grid->dims()(a));
  for (int k = r[2].first; k <= r[2].last; ++k)
    for (int j = r[1].first; j <= r[1].last; ++j)
      for (int i = r[0].first; i <= r[0].last; ++i) grid->setOccupied(Vec3i(i, j, k));
}

std::string checkRange(const std::string& name, const std::vector<double>& r, double lo_allowed,
                       double hi_allowed) {
  std::ostringstream os;
  if (r.size() != 2) {
    os << name << " must be a [min, max] pair (got " << r.size() << " values)";
    return os.str();
  }
  if (!std::isfinite(r[0]) || !std::isfinite(r[1]) || r[0] > r[1] || r[0] < lo_allowed ||
      r[1] > hi_allowed) {
    os << name << " = [" << r[0] << ", " << r[1] << "] must satisfy " << lo_allowed
       << " <= min <= max <= " << hi_allowed;
    return os.str();
  }
  return "";
}

}  // namespace quadplan
