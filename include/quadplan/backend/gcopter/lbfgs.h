// Unconstrained minimisers used by the GCOPTER back-end, behind one interface:
//  - minimizeLbfgs: hand-written L-BFGS (two-loop recursion) with the Lewis-Overton weak-Wolfe
//    bracketing line search (bisection / doubling; robust on functions whose gradient is
//    only piecewise smooth, such as the smoothed exact penalties used here);
//  - minimizeCeres: Ceres' GradientProblemSolver with LBFGS directions and its Wolfe line
//    search (Ceres is included only in the .cpp).
// Both stop on a relative cost decrease below `rel_cost_tol`, a small gradient, the iteration
// limit, or the StopCondition (deadline / cancel).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

#include "quadplan/core/stop_condition.h"

namespace quadplan {
namespace gcopter {

// f(x); writes the gradient into *grad (already sized like x).
using Objective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd* grad)>;

struct MinimizerOptions {
  int memory = 16;             // L-BFGS history length (Ceres: max_lbfgs_rank)
  int max_iterations = 5000;   // outer iterations
  double rel_cost_tol = 1e-5;  // stop when (f_{k-past} - f_k) / max(|f_k|, 1) < this
  int past = 3;                // window for the relative decrease (hand-written only)
  double grad_tol = 1e-8;      // stop when |g|_inf / max(1, |x|_inf) < this
  double armijo = 1e-4;        // sufficient decrease constant c1
  double wolfe = 0.9;          // curvature constant c2 (weak Wolfe)
  int max_line_search = 60;    // trial steps per line search
  double min_step = 1e-20;     // line search gives up below this bracket width
};

enum class MinimizerStatus {
  kConverged,  // relative cost decrease or gradient tolerance met
  kMaxIterations,
  kLineSearchFailed,  // no acceptable step (often at numerical convergence)
  kStopped,           // StopCondition fired
  kNumericalFailure,  // non-finite cost/gradient at the start point
};
const char* toString(MinimizerStatus s);

struct MinimizerReport {
  MinimizerStatus status = MinimizerStatus::kNumericalFailure;
  int iterations = 0;
  int evaluations = 0;
  double cost = 0.0;
};

MinimizerReport minimizeLbfgs(const Objective& f, Eigen::VectorXd* x, const MinimizerOptions& o,
                              const StopCondition& stop);
MinimizerReport minimizeCeres(const Objective& f, Eigen::VectorXd* x, const MinimizerOptions& o,
                              const StopCondition& stop);

}  // namespace gcopter
}  // namespace quadplan
