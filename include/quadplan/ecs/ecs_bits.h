// The ECS's own occupancy and maximum free distance (used by computeEcs; exposed for the tests).
// One bit per voxel: the 10^6-voxel product maps fit in 125 kB (L2) instead of 1 MB, a row's
// occupied runs are found a word at a time and the structure count is a few word operations
// per 64 voxels.
#pragma once

#include <cstdint>
#include <vector>

#include "quadplan/map/voxel_grid.h"

namespace quadplan {
namespace ecs_detail {

struct BitGrid {
  Vec3i dims = Vec3i::Zero();
  int words = 0;                // 64-bit words per x row
  std::vector<uint64_t> bits;   // row (k * ny + j) at (k * ny + j) * words; bit i % 64 of
                                // word i / 64 is voxel i; bits past dims.x() are zero
  void reset(const Vec3i& d);   // all free
  const uint64_t* row(int j, int k) const {
    return &bits[(static_cast<size_t>(k) * dims.y() + j) * words];
  }
  bool occupied(int i, int j, int k) const { return (row(j, k)[i >> 6] >> (i & 63)) & 1; }
  void set(int i, int j, int k) {
    bits[(static_cast<size_t>(k) * dims.y() + j) * words + (i >> 6)] |= uint64_t{1} << (i & 63);
  }
};

// The voxels of `spec` (validated; GridSpec::wholeVoxels()' box) that VoxelGrid::insertPoints
// would mark, with the same counts.
void voxelise(const std::vector<Vec3>& points, const GridSpec& spec, BitGrid* out,
              InsertStats* stats);
// The grid's occupancy (bytes 0/1) as bits.
void fromVoxelGrid(const VoxelGrid& grid, BitGrid* out);

// Occupied voxels and those with an in-box free 6-neighbour (eq. 3's counts).
void countSurface(const BitGrid& g, int64_t* occupied, int64_t* surface);

// max over voxels of the squared distance (voxel units) from its centre to the nearest
// occupied voxel centre: exact (the maximum of VoxelGrid::squaredDistanceField()); -1 when no
// voxel is occupied.
int64_t maxFreeSquared(const BitGrid& g);

}  // namespace ecs_detail
}  // namespace quadplan
