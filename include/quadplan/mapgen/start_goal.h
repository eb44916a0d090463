// Random start/goal for non-maze maps (authors' rule): both uniformly in the box, at least
// min_separation_ratio * box x-size apart and at least min_clearance from every obstacle
// point, and free on the inflated map.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "quadplan/core/result.h"
#include "quadplan/core/rng.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

struct StartGoalParams {
  std::vector<double> z = {0.5, 4.5};  // [m] [min, max] height above the box floor
  double xy_margin = 0.5;              // [m] keep start/goal this far inside the box in x, y
  double min_separation_ratio = 0.7;   // [-] |start - goal| >= ratio * box x-size
  double min_clearance = 0.6;          // [m] distance to the nearest obstacle point
  int max_samples = 20000;             // [-] candidate positions tried before giving up

  template <class V>
  void visit(V& v) {
    v("z", z, "m", "[min, max] start/goal height above the box floor");
    v("xy_margin", xy_margin, "m", "distance of start/goal from the box sides");
    v("min_separation_ratio", min_separation_ratio, "-",
      "minimum |start - goal| as a fraction of the box x-size");
    v("min_clearance", min_clearance, "m", "minimum distance to any obstacle point");
    v("max_samples", max_samples, "-", "candidate positions tried before giving up");
  }
  std::string validate() const;
};

// Samples (start, goal). Candidates are voxel centres of `raw` drawn uniformly (so the
// clearance read from the exact distance field `raw_distance` (raw.distanceField(), or
// truncatedDistanceField(raw, >= min_clearance)) is the true distance to the nearest obstacle
// point when obstacle points are voxel centres). A start is
// drawn first; goals are drawn for it until one fits, with a fresh start every 64 failed goals.
// kNoSolution after max_samples candidates.
Result<std::pair<Vec3, Vec3>> sampleStartGoal(const StartGoalParams& params, const VoxelGrid& raw,
                                              const std::vector<float>& raw_distance,
                                              const VoxelGrid& inflated, Rng& rng);

}  // namespace quadplan
