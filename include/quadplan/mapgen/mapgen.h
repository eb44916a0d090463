// Map generation front door: maze, obstacle and real maps, each with start/goal, filtered for
// feasibility and reproducible bit for bit from (type, seed, params).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "quadplan/core/result.h"
#include "quadplan/mapgen/feasibility.h"
#include "quadplan/mapgen/generated_map.h"
#include "quadplan/mapgen/maze.h"
#include "quadplan/mapgen/obstacles.h"
#include "quadplan/mapgen/real_map.h"
#include "quadplan/mapgen/start_goal.h"

namespace quadplan {

struct MapGenParams {
  GridSpec box;               // map box (default origin (-10,-5,0), 20 x 10 x 5 m, 0.1 m)
  double point_spacing = 0.1;  // [m] lattice spacing of generated points
  MazeParams maze;
  ObstacleParams obstacles;
  RealMapParams real;
  StartGoalParams start_goal;
  FeasibilityParams feasibility;

  template <class V>
  void visit(V& v) {
    v("box", box, "", "map box; resolution = voxel size of the feasibility grid");
    v("point_spacing", point_spacing, "m", "lattice spacing of generated points");
    v("maze", maze, "", "maze maps");
    v("obstacles", obstacles, "", "obstacle maps");
    v("real", real, "", "real (cropped point-cloud) maps");
    v("start_goal", start_goal, "", "random start/goal of obstacle and real maps");
    v("feasibility", feasibility, "", "feasibility filter");
  }
  std::string validate() const;
};

// Replaceable pieces that are code, not parameters.
struct MapGenHooks {
  CloudLoader loader;             // reads params.real.cloud when no cloud is passed
  FeasibilityPredicate feasible;  // empty: gridReachable with feasibility.goal_tolerance
};

// "maze", "obstacles", "real".
std::vector<std::string> mapTypes();

// Generates a map of `type`. Attempt a uses an Rng seeded with the a-th childSeed() of
// Rng(seed); a map is accepted when start and goal are free on the map inflated by
// feasibility.inflation() and the predicate connects them; otherwise the next attempt runs,
// up to feasibility.max_attempts (then kNoSolution). Real maps crop `cloud` if given, else
// the file params.real.cloud read by hooks.loader. Unknown type -> kUnknownName listing the
// valid names; invalid params -> kInvalidInput. info adds: occupancy (box voxels), points,
// start_clearance, goal_clearance [m] (absent without obstacles). stats: attempts, seconds,
// generate_seconds, check_seconds.
Result<GeneratedMap> generateMap(const std::string& type, uint64_t seed,
                                 const MapGenParams& params,
                                 const std::vector<Vec3>* cloud = nullptr,
                                 const MapGenHooks& hooks = MapGenHooks());

}  // namespace quadplan
