// The product of every map generator: a point cloud inside a box, with start/goal, the seed
// and the full parameters used, so a map can be regenerated and every result traced back.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "quadplan/core/types.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

struct GeneratedMap {
  std::string type;          // "maze" | "obstacles" | "real"
  uint64_t seed = 0;         // seed passed to generateMap()
  uint64_t attempt_seed = 0; // seed of the Rng that produced the accepted attempt
  std::vector<Vec3> points;  // the map as a point cloud (world frame, inside box)
  GridSpec box;              // origin/size of the map
  State start, goal;
  int attempts = 1;          // generation attempts until the feasibility filter passed
  std::string params_yaml;   // toYaml(MapGenParams) actually used
  // Named facts about the map: occupancy per obstacle type, walls kept, window origin, ...
  std::map<std::string, double> info;
};

}  // namespace quadplan
