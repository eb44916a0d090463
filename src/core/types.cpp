#include "quadplan/core/limits.h"
#include "quadplan/core/types.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadplan {

std::string DynamicLimits::validate() const { return checkRanges(*this); }

Polytope intersect(const Polytope& a, const Polytope& b) {
  Polytope out;
  out.A.resize(a.numFaces() + b.numFaces(), 3);
  out.b.resize(a.numFaces() + b.numFaces());
  if (a.numFaces()) {
    out.A.topRows(a.numFaces()) = a.A;
    out.b.head(a.numFaces()) = a.b;
  }
  if (b.numFaces()) {
    out.A.bottomRows(b.numFaces()) = b.A;
    out.b.tail(b.numFaces()) = b.b;
  }
  return out;
}

double Path::length() const {
  double len = 0.0;
  for (size_t i = 1; i < positions.size(); ++i) len += (positions[i] - positions[i - 1]).norm();
  return len;
}

bool Polytope::addHalfspace(const Vec3& n, double c) {
  const double norm = n.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return false;
  const int m = numFaces();
  A.conservativeResize(m + 1, 3);
  b.conservativeResize(m + 1);
  A.row(m) = (n / norm).transpose();
  b(m) = c / norm;
  return true;
}

double Polytope::violation(const Vec3& x) const {
  if (numFaces() == 0) return -std::numeric_limits<double>::infinity();
  return (A * x - b).maxCoeff();
}

Polytope Polytope::fromBox(const Box& box) {
  Polytope p;
  for (int a = 0; a < 3; ++a) {
    Vec3 n = Vec3::Zero();
    n(a) = 1.0;
    p.addHalfspace(n, box.hi(a));
    p.addHalfspace(-n, -box.lo(a));
  }
  return p;
}

Trajectory::Trajectory(std::vector<double> durations, std::vector<Coeffs> coeffs)
    : durations_(std::move(durations)), coeffs_(std::move(coeffs)) {
  ends_.reserve(durations_.size());
  double end = 0.0;
  for (double d : durations_) ends_.push_back(end += d);
}

Trajectory::Coeffs hermiteQuintic(const Vec3& p0, const Vec3& v0, const Vec3& a0, const Vec3& p1,
                                  const Vec3& v1, const Vec3& a1, double T) {
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  Trajectory::Coeffs c(3, 6);
  c.col(0) = p0;
  c.col(1) = v0;
  c.col(2) = 0.5 * a0;
  c.col(3) = (20 * (p1 - p0) - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T2) / (2 * T3);
  c.col(4) = (30 * (p0 - p1) + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T2) / (2 * T4);
  c.col(5) = (12 * (p1 - p0) - 6 * (v1 + v0) * T - (a0 - a1) * T2) / (2 * T5);
  return c;
}

std::string KnotSequence::validate() const {
  const size_t n = positions.size();
  if (!(dt > 0.0) || !std::isfinite(dt)) return "knots: dt must be positive";
  if (n < 2) return "knots: need at least 2 knots";
  if (velocities.size() != n || accelerations.size() != n)
    return "knots: positions, velocities and accelerations must have the same length";
  if ((!attitudes.empty() && attitudes.size() != n) || (!body_rates.empty() && body_rates.size() != n))
    return "knots: attitudes and body rates must be empty or one per knot";
  if (!rotor_thrusts.empty() && rotor_thrusts.size() != n - 1)
    return "knots: rotor thrusts must be empty or one per step (knots - 1)";
  for (size_t k = 0; k < n; ++k)
    if (!positions[k].allFinite() || !velocities[k].allFinite() || !accelerations[k].allFinite() ||
        (!attitudes.empty() && !attitudes[k].coeffs().allFinite()) ||
        (!body_rates.empty() && !body_rates[k].allFinite()))
      return "knots: non-finite state at knot " + std::to_string(k);
  for (const auto& u : rotor_thrusts)
    if (!u.allFinite()) return "knots: non-finite rotor thrust";
  return "";
}

Result<Trajectory> Trajectory::fromKnots(KnotSequence knots) {
  const std::string err = knots.validate();
  if (!err.empty()) return Result<Trajectory>::failure(Status::kInvalidInput, err);
  std::vector<double> durations(knots.size() - 1, knots.dt);
  std::vector<Coeffs> coeffs;
  for (size_t k = 0; k + 1 < knots.size(); ++k)
    coeffs.push_back(hermiteQuintic(knots.positions[k], knots.velocities[k],
                                    knots.accelerations[k], knots.positions[k + 1],
                                    knots.velocities[k + 1], knots.accelerations[k + 1], knots.dt));
  Trajectory t(std::move(durations), std::move(coeffs));
  t.knots_ = std::make_shared<const KnotSequence>(std::move(knots));
  return Result<Trajectory>::success(t);
}

namespace {
// d-th derivative of sum_k c_k tau^k.
Vec3 evalPiece(const Trajectory::Coeffs& c, double tau, int d) {
  Vec3 out = Vec3::Zero();
  const int n = static_cast<int>(c.cols());
  double pw = 1.0;
  for (int k = d; k < n; ++k) {
    double factor = 1.0;
    for (int j = 0; j < d; ++j) factor *= static_cast<double>(k - j);
    out += factor * pw * c.col(k);
    pw *= tau;
  }
  return out;
}
}  // namespace

TrajectorySample Trajectory::sample(double t) const {
  TrajectorySample s;
  s.t = t;
  if (durations_.empty()) {
    s.pos = s.vel = s.acc = s.jerk = s.snap = Vec3::Zero();
    return s;
  }
  double tau = 0.0;
  const Coeffs& c = coeffs_[pieceAt(t, &tau)];
  s.pos = evalPiece(c, tau, 0);
  s.vel = evalPiece(c, tau, 1);
  s.acc = evalPiece(c, tau, 2);
  s.jerk = evalPiece(c, tau, 3);
  s.snap = evalPiece(c, tau, 4);
  if (!knots_) return s;
  const KnotSequence& k = *knots_;
  const double u = std::clamp(t, 0.0, duration()) / k.dt;
  const size_t i = std::min(static_cast<size_t>(u), k.size() - 2);
  const double w = std::clamp(u - static_cast<double>(i), 0.0, 1.0);
  if (!k.attitudes.empty()) s.attitude = k.attitudes[i].slerp(w, k.attitudes[i + 1]);
  if (!k.body_rates.empty()) s.body_rate = (1.0 - w) * k.body_rates[i] + w * k.body_rates[i + 1];
  if (!k.rotor_thrusts.empty())
    s.rotor_thrusts = k.rotor_thrusts[std::min(static_cast<size_t>(u), k.rotor_thrusts.size() - 1)];
  return s;
}

double Trajectory::duration() const { return ends_.empty() ? 0.0 : ends_.back(); }

size_t Trajectory::pieceAt(double t, double* tau) const {
  t = std::max(0.0, t);
  // A time on a boundary belongs to the earlier piece; past the end, the last piece's end.
  size_t i = static_cast<size_t>(std::lower_bound(ends_.begin(), ends_.end(), t) - ends_.begin());
  i = std::min(i, durations_.size() - 1);
  const double start = i == 0 ? 0.0 : ends_[i - 1];
  *tau = std::clamp(t - start, 0.0, durations_[i]);
  return i;
}


Vec3 Trajectory::evaluate(double t, int derivative) const {
  if (durations_.empty()) return Vec3::Zero();
  double tau = 0.0;
  const size_t i = pieceAt(t, &tau);
  return evalPiece(coeffs_[i], tau, derivative);
}

State Trajectory::state(double t) const {
  State s;
  s.pos = evaluate(t, 0);
  s.vel = evaluate(t, 1);
  s.acc = evaluate(t, 2);
  s.t = t;
  return s;
}

double Trajectory::integralSquaredDerivative(int d) const {
  double total = 0.0;
  for (size_t i = 0; i < durations_.size(); ++i) {
    const auto& c = coeffs_[i];
    const int n = static_cast<int>(c.cols());
    // Derivative coefficients g_k (of tau^(k-d)), then integrate products exactly.
    std::vector<Vec3> g;
    for (int k = d; k < n; ++k) {
      double f = 1.0;
      for (int j = 0; j < d; ++j) f *= static_cast<double>(k - j);
      g.push_back(f * c.col(k));
    }
    const double T = durations_[i];
    for (size_t a = 0; a < g.size(); ++a)
      for (size_t b = 0; b < g.size(); ++b) {
        const double p = static_cast<double>(a + b + 1);
        total += g[a].dot(g[b]) * std::pow(T, p) / p;
      }
  }
  return total;
}

}  // namespace quadplan
