// RRT* front-end ("rrt_star") on OMPL's ompl::geometric::RRTstar (OMPL headers stay in the
// .cpp): R^3 bounded by the map box, state validity = the voxel of the point is free on the
// inflated map, motions checked exactly voxel by voxel (segmentCollidesConservative, i.e. finer
// than any sampling resolution), path-length objective, goal = OMPL GoalState with threshold
// (the goal tolerance). Anytime: it runs for the whole budget and reports the best path.
// Sampling (sample_free_space): uniform over the free voxels, mixed with probability
// guide_bias with samples near the exact voxel route start -> goal (a breadth-first search over
// the free voxels, geodesic_guide.h VoxelRoute), which puts samples into passages one voxel
// wide (route voxels weighted by their blocked neighbours, guide_narrow_weight); the uniform
// share keeps a density bounded below on X_free (asymptotic optimality).
// Stats also: "guide_time" [s] (wall), "guide_route_voxels" and "guide_narrow_share" (the
// share of the route's sampling weight due to blocked neighbours).
//
// Determinism: OMPL's global RNG::setSeed() works only before the first RNG is created in the
// process, so instead every random decision of a run is taken from RNGs seeded locally from
// Problem::seed (RNG::setLocalSeed): the uniform state sampler (our allocator) and the
// planner's own RNG (goal biasing). GNAT's internal RNG only shapes its tree, not the exact
// nearest-neighbour answers, and OMPL's PathSimplifier (private RNG) is not used: the optional
// simplification is our deterministic collinear + line-of-sight pass. With a time budget the
// number of iterations depends on the machine, so exact reproducibility needs
// `max_iterations` > 0 with a time budget that does not bind first.
//
// Stats: "time", "samples" (iterations), "expansions" (tree vertices), "collision_checks"
// (state + motion checks), "first_solution_time" [s] (if any), "planner_cost" [m] (OMPL's best
// cost), "cost" [m] (returned path length).
#pragma once

#include <cstdint>
#include <string>

#include "quadplan/frontend/frontend.h"

namespace quadplan {

struct RrtStarParams {
  double time_budget = 0.2;    // [s] planning time (the run's StopCondition may cut it)
  int64_t max_iterations = 0;  // 0 = unlimited; > 0 also stops after this many iterations
  // [m] maximum motion length, 0 = OMPL's automatic choice (~4.6 m on the paper box). 2 m reached
  // the goal region on 18/20 obstacle maps within 0.2 s vs 15/20 with the automatic range
  // (20/20 mazes either way); 1 m with guide_bias 0.7: no failure in 2 runs on each of 100
  // obstacle maps, where 2 m / 0.5 failed 3 maps of 50-99 (docs/kinodynamic.md, fifth pass).
  double range = 1.0;
  double goal_bias = 0.05;     // probability of sampling the goal
  // Scales the RRT* rewiring radius / k. 1.5 with the route-guided mixture: the uniform share
  // (1 - guide_bias = 0.3 of the samples) alone must satisfy RRT*'s radius condition, which
  // needs gamma x (1 / 0.3)^(1/3) = 1.49 gamma (OMPL's gamma uses the box volume, a further
  // margin). Within the budget OMPL's cap of the radius at `range` binds either way.
  double rewire_factor = 1.5;
  // Radius rewiring: ~4x cheaper iterations than k-nearest here (5.3k vs 1.3k vertices in
  // 0.2 s on mazes), 100 % vs 92 % of 50 generated mazes (docs/sampling_planners.md).
  bool k_nearest = false;      // k-nearest (true) or radius rewiring
  bool delay_collision_checking = true;
  // [m] OMPL goal threshold (clamped to Problem::goal_tolerance; 0 = the tolerance). The
  // pipeline's Problem already keeps a margin inside the goal region (pipeline.goal_margin).
  double goal_threshold = 0.0;
  bool simplify = true;         // drop collinear points + line-of-sight shortcut
  bool connect_goal = true;     // append the exact goal when visible from the path end
  bool sample_free_space = true;  // sample uniformly in the free voxels instead of the box
  // With sample_free_space: probability of sampling near the exact voxel route start -> goal
  // (breadth-first search over the free voxels of the planning map, geodesic_guide.h
  // VoxelRoute) instead of uniformly; the uniform share keeps RRT* asymptotically optimal.
  double guide_bias = 0.7;  // 0.5 until the fifth pass (see range)
  double guide_spread = 0.2;  // [m] half-width of the box around a route voxel
  // Route voxels are picked with weight 1 + this x (blocked voxels among their 26 neighbours):
  // passages get more of the guided samples (0 = evenly along the route). 0.1: no failure in
  // 2 x 100 obstacle-map runs vs 4 at 0 and 2 at 1 (bench_kinodynamic --reps 2).
  double guide_narrow_weight = 0.1;
  // [1] the exact voxel route's search may take this share of the remaining budget (it is one
  // pass over the map; at 5 cm voxels it took the whole 0.2 s); past it, no route.
  double route_budget_share = 0.25;
  template <class V>
  void visit(V& v) {
    v("time_budget", time_budget, "s", "planning time budget (anytime: uses all of it)",
      ParamRange::between(0, 3600).exclusiveMin());
    v("max_iterations", max_iterations, "",
      "iteration limit, 0 = none; > 0 with a non-binding time budget is reproducible",
      ParamRange::between(0, 1e7));
    v("range", range, "m", "maximum motion length (0 = OMPL default, 20% of the box extent)",
      ParamRange::between(0, 1e3));
    v("goal_bias", goal_bias, "", "probability of sampling the goal state",
      ParamRange::between(0, 1));
    v("rewire_factor", rewire_factor, "", "RRT* rewiring factor (> 1 for asymptotic optimality)",
      ParamRange::between(1, 100));
    v("k_nearest", k_nearest, "", "k-nearest rewiring instead of a radius");
    v("delay_collision_checking", delay_collision_checking, "",
      "check collisions of rewiring candidates lazily");
    v("goal_threshold", goal_threshold, "m",
      "distance to the goal that counts as reached (0 = Problem::goal_tolerance; clamped to it)",
      ParamRange::between(0, 1e3));
    v("simplify", simplify, "", "drop collinear points and shortcut by line of sight");
    v("connect_goal", connect_goal, "", "append the exact goal if the last segment is free");
    v("sample_free_space", sample_free_space, "",
      "sample uniformly in the free voxels of the map instead of the whole box");
    v("guide_bias", guide_bias, "",
      "probability of sampling near the exact voxel route to the goal (0 = uniform only)",
      ParamRange::between(0, 0.99));
    v("guide_spread", guide_spread, "m", "half-width of the guided sampling box",
      ParamRange::atLeast(0));
    v("guide_narrow_weight", guide_narrow_weight, "",
      "route voxel sampling weight per blocked neighbour (passages first; 0 = uniform route)",
      ParamRange::atLeast(0));
    v("route_budget_share", route_budget_share, "",
      "share of the remaining front-end budget the exact voxel route search may take; if it "
      "does not finish (fine grids), the planner goes on without the route",
      ParamRange::between(0, 1));
  }
  std::string validate() const;
};

class RrtStarFrontEnd : public FrontEnd {
 public:
  std::string name() const override { return "rrt_star"; }
  std::string configure(const std::string& yaml) override;
  std::string paramsYaml() const override;
  std::vector<ParamInfo> paramInfo() const override;
  Result<Path> plan(const Problem& problem, const StopCondition& stop) override;

  const RrtStarParams& params() const { return params_; }
  void setParams(const RrtStarParams& p) { params_ = p; }

 private:
  RrtStarParams params_;
};

}  // namespace quadplan
