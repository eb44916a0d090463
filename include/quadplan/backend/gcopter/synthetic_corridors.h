// Hand-built corridors for back-end tests and benchmarks, independent of any front-end or
// corridor generator (deterministic under the given Rng):
//  - maze-like: axis-aligned straight runs on a grid of square cells (20 m x 10 m map of
//    2 m cells), one box per run, consecutive boxes overlapping in the turn cell;
//  - obstacle-like: a random 3-D polyline, one random convex polytope per segment (random
//    face normals at random clearances around the segment, capped beyond both ends so that
//    consecutive polytopes overlap around the shared vertex).
// Start and goal are at rest at the two ends.
#pragma once

#include <vector>

#include "quadplan/backend/backend.h"
#include "quadplan/core/rng.h"

namespace quadplan {
namespace gcopter {

struct MazeCorridorSpec {
  int polytopes = 14;                    // number of straight runs (boxes)
  double cell = 2.0;                     // [m] grid cell size
  int cells_x = 10, cells_y = 5;         // grid extent (origin cell centre at map corner + cell/2)
  Vec3 origin = Vec3(-10.0, -5.0, 0.0);  // [m] map corner
  double width = 1.0;                    // [m] free width of a run (cell minus walls and inflation)
  double z_lo = 0.5, z_hi = 2.5;         // [m] free height band
  double flight_z = 1.0;                 // [m] start/goal height
  int max_run = 3;                       // cells per run, drawn in [1, max_run]
};

struct ObstacleCorridorSpec {
  int polytopes = 6;                                       // segments of the random polyline
  Box bounds{Vec3(-9.5, -4.5, 0.5), Vec3(9.5, 4.5, 4.5)};  // [m] free box (inflated map)
  double segment_min = 2.0, segment_max = 5.0;             // [m]
  int faces = 12;  // random faces per polytope (plus 2 caps + 6 bounds)
  double clearance_min = 0.5, clearance_max = 2.0;  // [m] face distance from the segment
  double cap = 0.6;  // [m] extension of each polytope beyond its segment ends
};

BackEndInput makeMazeCorridor(Rng& rng, const MazeCorridorSpec& spec = MazeCorridorSpec());
BackEndInput makeObstacleCorridor(Rng& rng,
                                  const ObstacleCorridorSpec& spec = ObstacleCorridorSpec());
// Corridor of boxes with start/goal at rest.
BackEndInput makeBoxCorridor(const std::vector<Box>& boxes, const Vec3& start, const Vec3& goal);

}  // namespace gcopter
}  // namespace quadplan
