// The trajectory optimisation problem of the ALTRO-style back-end, stated once and shared by
// the iLQR/AL solver (solver.h) and the Ipopt reference (ipopt_reference.h):
//
//   min  sum_{k<N} 1/2 |x_k - xr_k|^2_Wx + 1/2 |u_k - u_h|^2_Wu  +  1/2 |x_N - xr_N|^2_WN
//   s.t. x_0 = start,  x_{k+1} = phi(x_k, u_k)                        (model.h, RK4)
//        f_min <= u_k <= f_max                                        (rotor thrust, vehicle)
//        A_j p_k <= b_j - m_kj             for the polytope j whose time window contains
//                                          t_k = k dt (k >= 1; see knotPolytopes()); m_kj =
//                                          corridor_margin, at a switch knot at most half
//                                          the reference's distance to the face, in the
//                                          first polytope on a face within 2 margins of the
//                                          start at most half the smaller of the start's
//                                          and the reference's distance to it
//        |v_k|^2 <= v_s^2 (optional), |w_k|^2 <= w_s^2, 1 - 2(qx^2 + qy^2) >= cos(tilt_s)
//        terminal: v_N = 0, w_N = 0, |p_N - goal|_inf <= goal_tolerance
// Norms |y|^2_W = y^T diag(W) y in the full 13 coordinates (the quaternion as a 4-vector
// against the hover attitude). xr_k: the front-end's timed reference sampled at t_k
// (position, velocity; identity attitude, zero rate; a reference without velocities gets
// smoothed ones from its positions, derivedVelocities()), u_h the hover input. N = ceil(T / dt)
// with T the reference duration: no time compression. w_s, tilt_s are the post-check's
// limits shrunk by limit_margin so the interpolated trajectory stays inside them; v_s =
// min(v_max, max((1 - limit_margin) v_max, v_ref / (1 - limit_margin))) keeps that headroom
// above the reference's top speed v_ref (problem.cpp).
// Constraint rows of a knot: equalities first (terminal only), then inequalities c <= 0.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "quadplan/backend/altro/model.h"
#include "quadplan/backend/backend.h"
#include "quadplan/check/trajectory_check.h"
#include "quadplan/core/params.h"

namespace quadplan {
namespace altro {

struct AltroParams {
  // --- discretisation and cost -----------------------------------------------------------
  double dt = 0.1;                // [s] knot spacing
  double weight_position = 1.0;   // [1/m^2] tracking of the reference position, per knot
  double weight_velocity = 0.1;   // [s^2/m^2] tracking of the reference velocity
  double weight_attitude = 1.0;   // [-] quaternion distance from the hover attitude
  double weight_body_rate = 0.1;  // [s^2/rad^2]
  double weight_input = 0.1;      // [1/N^2] rotor thrust distance from hover
  double weight_terminal = 100.0; // [-] multiplies the state weights at the last knot
  // --- constraints -------------------------------------------------------------------------
  bool speed_bound = true;        // |v| <= (1 - limit_margin) v_max at every knot
  double max_body_rate = 2.1;     // [rad/s] post-check limit (the pipeline's)
  double max_tilt = 1.05;         // [rad] post-check limit
  double limit_margin = 0.1;      // [-] the solver bounds speed, rate, tilt at (1 - m) limit
  double corridor_margin = 0.02;  // [m] half-spaces shrunk by this
  double goal_tolerance = 0.02;   // [m] terminal position box half-size
  // --- augmented Lagrangian ---------------------------------------------------------------
  double constraint_tol = 1e-6;   // max violation (constraint units) of a converged solve
  double acceptable_tol = 1e-4;   // a solve that ends above constraint_tol but below this is
                                  // still a success (stat "acceptable"), like Ipopt's level
  double penalty_initial = 10.0;  // mu_0
  double penalty_scaling = 10.0;  // mu <- phi mu after each outer iteration
  double penalty_max = 1e8;
  int max_outer_iterations = 12;
  // --- projected-Newton polish (solver.h) ----------------------------------------------------
  bool polish = true;                // project onto the active constraints at the end
  double polish_start_tol = 1e-3;    // AL violation at which the polish is tried
  double polish_active_margin = 1e-3;  // inequalities above -margin count as active
  int polish_iterations = 6;         // Gauss-Newton projection steps per try
  int polish_max_rows = 1500;        // more active rows than this: no polish (dense J J^T)
  // --- initial guess -----------------------------------------------------------------------
  bool tracking_guess = true;        // closed-loop tracking rollout (false: hover inputs)
  // A timed reference without velocities (JPS, RRT*: a polyline with time stamps) gets them
  // from its knot positions: central differences smoothed by a centred moving average over
  // this time (its corners turn into finite accelerations). 0: such a reference keeps zero
  // velocities (before this release; the tracker and the cost then pulled the vehicle
  // towards rest along the whole path).
  double reference_velocity_smoothing = 0.4;  // [s]
  // --- iLQR --------------------------------------------------------------------------------
  int max_inner_iterations = 60;    // per outer iteration
  int max_total_iterations = 400;   // iLQR iterations over all outer iterations
  double cost_tol = 1e-4;           // relative AL cost decrease that ends an inner solve
  double cost_tol_intermediate = 1e-4;  // the same for an outer iteration that starts with a
  double intermediate_violation = 1e-1;  // violation above this (solver.h); off by default
                                         // (= cost_tol): 1e-2 saves 1-2 iterations after JPS
                                         // and RRT* but costs 4-8 after MPL (docs/altro.md)
  double gradient_tol = 1e-5;       // expected decrease below this ends an inner solve
  // The first outer iteration (from the initial guess, zero multipliers) also ends its inner
  // solve after two accepted full steps when the next decrease extrapolated at their rate,
  // dJ^2 / dJ_prev, is below the cost_tol threshold: it saves the confirming iteration. Its
  // solution only seeds the multiplier update; in every outer iteration it cost iterations
  // (an unfinished last inner solve made the polish fail; docs/altro.md).
  bool extrapolated_stop_first_outer = true;
  double reg_initial = 1e-6;        // rho added to Quu
  double reg_min = 1e-8;
  double reg_max = 1e8;
  double reg_factor = 10.0;         // rho growth on failure (and shrink on success)
  double line_search_c1 = 1e-4;     // Armijo fraction of the expected decrease
  int line_search_steps = 10;       // step halvings before the step counts as failed
  // --- post-check ---------------------------------------------------------------------------
  // The shared sampler at a 2 ms step (its default is 1 ms), as GCOPTER's: the output is a
  // quintic per 0.1 s interval, so between two samples a face's violation a.p(t) - b exceeds
  // the larger sampled value by at most max|p''| dt^2 / 8 (< 2e-5 m at 2 ms for the
  // thrust-limited |p''| < 30 m/s^2, against corridor_tol 0.01 m), and the rate, tilt and
  // thrust move by at most their derivative times 1 ms between a point and its nearest sample.
  // The pipeline's validation stage re-checks every trajectory at 1 ms, so a reported success
  // is held to the same standard; this check was 15-20 % of the back-end's time.
  TrajectoryCheckParams check = [] {
    TrajectoryCheckParams c;
    c.sample_dt = 2e-3;
    return c;
  }();

  template <class V>
  void visit(V& v) {
    v("dt", dt, "s", "knot spacing", ParamRange::between(0.01, 1.0));
    v("weight_position", weight_position, "1/m^2", "reference position tracking weight",
      ParamRange::atLeast(0));
    v("weight_velocity", weight_velocity, "s^2/m^2", "reference velocity tracking weight",
      ParamRange::atLeast(0));
    v("weight_attitude", weight_attitude, "-", "quaternion distance from hover weight",
      ParamRange::atLeast(0));
    v("weight_body_rate", weight_body_rate, "s^2/rad^2", "body-rate weight",
      ParamRange::atLeast(0));
    v("weight_input", weight_input, "1/N^2", "rotor thrust distance from hover weight",
      ParamRange::greaterThan(0));
    v("weight_terminal", weight_terminal, "-", "multiplier of the state weights at the end",
      ParamRange::greaterThan(0));
    v("speed_bound", speed_bound, "-", "bound the speed at every knot");
    v("max_body_rate", max_body_rate, "rad/s", "maximum body-rate norm (post-check)",
      ParamRange::greaterThan(0));
    v("max_tilt", max_tilt, "rad", "maximum tilt (post-check)",
      ParamRange::between(0, M_PI / 2).exclusiveMin().exclusiveMax());
    v("limit_margin", limit_margin, "-", "solver bounds at (1 - margin) x the limits",
      ParamRange::between(0, 0.5).exclusiveMax());
    v("corridor_margin", corridor_margin, "m", "corridor half-spaces shrunk by this",
      ParamRange::atLeast(0));
    v("goal_tolerance", goal_tolerance, "m", "terminal position box half-size",
      ParamRange::greaterThan(0));
    v("constraint_tol", constraint_tol, "-", "max constraint violation at convergence",
      ParamRange::greaterThan(0));
    v("acceptable_tol", acceptable_tol, "-",
      "max violation still accepted when constraint_tol is not reached",
      ParamRange::greaterThan(0));
    v("penalty_initial", penalty_initial, "-", "initial AL penalty", ParamRange::greaterThan(0));
    v("penalty_scaling", penalty_scaling, "-", "AL penalty growth per outer iteration",
      ParamRange::greaterThan(1));
    v("penalty_max", penalty_max, "-", "AL penalty cap", ParamRange::greaterThan(0));
    v("max_outer_iterations", max_outer_iterations, "-", "AL outer iterations",
      ParamRange::between(1, 1000));
    v("polish", polish, "-", "projected-Newton polish onto the active constraints");
    v("polish_start_tol", polish_start_tol, "-", "AL violation at which the polish is tried",
      ParamRange::greaterThan(0));
    v("polish_active_margin", polish_active_margin, "-",
      "inequalities above -margin are active in the polish", ParamRange::atLeast(0));
    v("polish_iterations", polish_iterations, "-", "Gauss-Newton steps per polish",
      ParamRange::between(1, 100));
    v("polish_max_rows", polish_max_rows, "-", "largest active set the polish takes on",
      ParamRange::between(1, 100000));
    v("tracking_guess", tracking_guess, "-",
      "initial guess by a closed-loop tracking rollout (false: hover inputs)");
    v("reference_velocity_smoothing", reference_velocity_smoothing, "s",
      "moving-average window of the velocities derived for a reference without them (0: none)",
      ParamRange::atLeast(0));
    v("max_inner_iterations", max_inner_iterations, "-", "iLQR iterations per outer iteration",
      ParamRange::between(1, 10000));
    v("max_total_iterations", max_total_iterations, "-", "iLQR iterations in total",
      ParamRange::between(1, 100000));
    v("cost_tol", cost_tol, "-", "relative cost decrease ending an inner solve",
      ParamRange::greaterThan(0));
    v("cost_tol_intermediate", cost_tol_intermediate, "-",
      "cost_tol of outer iterations that start above intermediate_violation",
      ParamRange::greaterThan(0));
    v("intermediate_violation", intermediate_violation, "-",
      "violation above which an outer iteration uses cost_tol_intermediate",
      ParamRange::greaterThan(0));
    v("gradient_tol", gradient_tol, "-", "expected decrease ending an inner solve",
      ParamRange::greaterThan(0));
    v("extrapolated_stop_first_outer", extrapolated_stop_first_outer, "-",
      "first outer iteration: end the inner solve when the extrapolated next decrease is "
      "below cost_tol");
    v("reg_initial", reg_initial, "-", "initial iLQR regularisation", ParamRange::atLeast(0));
    v("reg_min", reg_min, "-", "smallest iLQR regularisation", ParamRange::atLeast(0));
    v("reg_max", reg_max, "-", "largest iLQR regularisation", ParamRange::greaterThan(0));
    v("reg_factor", reg_factor, "-", "regularisation growth on failure",
      ParamRange::greaterThan(1));
    v("line_search_c1", line_search_c1, "-", "Armijo fraction of the expected decrease",
      ParamRange::between(0, 1).exclusiveMax());
    v("line_search_steps", line_search_steps, "-", "step halvings per line search",
      ParamRange::between(1, 60));
    v("check", check, "", "post-check sampler");
  }
  std::string validate() const;
};

// Problem data for one BackEndInput (setup() once; then evaluated by the solvers).
class AltroProblem {
 public:
  // "" on success; otherwise why the input cannot be planned (bad input / infeasible).
  std::string setup(const BackEndInput& input, const AltroParams& params);
  // Direct construction for tests: reference states, per-knot polytopes (knots 0..N);
  // switch_knots (empty or N + 1 flags): the knots whose polytope is the intersection of two
  // consecutive ones (knotPolytopes()), where corridor_margin is relaxed (problem.cpp).
  std::string setupDirect(const VehicleModel& vehicle, const AltroParams& params,
                          const StateVec& start, const Vec3& goal,
                          std::vector<StateVec> reference, std::vector<Polytope> knot_polytopes,
                          double v_max, const std::vector<bool>& switch_knots = {});

  int N() const { return n_; }  // number of intervals; knots 0..N
  double dt() const { return params_.dt; }
  const QuadModel& model() const { return model_; }
  const AltroParams& params() const { return params_; }
  const StateVec& start() const { return start_; }
  const std::vector<StateVec>& reference() const { return ref_; }
  InputVec hoverInput() const { return model_.hoverInput(); }
  const Vec3& goal() const { return goal_; }

  // Stage cost of knot k < N (terminal cost for k == N, u ignored), gradient in the full
  // coordinates. The Hessian is diagonal: stateWeights(k), inputWeights().
  double cost(int k, const StateVec& x, const InputVec& u, StateVec* gx = nullptr,
              InputVec* gu = nullptr) const;
  const StateVec& stateWeights(int k) const { return k == n_ ? w_terminal_ : w_state_; }
  const InputVec& inputWeights() const { return w_input_; }

  int numEqualities(int k) const { return k == n_ ? 6 : 0; }
  int numConstraints(int k) const { return rows_[k]; }
  // Rows of knot k: values c (size numConstraints(k)) and optional Jacobians (preallocated by
  // the caller to numConstraints(k) x 13 / x 4; no allocation here).
  void constraints(int k, const StateVec& x, const InputVec& u, Eigen::VectorXd* c,
                   Eigen::MatrixXd* cx = nullptr, Eigen::MatrixXd* cu = nullptr) const;
  // The augmented-Lagrangian terms of knot k (solver.h) with multipliers lambda and penalties
  // mu: writes the row values to c and adds the AL gradient (y a, y = multiplier estimate) and
  // the Gauss-Newton Hessian (h a a^T, h = mu on active rows) to gx / gu / Hxx / Huu, in the
  // full coordinates. Uses the row structure instead of dense Jacobians: every row depends on
  // one block (thrust row: one rotor; face: position; speed: velocity; rate: body rate; tilt:
  // qx, qy; terminal: one coordinate), so Hxx stays block diagonal (p, q, v, w blocks) and there
  // is no state-input cross term. Returns the knot's AL value. No allocation. c_current: c
  // already holds the row values at (x, u) (the solver's accepted rollout computed them), so
  // they are not evaluated again.
  double addAlExpansion(int k, const StateVec& x, const InputVec& u,
                        const Eigen::VectorXd& lambda, const Eigen::VectorXd& mu,
                        Eigen::VectorXd* c, StateVec* gx, InputVec* gu, MatXX* Hxx,
                        MatUU* Huu, bool c_current = false) const;
  // max(|equality|, max(inequality, 0)) over all knots of a trajectory; optionally where.
  double maxViolation(const std::vector<StateVec>& X, const std::vector<InputVec>& U,
                      int* knot = nullptr, int* row = nullptr) const;
  // Sum of the stage and terminal costs.
  double totalCost(const std::vector<StateVec>& X, const std::vector<InputVec>& U) const;

 private:
  void finishSetup();
  AltroParams params_;
  QuadModel model_;
  int n_ = 0;
  StateVec start_ = StateVec::Zero();
  Vec3 goal_ = Vec3::Zero();
  std::vector<StateVec> ref_;          // N + 1
  std::vector<Polytope> polys_;        // per knot (faces of all its polytopes), N + 1
  std::vector<int> rows_;              // constraint rows per knot
  StateVec w_state_, w_terminal_;
  InputVec w_input_;
  double f_min_ = 0.0, f_max_ = 0.0;   // [N] per rotor
  double v_bound_ = 0.0, w_bound_ = 0.0, cos_tilt_ = 0.0;
};

// Velocities of knot positions p_0..p_N at spacing dt: central differences, zero at both ends
// (references start and end at rest), then a centred moving average over `window` seconds
// (shrunk at the ends). Used for references without velocities.
std::vector<Vec3> derivedVelocities(const std::vector<Vec3>& p, double dt, double window);

// For the input's corridor and the reference positions at the knots t_k = k dt (k = 0..N):
// the faces each knot must satisfy. Each knot lies in one polytope whose time window contains
// it, in corridor order; at each switch from polytope j to j + 1 one knot, the one in both time
// windows whose reference position is deepest inside both, gets their intersection, so each
// interval lies in one convex cell. Empty time windows: "" error (the corridor needs them).
// switch_knots (optional): true at the knots that got an intersection.
std::string knotPolytopes(const Corridor& corridor, int N, double dt,
                          const std::vector<Vec3>& reference, std::vector<Polytope>* out,
                          std::vector<bool>* switch_knots = nullptr);

}  // namespace altro
}  // namespace quadplan
