// Front-end interface: start/goal on an inflated voxel map -> a path. Implementations register
// by name in frontEndRegistry() (jps, rrt_star; later mpl, sst, dispersion).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "quadplan/core/params.h"
#include "quadplan/core/limits.h"
#include "quadplan/core/registry.h"
#include "quadplan/core/result.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/core/types.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

struct Problem {
  State start;
  State goal;
  // Map already inflated by robot radius + safety margin (0.2 + 0.3 m by default); the
  // planner treats every occupied voxel as an obstacle and the box as the bounds.
  std::shared_ptr<const VoxelGrid> map;
  DynamicLimits limits;
  double goal_tolerance = kDefaultGoalTolerance;  // [m] path must end within this of the goal
  uint64_t seed = 0;            // for sampling-based planners
};

class FrontEnd {
 public:
  virtual ~FrontEnd() = default;
  virtual std::string name() const = 0;
  // Applies parameters from a YAML mapping (keys of the planner's params struct); returns ""
  // or an error naming the bad key.
  virtual std::string configure(const std::string& yaml) = 0;
  // The parameters in effect (after configure()): a YAML mapping of the params struct, read
  // back for the run record, and their schema (type, unit, range, current value).
  virtual std::string paramsYaml() const = 0;
  virtual std::vector<ParamInfo> paramInfo() const = 0;
  // Stats keys used across planners: "time" [s], "expansions", "samples", "collision_checks",
  // "first_solution_time" [s], "cost" [m].
  virtual Result<Path> plan(const Problem& problem, const StopCondition& stop) = 0;
};

Registry<FrontEnd>& frontEndRegistry();

// Shared input checks (map present, start/goal finite, in bounds, not in collision); returns
// Status::kSuccess when the problem can be attempted.
Result<bool> checkProblem(const Problem& problem);

}  // namespace quadplan
