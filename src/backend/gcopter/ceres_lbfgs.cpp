// Ceres GradientProblemSolver behind the MinimizerOptions / MinimizerReport interface.
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/iteration_callback.h>

#include <cmath>

#include "quadplan/backend/gcopter/lbfgs.h"

namespace quadplan {
namespace gcopter {

namespace {

class Function : public ceres::FirstOrderFunction {
 public:
  Function(const Objective& f, int n, int* evals) : f_(f), n_(n), evals_(evals), x_(n), g_(n) {}
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    x_ = Eigen::Map<const Eigen::VectorXd>(parameters, n_);
    *cost = f_(x_, &g_);
    ++*evals_;
    if (gradient) Eigen::Map<Eigen::VectorXd>(gradient, n_) = g_;
    return std::isfinite(*cost) && g_.allFinite();
  }
  int NumParameters() const override { return n_; }

 private:
  const Objective& f_;
  int n_;
  int* evals_;
  mutable Eigen::VectorXd x_, g_;
};

class StopCallback : public ceres::IterationCallback {
 public:
  explicit StopCallback(const StopCondition& stop) : stop_(stop) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (stop_.shouldStop()) {
      stopped = true;
      return ceres::SOLVER_ABORT;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool stopped = false;

 private:
  const StopCondition& stop_;
};

}  // namespace

MinimizerReport minimizeCeres(const Objective& obj, Eigen::VectorXd* x, const MinimizerOptions& o,
                              const StopCondition& stop) {
  MinimizerReport rep;
  const int n = static_cast<int>(x->size());
  ceres::GradientProblem problem(new Function(obj, n, &rep.evaluations));
  StopCallback callback(stop);
  ceres::GradientProblemSolver::Options opt;
  opt.line_search_direction_type = ceres::LBFGS;
  opt.line_search_type = ceres::WOLFE;
  opt.max_lbfgs_rank = std::max(1, o.memory);
  opt.max_num_iterations = o.max_iterations;
  opt.function_tolerance = o.rel_cost_tol;
  opt.gradient_tolerance = o.grad_tol;
  opt.parameter_tolerance = 1e-12;
  opt.line_search_sufficient_function_decrease = o.armijo;
  opt.line_search_sufficient_curvature_decrease = o.wolfe;
  opt.max_num_line_search_step_size_iterations = o.max_line_search;
  opt.logging_type = ceres::SILENT;
  opt.minimizer_progress_to_stdout = false;
  opt.callbacks.push_back(&callback);
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(opt, problem, x->data(), &summary);
  rep.iterations = static_cast<int>(summary.iterations.size()) - 1;
  rep.cost = summary.final_cost;
  if (callback.stopped || stop.shouldStop()) {
    rep.status = MinimizerStatus::kStopped;
  } else if (summary.termination_type == ceres::CONVERGENCE) {
    rep.status = MinimizerStatus::kConverged;
  } else if (summary.termination_type == ceres::NO_CONVERGENCE) {
    rep.status = MinimizerStatus::kMaxIterations;
  } else if (!std::isfinite(summary.final_cost) || summary.iterations.empty()) {
    rep.status = MinimizerStatus::kNumericalFailure;
  } else {
    rep.status = MinimizerStatus::kLineSearchFailed;
  }
  return rep;
}

}  // namespace gcopter
}  // namespace quadplan
