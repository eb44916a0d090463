// Feasibility filter: a map is kept only if start connects to the goal region on the inflated
// map. The test is a replaceable predicate: the generators default to grid reachability, and
// the product (CLI, nodes, sweeps) injects the paper's JPS filter from eval/map_feasibility.h,
// since mapgen sits below the front-ends in the layering.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "quadplan/core/limits.h"
#include "quadplan/core/types.h"
#include "quadplan/dynamics/vehicle_model.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

struct FeasibilityParams {
  bool enabled = true;           // false: accept every map (start/goal still checked)
  double robot_radius = VehicleModel().radius;     // [m] the vehicle's sphere
  double inflation_margin = kDefaultInflation;     // [m] extra inflation (paper)
  double goal_tolerance = kDefaultGoalTolerance;   // [m] goal region radius
  int max_attempts = 50;         // [-] maps generated (derived seeds) before kNoSolution

  double inflation() const { return robot_radius + inflation_margin; }

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "", "filter maps by start-goal reachability");
    v("robot_radius", robot_radius, "m", "robot radius");
    v("inflation_margin", inflation_margin, "m", "obstacle inflation beyond the robot radius");
    v("goal_tolerance", goal_tolerance, "m", "radius of the goal region");
    v("max_attempts", max_attempts, "-", "generation attempts before giving up");
  }
  std::string validate() const;
};

// true iff the goal is reachable from start on the inflated grid.
using FeasibilityPredicate =
    std::function<bool(const VoxelGrid& inflated, const Vec3& start, const Vec3& goal)>;

// 26-connected reachability in which a diagonal move needs all axis-aligned intermediate voxels
// free (no squeezing between occupied voxels). Under that rule every diagonal move can be
// replaced by axis moves through free voxels, so the reachable set equals the 6-connected one:
// the implementation is a 6-connected BFS flood fill (a test compares it with a literal
// 26-connected search). Reached = some free voxel whose centre is within goal_tolerance of goal
// (or the goal's own voxel). False if start is in collision or out of the box.
bool gridReachable(const VoxelGrid& inflated, const Vec3& start, const Vec3& goal,
                   double goal_tolerance);

// gridReachable with a bound tolerance, as a FeasibilityPredicate.
FeasibilityPredicate makeGridReachability(double goal_tolerance);

}  // namespace quadplan
