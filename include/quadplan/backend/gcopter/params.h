// Parameters of the GCOPTER-style back-end (defaults: GUIDE §5, Wang et al. T-RO 2022).
// Section `gcopter` of config/pipeline.yaml.
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "quadplan/check/trajectory_check.h"
#include "quadplan/core/params.h"

namespace quadplan {
namespace gcopter {

struct GcopterParams {
  // --- cost -------------------------------------------------------------------------------
  double time_weight = 20.0;        // rho [1/s]: cost of one second of flight
  int samples_per_piece = 16;       // K: quadrature intervals per piece for the penalties
  double smoothing = 1e-2;          // mu of the C^2 smoothed exact penalty (violation units)
  double weight_corridor = 1e4;     // [1/(m s)]
  double weight_speed = 1e4;        // [s/m^2]
  double weight_thrust = 1e5;       // [1/(N s)]
  double weight_body_rate = 1e4;    // [s]
  double weight_tilt = 1e4;         // [1/s]
  double sphere_norm_weight = 1.0;  // keeps |xi| ~ 1 (the waypoint map ignores |xi|)
  // Pieces per polytope: 1 + floor(initial path length inside it / max_piece_length);
  // infinity = exactly one piece per polytope (public GCOPTER's setting).
  double max_piece_length = std::numeric_limits<double>::infinity();  // [m]
  // --- limits (v_max from BackEndInput::limits; thrust range and mass from its vehicle) ------
  // Planning floor on the collective thrust: 2 N keeps it well away from free fall, where the
  // attitude is undefined (the vehicle's own minimum, 4 k_f rpm_min^2, is ~0.24 N); the
  // effective minimum is the larger of the two. The maximum is the vehicle's 4 k_f rpm_max^2.
  double min_thrust = 2.0;     // [N]
  double max_body_rate = 2.1;  // [rad/s]
  double max_tilt = 1.05;      // [rad]
  // --- optimiser --------------------------------------------------------------------------
  std::string optimizer = "lbfgs";  // "lbfgs" (hand-written, Lewis-Overton) or "ceres"
  // 4e-4 (was 2e-4, 1e-4, 5e-5, 1e-5 before that). Together with init_rel_cost_tol 1e-3,
  // paired on the same front-end paths (bench_gcopter --maps 30 --compare, mazes and obstacle
  // maps after JPS, RRT*, MPL, SST, dispersion): back-end CPU x0.68-0.88 per map (median),
  // median cost -0.4 % ... +0.4 % per row, the same successes, every success valid. The
  // authors ran 1e-5 (GUIDE §5) with the same test (relative decrease over `past` iterations).
  double rel_cost_tol = 4e-4;       // relative cost decrease that counts as converged
  int max_iterations = 5000;        // per optimisation attempt
  // 16 (was 32): the two-loop recursion was a sixth to a quarter of the back-end's time; on
  // the generated maps 8 % more evaluations on mazes, 9 % fewer on obstacle maps
  // (bench_gcopter --maps 10, medians 70 / 157 against 65 / 172).
  int lbfgs_memory = 16;            // L-BFGS history length
  int lbfgs_past = 3;               // relative decrease measured over this many iterations
  // --- initial guess ----------------------------------------------------------------------
  double init_speed_ratio = 0.5;        // initial durations = distance / (ratio * v_max)
  double init_min_duration = 0.5;       // [s] floor on initial piece durations (tiny pieces
                                        // start very stiff: energy ~ T^-5)
  // 1e-3 (was 1e-6): the shortest path only seeds the waypoints and the pruning; a path
  // within 0.1 % of the shortest changed the median final cost by -0.7 % ... +0.3 % and made
  // the back-end x0.78-0.97 (same pairing as rel_cost_tol, alone).
  double init_rel_cost_tol = 1e-3;      // shortest-path optimisation tolerance
  // L-BFGS history of the shortest-path and waypoint-inversion problems: smooth and cheap to
  // evaluate, so the two-loop recursion of a 32-pair history was most of their time.
  int init_lbfgs_memory = 8;
  double init_length_smoothing = 1e-3;  // [m] sqrt(|d|^2 + eps^2) in the path length
  // --- geometry ---------------------------------------------------------------------------
  double vertex_tol = 1e-9;       // [m] half-space tolerance of vertex enumeration
  double bounding_margin = 20.0;  // [m] box around start/goal/path closing open polytopes
  double endpoint_tol = 1e-3;     // [m] start/goal may lie this far outside their polytope
  // Drop a polytope that the initial shortest path crosses for less than this if its
  // neighbours overlap (conservative: the usable corridor only shrinks); 0 disables.
  double prune_length = 0.1;  // [m]
  // --- post-check and retries -------------------------------------------------------------
  // Independent sampler (tolerances stated there) at a 2 ms step (the shared default is 1 ms):
  // between two samples a face's violation a.p(t) - b exceeds the larger sampled value by at
  // most |p''| dt^2 / 8 (< 1e-4 m at 2 ms for any thrust-limited acceleration, against
  // corridor_tol 0.01 m), and consecutive samples are <= 6 mm apart at v_max 3 m/s. The
  // pipeline's validation stage re-checks every trajectory at the `check` step and verify
  // bounds the clearance continuously, so a reported success is held to the same standard;
  // this check decides the back-end's retries and was 40 % of its time on mazes.
  TrajectoryCheckParams check = [] {
    TrajectoryCheckParams c;
    c.sample_dt = 2e-3;
    return c;
  }();
  int max_retries = 2;                // re-optimise with heavier penalties after a failed check
  double retry_weight_factor = 10.0;  // penalty weights are multiplied by this per retry
  // If every retry fails, rebuild once with max_piece_length = retry_piece_length (if that is
  // shorter) and retry again: splitting adds the freedom that weights cannot.
  double retry_piece_length = 2.0;  // [m]

  template <class V>
  void visit(V& v) {
    v("time_weight", time_weight, "1/s", "rho: weight of total duration",
      ParamRange::atLeast(0));
    v("samples_per_piece", samples_per_piece, "-", "K: penalty quadrature intervals per piece",
      ParamRange::between(1, 1000));
    v("smoothing", smoothing, "-", "mu of the C2 smoothed exact penalty",
      ParamRange::greaterThan(0));
    v("weight_corridor", weight_corridor, "-", "corridor penalty weight",
      ParamRange::atLeast(0));
    v("weight_speed", weight_speed, "-", "speed penalty weight",
      ParamRange::atLeast(0));
    v("weight_thrust", weight_thrust, "-", "thrust penalty weight",
      ParamRange::atLeast(0));
    v("weight_body_rate", weight_body_rate, "-", "body-rate penalty weight",
      ParamRange::atLeast(0));
    v("weight_tilt", weight_tilt, "-", "tilt penalty weight",
      ParamRange::atLeast(0));
    v("sphere_norm_weight", sphere_norm_weight, "-", "weight of (|xi|^2 - 1)^2",
      ParamRange::atLeast(0));
    v("max_piece_length", max_piece_length, "m", "split polytopes into pieces of this length",
      ParamRange::greaterThan(0).orInfinity());
    v("min_thrust", min_thrust, "N", "planning floor on the collective thrust",
      ParamRange::atLeast(0));
    v("max_body_rate", max_body_rate, "rad/s", "maximum body-rate norm",
      ParamRange::greaterThan(0));
    v("max_tilt", max_tilt, "rad", "maximum tilt angle",
      ParamRange::between(0, M_PI).exclusiveMin().exclusiveMax());
    v("optimizer", optimizer, "-", "lbfgs (hand-written) or ceres");
    v("rel_cost_tol", rel_cost_tol, "-", "relative cost tolerance",
      ParamRange::greaterThan(0));
    v("max_iterations", max_iterations, "-", "iteration limit per attempt",
      ParamRange::between(1, 1e6));
    v("lbfgs_memory", lbfgs_memory, "-", "L-BFGS history length",
      ParamRange::between(1, 1000));
    v("lbfgs_past", lbfgs_past, "-", "window of the relative cost decrease test",
      ParamRange::between(1, 1000));
    v("init_speed_ratio", init_speed_ratio, "-", "initial durations from distance/(r v_max)",
      ParamRange::greaterThan(0));
    v("init_min_duration", init_min_duration, "s", "floor on initial piece durations",
      ParamRange::greaterThan(0));
    v("init_rel_cost_tol", init_rel_cost_tol, "-", "shortest-path init tolerance",
      ParamRange::greaterThan(0));
    v("init_lbfgs_memory", init_lbfgs_memory, "-", "L-BFGS history of the initial-guess problems",
      ParamRange::between(1, 1000));
    v("init_length_smoothing", init_length_smoothing, "m", "smoothing of segment lengths",
      ParamRange::greaterThan(0));
    v("vertex_tol", vertex_tol, "m", "vertex enumeration tolerance",
      ParamRange::greaterThan(0));
    v("bounding_margin", bounding_margin, "m", "box closing unbounded polytopes",
      ParamRange::greaterThan(0));
    v("endpoint_tol", endpoint_tol, "m", "start/goal allowed outside their polytope",
      ParamRange::atLeast(0));
    v("prune_length", prune_length, "m", "drop polytopes the initial path crosses for less",
      ParamRange::atLeast(0));
    v("check", check, "", "post-check sampler");
    v("max_retries", max_retries, "-", "re-optimisations with heavier penalties",
      ParamRange::between(0, 100));
    v("retry_weight_factor", retry_weight_factor, "-", "penalty weight multiplier per retry",
      ParamRange::atLeast(1));
    v("retry_piece_length", retry_piece_length, "m", "max_piece_length of the fallback stage",
      ParamRange::greaterThan(0).orInfinity());
  }
  std::string validate() const;
};

}  // namespace gcopter
}  // namespace quadplan
