// Geometric path helpers on a voxel grid (front-ends, corridor, tests): conservative segment checks, collinear-point
// removal, line-of-sight shortcutting and an independent dense collision check.
#pragma once

#include <cstdint>

#include "quadplan/core/types.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

// Like VoxelGrid::segmentCollides (exact voxel traversal, out-of-box counts as collision) but
// conservative where the segment passes within `tie_eps` (in segment parameter) of a voxel
// edge or corner: every voxel sharing that edge/corner is checked, not only the one the
// traversal happens to step into. Segments between voxel centres pass exactly through edges
// and corners often; the plain traversal then visits one of the touching voxels while a point
// sample at the same place may floor into the other one. With this check, "free" means every
// voxel whose closed cube the segment touches is free, so no later sampling can disagree.
bool segmentCollidesConservative(const VoxelGrid& map, const Vec3& a, const Vec3& b,
                                 double tie_eps = 1e-9);

// Drops consecutive duplicates (closer than `tol` [m]) and interior points lying on the
// straight line through their neighbours (distance below `tol` and not reversing direction).
// The first and last points are kept exactly (a path of >= 2 points keeps >= 2 points, possibly
// coincident). Only positions are kept (timing is meaningless after the edit).
Path removeCollinear(const Path& path, double tol = 1e-9);

// Greedy line-of-sight shortcut: from each kept point, jump to the farthest later point that
// is visible (segmentCollidesConservative false). Keeps the first and last point. The result
// is never longer than the input. `checks` (optional) counts segment queries.
Path shortcutPath(const Path& path, const VoxelGrid& map, int64_t* checks = nullptr);

// Independent checker: samples every segment at spacing <= `step` [m] (both end points
// included) and tests each sample with VoxelGrid::pointCollides. Returns the index of the first
// colliding segment, or -1 if none. Intended for tests and validation at resolution / 10.
int64_t firstCollidingSegmentDense(const Path& path, const VoxelGrid& map, double step);

}  // namespace quadplan
