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

// Minimiser of the cubic through (a, fa, da) and (b, fb, db) (function value and
// directional derivative at two steps; Nocedal & Wright eq. 3.59); NaN if the cubic has no
// minimiser.
double cubicMinimizer(double a, double fa, double da, double b, double fb, double db) {
  const double d1 = da + db - 3.0 * (fa - fb) / (a - b);
  const double disc = d1 * d1 - da * db;
  if (!(disc >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double d2 = std::copysign(std::sqrt(disc), b - a);
  const double den = db - da + 2.0 * d2;
  if (den == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return b - (b - a) * (db + d2 - d1) / den;
}

// Lewis & Overton (2013) weak-Wolfe bracketing: shrink the bracket after an Armijo failure,
// grow the step (until bracketed) after a curvature failure. The next trial is the cubic
// fitted to the two bracket ends' values and slopes, safeguarded to the middle 80 % of the
// bracket (to [2, 8] x the step while unbracketed); plain bisection / doubling when the fit
// is unusable (a non-finite end). On the product's maps the fit needs about half the trial
// steps of pure bisection / doubling, whose line searches took up to 12 evaluations.
// Returns true with x, f, g at the accepted step.
bool weakWolfe(const Objective& obj, const Eigen::VectorXd& x0, double f0, double g0d,
               const Eigen::VectorXd& d, double step, const MinimizerOptions& o, Eigen::VectorXd* x,
               double* f, Eigen::VectorXd* g, int* evals) {
  const double inf = std::numeric_limits<double>::infinity();
  double lo = 0.0, hi = inf;
  double f_lo = f0, d_lo = g0d, f_hi = inf, d_hi = inf;
  int last_side = 0, same_side = 0;  // +1: the trial became hi, -1: lo
  for (int it = 0; it < o.max_line_search; ++it) {
    *x = x0 + step * d;
    *f = obj(*x, g);
    ++*evals;
    const bool finite = std::isfinite(*f) && g->allFinite();
    const double dd = finite ? g->dot(d) : inf;
    const int side = !finite || *f > f0 + o.armijo * step * g0d ? 1 : -1;
    same_side = side == last_side ? same_side + 1 : 0;
    last_side = side;
    if (side > 0) {
      hi = step;
      f_hi = finite ? *f : inf;
      d_hi = dd;
    } else if (dd < o.wolfe * g0d) {
      lo = step;
      f_lo = *f;
      d_lo = dd;
    } else {
      return true;
    }
    if (std::isfinite(hi)) {
      if (hi - lo < o.min_step) break;
      const double w = hi - lo;
      double t = std::isfinite(f_hi) && std::isfinite(d_hi)
                     ? cubicMinimizer(lo, f_lo, d_lo, hi, f_hi, d_hi)
                     : std::numeric_limits<double>::quiet_NaN();
      // A third trial in a row on the same side: the cubic is a poor model here (a penalty
      // kink), bisect.
      if (!std::isfinite(t) || same_side >= 2) t = lo + 0.5 * w;
      step = std::min(std::max(t, lo + 0.1 * w), hi - 0.1 * w);
    } else {
      // Extrapolate from the start and the curvature-failing step.
      double t = cubicMinimizer(0.0, f0, g0d, lo, f_lo, d_lo);
      if (!std::isfinite(t)) t = 2.0 * lo;
      step = std::min(std::max(t, 2.0 * lo), 8.0 * lo);
    }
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
