// Rasterisation helpers shared by the generators: shapes are drawn into a VoxelGrid whose
// voxels form the point lattice (voxel centres origin + (i + 0.5) * spacing), so each emitted
// point lies in its own voxel and overlapping shapes never duplicate points.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "quadplan/core/result.h"
#include "quadplan/core/rng.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

// Grid at the box origin with voxel edge `spacing` and as many voxels per axis as there are
// lattice centres inside the box (so every voxel centre lies in the box even when size /
// spacing is not an integer). kInvalidInput for a bad spacing or box.
Result<VoxelGrid> makeLatticeGrid(const GridSpec& box, double spacing);

// Voxel index range [first, last] along one axis whose centres lie in [a, b] (closed, with a
// tolerance of 1e-9 voxels so lattice-aligned bounds are reproducible); clamped to the grid.
// Empty when first > last.
struct IndexRange {
  int first = 0, last = -1;
};
IndexRange centreRange(double a, double b, double origin, double spacing, int n);
// Same for the half-open interval [a, b): a wall of thickness k * spacing gets exactly k voxels.
IndexRange centreRangeHalfOpen(double a, double b, double origin, double spacing, int n);

// Marks every voxel whose centre lies in the half-open box [lo, hi).
void fillBox(VoxelGrid* grid, const Box& box);

// Appends the indices of the currently free voxels whose centres c inside the world bounding
// box [lo, hi] satisfy inside(c), in index order (x fastest: deterministic). Stops early once
// out holds `limit` indices (callers reject such shapes anyway).
template <class Inside>
void collectFreeInside(const VoxelGrid& grid, const Vec3& lo, const Vec3& hi, Inside inside,
                       std::vector<Vec3i>* out, size_t limit = SIZE_MAX) {
  const Vec3i& n = grid.dims();
  const Vec3& o = grid.origin();
  const double s = grid.resolution();
  IndexRange r[3];
  for (int a = 0; a < 3; ++a) r[a] = centreRange(lo(a), hi(a), o(a), s, n(a));
  const uint8_t* occ = grid.data().data();
  // The hot loop of obstacle generation: raw occupancy rows, centres formed inline (same
  // arithmetic as VoxelGrid::center()).
  for (int k = r[2].first; k <= r[2].last; ++k) {
    const double z = o.z() + (k + 0.5) * s;
    for (int j = r[1].first; j <= r[1].last; ++j) {
      const double y = o.y() + (j + 0.5) * s;
      const uint8_t* row = occ + grid.linear(Vec3i(0, j, k));
      for (int i = r[0].first; i <= r[0].last; ++i) {
        if (row[i]) continue;
        if (!inside(Vec3(o.x() + (i + 0.5) * s, y, z))) continue;
        out->emplace_back(i, j, k);
        if (out->size() >= limit) return;
      }
    }
  }
}

// Parameter ranges are [min, max] vectors. "" when r has 2 finite entries with
// lo_allowed <= min <= max <= hi_allowed, else a message naming `name`.
std::string checkRange(const std::string& name, const std::vector<double>& r, double lo_allowed,
                       double hi_allowed);
// Uniform draw in [r[0], r[1]] (exactly r[0] when the range is a single value; still consumes
// one draw so the Rng stream does not depend on the range).
inline double sampleRange(const std::vector<double>& r, Rng& rng) {
  const double u = rng.uniform01();
  return r[0] + (r[1] - r[0]) * u;
}

}  // namespace quadplan
