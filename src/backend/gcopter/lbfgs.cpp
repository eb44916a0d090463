#include "quadplan/backend/gcopter/lbfgs.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <vector>

namespace quadplan {
namespace gcopter {

const char* toString(MinimizerStatus s) {
  switch (s) {
    case MinimizerStatus::kConverged:
      return "converged";
    case MinimizerStatus::kMaxIterations:
      return "max_iterations";
    case MinimizerStatus::kLineSearchFailed:
      return "line_search_failed";
    case MinimizerStatus::kStopped:
      return "stopped";
    case MinimizerStatus::kNumericalFailure:
      return "numerical_failure";
  }
  return "unknown";
}

namespace {

bool gradientSmall(const Eigen::VectorXd& g, const Eigen::VectorXd& x, double tol) {
  return g.lpNorm<Eigen::Infinity>() <= tol * std::max(1.0, x.lpNorm<Eigen::Infinity>());
}

// Lewis & Overton (2013) weak-Wolfe bracketing: bisect after an Armijo failure, double
// (until bracketed) after a curvature failure. Returns true with x, f, g at the accepted
// step.
bool weakWolfe(const Objective& obj, const Eigen::VectorXd& x0, double f0, double g0d,
               const Eigen::VectorXd& d, double step, const MinimizerOptions& o, Eigen::VectorXd* x,
               double* f, Eigen::VectorXd* g, int* evals) {
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  for (int it = 0; it < o.max_line_search; ++it) {
    *x = x0 + step * d;
    *f = obj(*x, g);
    ++*evals;
    if (!std::isfinite(*f) || !g->allFinite() || *f > f0 + o.armijo * step * g0d) {
      hi = step;
    } else if (g->dot(d) < o.wolfe * g0d) {
      lo = step;
    } else {
      return true;
    }
    step = std::isfinite(hi) ? 0.5 * (lo + hi) : 2.0 * lo;
    if (std::isfinite(hi) && hi - lo < o.min_step) break;
  }
  return false;
}

}  // namespace

MinimizerReport minimizeLbfgs(const Objective& obj, Eigen::VectorXd* xp, const MinimizerOptions& o,
                              const StopCondition& stop) {
  MinimizerReport rep;
  Eigen::VectorXd& x = *xp;
  const int n = static_cast<int>(x.size());
  Eigen::VectorXd g(n), xn(n), gn(n), d(n), sv(n), yv(n);
  double f = obj(x, &g);
  rep.evaluations = 1;
  rep.cost = f;
  if (!std::isfinite(f) || !g.allFinite()) {
    rep.status = MinimizerStatus::kNumericalFailure;
    return rep;
  }
  if (gradientSmall(g, x, o.grad_tol)) {
    rep.status = MinimizerStatus::kConverged;
    return rep;
  }
  const int mem = std::max(1, o.memory);
  std::vector<Eigen::VectorXd> S(mem, Eigen::VectorXd(n)), Y(mem, Eigen::VectorXd(n));
  std::vector<double> rho(mem), alpha(mem);
  int stored = 0, head = 0;  // ring buffer: newest pair at (head - 1) mod mem
  std::deque<double> history{f};
  d = -g;
  double step = 1.0 / std::max(d.norm(), 1e-300);
  while (true) {
    if (stop.shouldStop()) {
      rep.status = MinimizerStatus::kStopped;
      break;
    }
    if (rep.iterations >= o.max_iterations) {
      rep.status = MinimizerStatus::kMaxIterations;
      break;
    }
    double g0d = g.dot(d);
    if (!(g0d < 0.0)) {  // not a descent direction (lost curvature): restart from -g
      stored = 0;
      d = -g;
      g0d = g.dot(d);
      step = 1.0 / std::max(d.norm(), 1e-300);
    }
    double fn = f;
    if (!weakWolfe(obj, x, f, g0d, d, step, o, &xn, &fn, &gn, &rep.evaluations)) {
      rep.status = MinimizerStatus::kLineSearchFailed;
      break;  // x, f stay at the last accepted point
    }
    ++rep.iterations;
    // Curvature pair; weak Wolfe guarantees y.s > 0, the check guards rounding.
    sv = xn - x;
    yv = gn - g;
    const double ys = yv.dot(sv);
    x.swap(xn);
    g.swap(gn);
    f = fn;
    rep.cost = f;
    if (ys > 1e-16 * yv.squaredNorm()) {
      S[head] = sv;
      Y[head] = yv;
      rho[head] = 1.0 / ys;
      head = (head + 1) % mem;
      stored = std::min(stored + 1, mem);
    }
    history.push_back(f);
    if (static_cast<int>(history.size()) > o.past) {
      const double old = history.front();
      history.pop_front();
      if ((old - f) / std::max(std::abs(f), 1.0) < o.rel_cost_tol) {
        rep.status = MinimizerStatus::kConverged;
        break;
      }
    }
    if (gradientSmall(g, x, o.grad_tol)) {
      rep.status = MinimizerStatus::kConverged;
      break;
    }
    // Two-loop recursion: d = -H g.
    d = -g;
    for (int c = 0; c < stored; ++c) {
      const int i = (head - 1 - c + mem) % mem;
      alpha[i] = rho[i] * S[i].dot(d);
      d -= alpha[i] * Y[i];
    }
    if (stored > 0) {
      const int last = (head - 1 + mem) % mem;
      d *= 1.0 / (rho[last] * Y[last].squaredNorm());
    }
    for (int c = stored - 1; c >= 0; --c) {
      const int i = (head - 1 - c + mem) % mem;
      const double beta = rho[i] * Y[i].dot(d);
      d += (alpha[i] - beta) * S[i];
    }
    step = stored > 0 ? 1.0 : 1.0 / std::max(d.norm(), 1e-300);
  }
  return rep;
}

}  // namespace gcopter
}  // namespace quadplan
