// SST front-end ("sst") on OMPL's ompl::control::SST (Stable Sparse RRT, Li, Littlefield &
// Bekris 2016) over a 3-D double integrator (OMPL headers stay in the .cpp).
//
// State: position and velocity (6-D), plus the elapsed time as a 7th coordinate that the
// distance ignores (weight 0) so that the objective can read edge durations from states.
// Velocity bounds: |v_i| <= v_max per axis in the state space and |v| <= v_max in the validity
// check (v_max = Problem::limits). Control: a constant acceleration (x, y, z) held for 1..15
// propagation steps of 0.1 s, both sampled at random by SST: "input and input duration in
// 4-D" as in the paper; or, with probability steer_prob, a steering control (see
// SstParams::steer_prob) whose acceleration the propagator computes per step from the step's
// start state. States are sampled uniformly, or with probability guide_bias near the exact
// voxel route to the goal (guide_route; else the coarse geodesic path): a sampling bias, SST
// unchanged. Random accelerations are drawn uniformly from the box
// [-accel_xy, accel_xy]^2 x [-accel_z, accel_z] (GUIDE §5: 3, 3, 2 m/s^2) intersected with the
// ball |a| <= a_max of Problem::limits (2 m/s^2), so the per-axis bounds stay parameters and
// every returned acceleration is within the limit.
//
// Propagation is exact (closed form p + v t + a t^2 / 2, v + a t). Each 0.1 s step is checked
// by sampling its exact curve at spacing <= check_spacing voxels and testing every chord with
// the exact voxel traversal (segmentCollidesConservative); the returned path is made of those
// same samples, so its polyline is exactly what was checked (the curve deviates from a chord
// by <= a_max dt^2 / 8, < 0.1 mm at the default spacing). OMPL only checks the state at the end
// of each step, so the propagator marks a step that crossed an obstacle by a NaN time, which
// the validity checker rejects.
//
// Objective: minimum time (edge cost = control duration, read from the time coordinate).
// OMPL 1.5's SST otherwise measures edge cost as state distance (its default path-length
// objective), which rewards short state-space hops, not fast trajectories. Goal: position within
// Problem::goal_tolerance (optionally also speed <= goal_max_speed); goal biasing samples the
// goal position with the goal velocity. Anytime: runs for the whole budget and returns the
// fastest trajectory found.
//
// Determinism: as for rrt_star (see rrt_star.h), every RNG is seeded locally from
// Problem::seed: state sampler, control sampler, SST's own RNG (durations, goal bias). With a
// time budget the iteration count depends on the machine; `max_iterations` makes runs
// reproducible.
//
// Returned Path: positions, velocities, accelerations (the control of the step that starts at
// the knot; the last knot repeats the last control) and times, first knot = Problem::start.
// Stats: "time" [s], "cpu_time" [s], "samples" (SST iterations), "expansions" (tree vertices
// kept by SST's pruning), "collision_checks" (chords checked), "first_solution_time" [s],
// "duration" [s] (trajectory time), "cost" [m] (path length), "controls" (control segments).
#pragma once

#include <cstdint>
#include <string>

#include "quadplan/frontend/frontend.h"

namespace quadplan {

struct SstParams {
  double time_budget = 0.2;    // [s] planning time on the caller's clock (the stop may cut it)
  int64_t max_iterations = 0;  // 0 = unlimited; > 0 also stops after this many iterations
  double accel_xy = 3.0;       // [m/s^2] per-axis control bound in x and y (GUIDE §5)
  double accel_z = 2.0;        // [m/s^2] control bound in z (GUIDE §5)
  double step = 0.1;           // [s] propagation step (GUIDE §5)
  int min_steps = 1;           // shortest control duration [steps]
  int max_steps = 15;          // longest control duration [steps]
  // SST radii (OMPL defaults 0.2 / 0.1): 1.0 / 0.3 reached the goal on 4 of 8 obstacle maps vs
  // 1 of 8 (bench_sampling, docs/sampling_planners.md).
  double selection_radius = 1.0;  // SST selection radius (state-distance units: m + w * m/s)
  double pruning_radius = 0.3;    // SST pruning (witness) radius, same units
  double velocity_weight = 0.2;   // [s] weight of the velocity in the state distance
  double goal_bias = 0.05;        // probability of sampling the goal state
  double goal_max_speed = 0.0;    // [m/s] goal also needs |v| <= this; 0 = position only
  double check_spacing = 0.5;     // [voxels] sample spacing of the collision check and path
  // Guided sampling: with probability guide_bias a sampled position lies within guide_spread
  // of the guide path start -> goal (the exact voxel route, or with guide_route false the coarse
  // geodesic path of guide_cells-voxel cells, geodesic_guide.h) instead of anywhere in the box;
  // SST itself is unchanged. 0.8 failed iteration-capped plans past a wall that uniform
  // sampling solved. With the steering controls, the route guide at spread 0.2 m gave 74 % vs
  // 62 % (coarse guide, 0.5 m) on 50 obstacle maps (docs/kinodynamic.md).
  double guide_bias = 0.5;
  double guide_spread = 0.2;  // [m]
  int64_t guide_cells = 4;    // [voxels]
  // true: the guide is the exact voxel route instead (breadth-first search over the free voxels
  // of the planning map, geodesic_guide.h VoxelRoute; guide_cells unused): it follows the real
  // passages, where the coarse guide may route through gaps that the fine map closes.
  bool guide_route = true;
  // [1] the exact voxel route's search may take this share of the remaining budget (it is one
  // pass over the map; at 5 cm voxels it took the whole 0.2 s); past it, no route.
  double route_budget_share = 0.25;
  // Steering controls: with probability steer_prob a sampled control is "steer at speed s"
  // (s uniform in [steer_min_speed, v_max]) instead of a random acceleration: at the start of
  // each propagation step the acceleration tracks the velocity s towards the farthest of the
  // next steer_lookahead voxels of the exact voxel route (VoxelRoute) visible from the
  // position, with time constant steer_tau, scaled onto the acceleration bounds. Random
  // accelerations held 0.1-1.5 s almost never stay in the 0.1-0.3 m free shells of obstacle
  // maps; OMPL 1.5's SST samples controls without the source state, so the steering is part of
  // the control's meaning, evaluated by the propagator (exact double integrator per step).
  double steer_prob = 0.7;
  int64_t steer_lookahead = 8;   // [voxels] of the route ahead
  double steer_tau = 0.1;        // [s] velocity-tracking time constant (>= step)
  double steer_min_speed = 0.3;  // [m/s]
  // Early stop: after the first solution, SST stops once its best trajectory time has not
  // dropped by more than converge_rel within the last converge_iterations iterations; 0 =
  // anytime, the whole budget. Counted in iterations, not seconds, so that the stop (and the
  // path) is reproducible under a seed whatever the load. OMPL's
  // CostConvergenceTerminationCondition needs intermediate solutions, which SST 1.5 does not report.
  // 1200: 0.3-0.4x the planning time of the whole 0.2 s budget, trajectories ~14 % longer
  // (bench_kinodynamic, 50 mazes + 50 obstacle maps; README "Kinodynamic front-ends").
  int64_t converge_iterations = 1200;  // [iterations]
  double converge_rel = 0.01;       // [1]

  template <class V>
  void visit(V& v) {
    v("time_budget", time_budget, "s",
      "planning time budget (all of it with converge_iterations 0)",
      ParamRange::between(0, 3600).exclusiveMin());
    v("max_iterations", max_iterations, "",
      "iteration limit, 0 = none; > 0 with a non-binding time budget is reproducible",
      ParamRange::between(0, 1e8));
    v("accel_xy", accel_xy, "m/s^2",
      "per-axis acceleration bound in x, y (the norm is also capped at limits.a_max)",
      ParamRange::greaterThan(0));
    v("accel_z", accel_z, "m/s^2",
      "acceleration bound in z (the norm is also capped at limits.a_max)",
      ParamRange::greaterThan(0));
    v("step", step, "s", "propagation step", ParamRange::between(1e-3, 10));
    v("min_steps", min_steps, "", "shortest control duration in steps", ParamRange::between(1, 1000));
    v("max_steps", max_steps, "", "longest control duration in steps", ParamRange::between(1, 1000));
    v("selection_radius", selection_radius, "",
      "SST selection radius in the state distance (m + velocity_weight * m/s)",
      ParamRange::greaterThan(0));
    v("pruning_radius", pruning_radius, "", "SST pruning radius in the state distance",
      ParamRange::between(0, 1e3));
    v("velocity_weight", velocity_weight, "s", "weight of the velocity in the state distance",
      ParamRange::between(0, 100));
    v("goal_bias", goal_bias, "", "probability of sampling the goal state",
      ParamRange::between(0, 1));
    v("goal_max_speed", goal_max_speed, "m/s",
      "goal region also requires speed <= this (0 = position only)", ParamRange::between(0, 100));
    v("check_spacing", check_spacing, "voxel",
      "sample spacing of the collision check (and of the returned path)",
      ParamRange::between(0.01, 1));
    v("guide_bias", guide_bias, "",
      "probability of sampling near the coarse geodesic path (0 = uniform in the box)",
      ParamRange::between(0, 1));
    v("guide_spread", guide_spread, "m", "half-width of the guided sampling box",
      ParamRange::atLeast(0));
    v("guide_route", guide_route, "",
      "guide along the exact voxel route (BFS on the planning map) instead of the coarse one");
    v("route_budget_share", route_budget_share, "",
      "share of the remaining front-end budget the exact voxel route search may take; if it "
      "does not finish (fine grids), the planner goes on without the route",
      ParamRange::between(0, 1));
    v("steer_prob", steer_prob, "",
      "probability that a control steers along the exact voxel route (0 = random only)",
      ParamRange::between(0, 1));
    v("steer_lookahead", steer_lookahead, "voxels",
      "route voxels ahead considered as the steering target", ParamRange::between(1, 1000));
    v("steer_tau", steer_tau, "s", "velocity-tracking time constant of the steering law",
      ParamRange::between(1e-3, 100));
    v("steer_min_speed", steer_min_speed, "m/s", "lowest sampled steering speed",
      ParamRange::between(0, 100));
    v("converge_iterations", converge_iterations, "",
      "after the first solution, stop when the best trajectory time has not improved by "
      "converge_rel within this many iterations (0 = use the whole budget)",
      ParamRange::between(0, 1e8));
    v("converge_rel", converge_rel, "",
      "relative improvement of the trajectory time that restarts the converge_time window",
      ParamRange::between(0, 1));
    v("guide_cells", guide_cells, "voxels", "cell size of the coarse geodesic guide",
      ParamRange::between(1, 64));
  }
  std::string validate() const;
};

class SstFrontEnd : public FrontEnd {
 public:
  std::string name() const override { return "sst"; }
  std::string configure(const std::string& yaml) override;
  std::string paramsYaml() const override;
  std::vector<ParamInfo> paramInfo() const override;
  Result<Path> plan(const Problem& problem, const StopCondition& stop) override;

  const SstParams& params() const { return params_; }
  void setParams(const SstParams& p) { params_ = p; }

 private:
  SstParams params_;
};

// Exact double-integrator motion under constant acceleration a for t seconds.
inline void doubleIntegrator(const Vec3& p, const Vec3& v, const Vec3& a, double t, Vec3* p_out,
                             Vec3* v_out) {
  *p_out = p + v * t + 0.5 * t * t * a;
  *v_out = v + a * t;
}

}  // namespace quadplan
