#include "quadplan/eval/map_feasibility.h"

#include "quadplan/frontend/frontend.h"
#include "quadplan/map/cloud_io.h"

namespace quadplan {

FeasibilityPredicate makeJpsFeasibility(double goal_tolerance) {
  if (!frontEndRegistry().has("jps")) return makeGridReachability(goal_tolerance);
  return [goal_tolerance](const VoxelGrid& inflated, const Vec3& start, const Vec3& goal) {
    auto jps = frontEndRegistry().create("jps");
    Problem problem;
    problem.start.pos = start;
    problem.goal.pos = goal;
    // Non-owning: the grid outlives the call.
    problem.map = std::shared_ptr<const VoxelGrid>(&inflated, [](const VoxelGrid*) {});
    problem.goal_tolerance = goal_tolerance;
    return jps->plan(problem, StopCondition()).ok();
  };
}

MapGenHooks productMapGenHooks(const MapGenParams& params) {
  MapGenHooks hooks;
  hooks.loader = [](const std::string& path) { return loadCloud(path); };
  hooks.feasible = makeJpsFeasibility(params.feasibility.goal_tolerance);
  return hooks;
}

}  // namespace quadplan
