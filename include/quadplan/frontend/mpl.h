// Motion-primitive lattice search ("mpl", after Liu et al., IROS 2017): A* over the implicit
// lattice of states reached by constant-input primitives from the start state.
//
//  * Inputs: per axis {-u, ..., 0, ..., u} in 2 n + 1 levels (n = input_levels; n = 1 gives
//    {-u, 0, u}), u = u_xy on x, y and u_z on z; acceleration inputs (double integrator,
//    state p, v) or jerk inputs (triple integrator, state p, v, a), each held for
//    primitive_duration. Propagation is closed form (primitives.h). With acceleration inputs,
//    grid inputs whose norm exceeds a_max (a norm bound) are scaled onto the a_max ball.
//  * Edge cost: integral of |u|^2 + rho * T, i.e. (|u|^2 + rho) T.
//  * Heuristic: rho * the larger of the minimum time to the goal ball (primitives.h
//    minTimeToGoal, per-axis double-integrator bound with the norm limits, admissible) and the
//    coarse geodesic distance to the goal at v_max (geodesic_guide.h, near-admissible; states
//    it marks unreachable are dropped); times heuristic_weight.
//  * Validity: every primitive is checked along the curve at <= check_spacing voxels
//    (checkSegment: chords free on the inflated map, |v| <= v_max, |a| <= a_max of
//    Problem::limits, plus the optional per-axis vertical bounds).
//  * Goal: the path ends at rest within Problem::goal_tolerance: a popped lattice state at
//    rest within the tolerance is a goal; from a state within tolerance + goal_reach a
//    terminal quintic to rest (stopManeuver: at the goal, else at its natural stopping point
//    inside the ball) is added as an edge to a goal node (cost: its effort + rho T), so A* stays
//    A* with the terminal edges.
//  * Start state: position, velocity and (jerk inputs) acceleration are the initial state; with
//    acceleration inputs the acceleration is the input, so it jumps at t = 0 from
//    Problem::start.acc (reported as the first point) to the first primitive's input.
//  * Route stage: if both lattices fail (primary_expansions / fallback_expansions), straight
//    rest-to-rest moves along the exact voxel route (constant inputs: accelerate, cruise,
//    brake; jerk inputs: the rest-to-rest quintic), checked like every primitive.
//  * Output: timed Path sampled every output_dt along the chosen primitives (positions,
//    velocities, accelerations, times from 0), refined where a chord would cut an occupied
//    voxel (sampleSegments).
//
// Stats: "time" [s], "expansions", "primitives_checked", "collision_checks" (chords),
// "lattice_states", "cost" (search cost), "duration" [s] (path time), "terminal_attempts";
// after the route stage also "route_stage" (1), "route_moves", "route_moves_rejected".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "quadplan/frontend/frontend.h"

namespace quadplan {

struct MplParams {
  std::string control = "acceleration";  // acceleration | jerk
  double u_xy = 2.0;                      // [m/s^2 | m/s^3] input bound on x and y
  double u_z = 1.0;                       // [m/s^2 | m/s^3] input bound on z
  int64_t input_levels = 1;               // n: 2n+1 inputs per axis
  double primitive_duration = 1.0;        // [s]
  double fallback_duration = 0.5;  // [s] searched again with this if the lattice is exhausted; 0 = off
  double rho = 300.0;                     // [cost/s] time weight against effort
  // >= 1 inflates the heuristic (weighted A*: cost <= w x optimal). 5: 7/10 mazes and 5/10
  // obstacle maps in 0.2 s vs 2/10 and 3/10 at 2 (bench_kinodynamic, before the fallback).
  double heuristic_weight = 5.0;
  int64_t max_expansions = 20000;         // lattice states expanded before giving up
  // Expansions of the primary lattice before the fallback lattice is searched (0 = only when
  // exhausted): on obstacle maps the primary lattice used the whole budget in thin free shells.
  int64_t primary_expansions = 3000;
  double v_max_z = 0.0;                   // [m/s] extra vertical speed bound, 0 = none
  double a_max_z = 0.0;                   // [m/s^2] extra vertical acceleration bound, 0 = none
  double check_spacing = 1.0;             // [voxels] sample spacing along primitives (chords exact)
  double output_dt = 0.1;                 // [s] output sample spacing
  double goal_reach = 2.0;  // [m] try the stop manoeuvre within tolerance + this of the goal
  std::vector<double> stop_durations = {0.5, 1.0, 1.5, 2.0, 3.0, 4.0};  // [s] tried in order
  double state_resolution = 1e-6;  // [m, m/s, m/s^2] lattice states closer are merged
  // Voxels per cell of the coarse geodesic guide (geodesic_guide.h): the heuristic is the max
  // of the minimum-time bound and the corridor distance at v_max; 0 = Euclidean only.
  int64_t guide_cells = 4;
  // Also bound the heuristic by the exact voxel route (geodesic_guide.h VoxelRoute: face steps
  // over the free voxels of the planning map, / sqrt 3 so that it stays a lower bound of the
  // Euclidean length): states in pockets cut off from the goal are dropped exactly, and where
  // the coarse guide opens a gap that the fine map closes the detour counts. On 50 + 50 maps:
  // obstacles 70 % vs 64-66 % without, mazes 88 % either way, median 46 / 53 ms vs 20 / 49 ms.
  bool route_heuristic = true;
  // Route stage (mpl.cpp routeStage, needs route_heuristic): after this many expansions of the
  // last lattice (0 = only when it is exhausted), straight rest-to-rest moves along the exact
  // voxel route, each to the farthest of the next route_hops route voxels a straight segment
  // reaches (0 = no stage). 1000: 100 / 100 % of 50 + 50 maps vs 92 / 100 % at 2000 (mazes
  // whose fallback lattice spent the budget on terminal attempts before 2000 expansions).
  int64_t fallback_expansions = 1000;
  int64_t route_hops = 20;
  // [1] share of the front-end budget the lattices may use before the route stage (under a
  // deadline): a maze's primary lattice once took ~0.15 s for its 3000 expansions.
  double lattice_budget_share = 0.5;
  // [1] the exact voxel route's search may take this share of the remaining budget (it is one
  // pass over the map; at 5 cm voxels it took the whole 0.2 s); past it, no route.
  double route_budget_share = 0.25;

  template <class V>
  void visit(V& v) {
    v("control", control, "", "primitive input: acceleration | jerk");
    v("u_xy", u_xy, "m/s^2|m/s^3", "input bound on x and y", ParamRange::greaterThan(0));
    v("u_z", u_z, "m/s^2|m/s^3", "input bound on z", ParamRange::atLeast(0));
    v("input_levels", input_levels, "", "n: inputs per axis are {-u..u} in 2n+1 levels",
      ParamRange::between(1, 4));
    v("primitive_duration", primitive_duration, "s", "duration of every primitive",
      ParamRange::between(0, 10).exclusiveMin());
    v("fallback_duration", fallback_duration, "s",
      "primitive duration of a second search when the first lattice is exhausted (0 = none)",
      ParamRange::between(0, 10));
    v("primary_expansions", primary_expansions, "",
      "expansions of the primary lattice before the fallback one is searched (0 = when exhausted)",
      ParamRange::between(0, 1e9));
    v("rho", rho, "1/s", "time weight: cost = integral |u|^2 + rho T", ParamRange::atLeast(0));
    v("heuristic_weight", heuristic_weight, "", "heuristic inflation (1 = admissible A*)",
      ParamRange::between(1, 100));
    v("max_expansions", max_expansions, "", "expansion limit", ParamRange::between(1, 1e9));
    v("v_max_z", v_max_z, "m/s", "vertical speed bound (0 = only Problem::limits)",
      ParamRange::atLeast(0));
    v("a_max_z", a_max_z, "m/s^2", "vertical acceleration bound (0 = only Problem::limits)",
      ParamRange::atLeast(0));
    v("check_spacing", check_spacing, "voxels", "collision/limit sample spacing along the curve",
      ParamRange::between(0.05, 1));
    v("output_dt", output_dt, "s", "time between output samples",
      ParamRange::between(0, 10).exclusiveMin());
    v("goal_reach", goal_reach, "m",
      "try the terminal stop manoeuvre from states within goal_tolerance + this",
      ParamRange::atLeast(0));
    v("stop_durations", stop_durations, "s", "terminal manoeuvre durations, tried in order",
      ParamRange::greaterThan(0));
    v("state_resolution", state_resolution, "", "lattice state merge resolution",
      ParamRange::greaterThan(0));
    v("guide_cells", guide_cells, "voxels",
      "cell size of the coarse geodesic heuristic (0 = Euclidean minimum time only)",
      ParamRange::between(0, 64));
    v("route_heuristic", route_heuristic, "",
      "also bound the heuristic by the exact voxel route to the goal (drops cut-off states)");
    v("fallback_expansions", fallback_expansions, "",
      "expansions of the last lattice before the route stage (0 = when it is exhausted)",
      ParamRange::between(0, 1e9));
    v("route_hops", route_hops, "voxels",
      "route stage: farthest route voxel ahead of a rest-to-rest move (0 = no route stage)",
      ParamRange::between(0, 1000));
    v("lattice_budget_share", lattice_budget_share, "",
      "share of the front-end budget the lattices may use before the route stage",
      ParamRange::between(0, 1));
    v("route_budget_share", route_budget_share, "",
      "share of the remaining front-end budget the exact voxel route search may take; if it "
      "does not finish (fine grids), the planner goes on without the route",
      ParamRange::between(0, 1));
  }
  std::string validate() const;
};

class MplFrontEnd : public FrontEnd {
 public:
  std::string name() const override { return "mpl"; }
  std::string configure(const std::string& yaml) override;
  std::string paramsYaml() const override;
  std::vector<ParamInfo> paramInfo() const override;
  Result<Path> plan(const Problem& problem, const StopCondition& stop) override;

  const MplParams& params() const { return params_; }
  void setParams(const MplParams& p) { params_ = p; }

 private:
  MplParams params_;
};

}  // namespace quadplan
