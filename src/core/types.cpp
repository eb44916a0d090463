#include "quadplan/core/types.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadplan {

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
    : durations_(std::move(durations)), coeffs_(std::move(coeffs)) {}

double Trajectory::duration() const {
  double t = 0.0;
  for (double d : durations_) t += d;
  return t;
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

Vec3 Trajectory::evaluate(double t, int derivative) const {
  if (durations_.empty()) return Vec3::Zero();
  t = std::max(0.0, t);
  for (size_t i = 0; i < durations_.size(); ++i) {
    if (t <= durations_[i] || i + 1 == durations_.size()) {
      return evalPiece(coeffs_[i], std::min(t, durations_[i]), derivative);
    }
    t -= durations_[i];
  }
  return Vec3::Zero();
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
