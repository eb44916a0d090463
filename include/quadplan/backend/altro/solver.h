// ALTRO-style solver (Howell, Jackson, Manchester 2019) for AltroProblem: iLQR on the
// augmented Lagrangian, with the dynamics kept exactly by rollouts.
//
// Augmented Lagrangian of one knot, rows c of problem.h, multipliers lambda, penalties mu:
//   equality:    lambda c + mu/2 c^2
//   inequality:  (max(0, lambda + mu c)^2 - lambda^2) / (2 mu)      (Powell-Hestenes-Rockafellar)
// both C^1, so the line search on the true AL cost is well defined. Outer update:
// lambda <- lambda + mu c (equality), max(0, lambda + mu c) (inequality); mu <- min(phi mu,
// mu_max); stop when the max violation <= constraint_tol.
//
// Inner iLQR in the 12-dim error state (model.h): Gauss-Newton expansion of the AL cost
// (the cost Hessian diag(W) and mu C^T C of the active rows, projected by E(x)), backward
// Riccati pass with rho I added to Quu; a failed Cholesky raises rho by reg_factor and
// restarts the pass, an accepted step lowers it. Forward pass u = ubar + alpha d + K (x (-) xbar)
// with alpha halved until the AL cost decrease reaches line_search_c1 of the expected one.
// All per-knot buffers are allocated in the constructor; the iterations do not allocate.
//
// Polish (the ALTRO paper's projected-Newton stage): once the AL violation is at most
// polish_start_tol, the trajectory is projected onto the active constraints by Gauss-Newton
// steps that keep the dynamics exact: inputs u_k = ubar_k + dv_k + K_k (x_k (-) xbar_k) with
// the last backward pass's gains (a stable closed loop, so the sensitivities stay bounded
// over hundreds of knots), the minimum-norm dv that zeroes the linearised active rows
// (equalities, and inequalities above -polish_active_margin) from the dense normal equations
// J J^T nu = -c (J: active rows x 4N, built row by row by the closed-loop adjoint), then a
// rollout. Repeated until the violation is at most constraint_tol; if it fails, the AL loop
// continues from the unpolished trajectory.
#pragma once

#include <string>
#include <vector>

#include "quadplan/backend/altro/problem.h"
#include "quadplan/core/stop_condition.h"

namespace quadplan {
namespace altro {

// Thread CPU time [s] per solver phase (profiling; the sum is about the solve time).
struct PhaseTimes {
  double initial_rollout = 0.0;  // rollout of the initial guess
  double dynamics = 0.0;         // RK4 Jacobians in the error state (iLQR iterations)
  double expansion = 0.0;        // cost and AL expansion
  double backward = 0.0;         // backward passes (incl. regularisation retries)
  double forward = 0.0;          // line-search rollouts and their AL costs
  double outer = 0.0;            // violation checks, multiplier and penalty updates
  double polish = 0.0;           // projected-Newton polish (incl. its linearisations)
};

struct SolveReport {
  bool converged = false;  // max violation <= constraint_tol (or acceptable_tol: `acceptable`)
  bool stopped = false;    // StopCondition fired
  bool numerical_failure = false;
  int iterations = 0;      // iLQR iterations in total
  int outer_iterations = 0;
  double cost = 0.0;       // problem cost (without AL terms)
  double violation = 0.0;  // max constraint violation
  double regularization = 0.0;
  int rollouts = 0;        // line-search rollouts (trial steps) in the iLQR iterations
  int polish_iterations = 0;  // Gauss-Newton projection steps that were accepted
  bool polished = false;      // the polish reached constraint_tol
  bool acceptable = false;    // converged at acceptable_tol only (constraint_tol not reached)
  PhaseTimes times;
  std::string message;
};

// Initial inputs from a closed-loop rollout of a cascaded tracking controller around the
// reference (position PD with the reference's acceleration as feedforward -> thrust direction
// -> attitude P -> body-rate P -> rotor thrusts by the inverse allocation, clamped to the
// rotor limits), at the solver's dt. The guess is hover inputs; this one starts the
// iLQR on a trajectory that already follows the reference, which saves most of the first AL
// outer iteration's iLQR iterations. Not finite (e.g. a diverging rollout): hover inputs.
std::vector<InputVec> trackingInitialGuess(const AltroProblem& problem);

class AlIlqrSolver {
 public:
  explicit AlIlqrSolver(const AltroProblem& problem);
  // Initial guess U0 (N inputs; rolled out from the start state).
  SolveReport solve(const std::vector<InputVec>& U0, const StopCondition& stop);
  const std::vector<StateVec>& states() const { return X_; }
  const std::vector<InputVec>& inputs() const { return U_; }

 private:
  // Into Xn_, Un_ (with jacobians: also the error-state Jacobians at Xn_, Un_ into Aen_,
  // Ben_, which share the RK4 stages with the step); returns the AL cost (inf if not finite).
  double rollout(double alpha, bool jacobians);
  void acceptRollout(bool with_jacobians);  // Xn_, Un_ (and Aen_, Ben_) become X_, U_
  double alCost(const std::vector<StateVec>& X, const std::vector<InputVec>& U);
  void linearizeDynamics();      // Ae_, Be_ at X_, U_ (unless jacobians_current_)
  void linearize(PhaseTimes* times);  // Jacobians and expansions at X_, U_
  bool backwardPass(double rho, double* dv1, double* dv2);
  double knotAl(int k, const Eigen::VectorXd& c) const;
  // Projection onto the active constraints (see above); true if the violation reached tol.
  bool polish(double tol, SolveReport* rep);

  const AltroProblem& prob_;
  int N_;
  std::vector<StateVec> X_, Xn_;
  std::vector<InputVec> U_, Un_;
  std::vector<MatEE> Ae_, Aen_;
  std::vector<MatUE> Be_t_;  // B_e^T
  std::vector<MatEU> Be_, Ben_;
  // Ae_, Be_ belong to X_, U_: the accepted rollout computed them (an accepted first
  // line-search trial, i.e. most steps, needs no separate linearisation; the polish and the
  // next outer iteration reuse them).
  bool jacobians_current_ = false;
  // c_ holds the row values at X_, U_: the AL cost of the accepted rollout (or of X_ after a
  // multiplier update) computed them, so the expansion does not evaluate them again.
  bool constraints_current_ = false;
  std::vector<Eigen::Matrix<double, kNu, kNe>> K_;
  std::vector<InputVec> d_;
  // Per-knot AL expansion: gradient and GN Hessian in error coordinates.
  std::vector<ErrVec> lx_;
  std::vector<InputVec> lu_;
  std::vector<MatEE> lxx_;
  std::vector<MatUU> luu_;
  std::vector<Eigen::VectorXd> c_, lambda_, mu_;
  std::vector<Eigen::MatrixXd> cx_, cu_;
};

}  // namespace altro
}  // namespace quadplan
