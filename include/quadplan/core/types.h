// Core value types shared by every stage. SI units, ENU world frame.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace quadplan {

using Vec3 = Eigen::Vector3d;
using Vec3i = Eigen::Vector3i;

struct State {
  Vec3 pos = Vec3::Zero();  // [m]
  Vec3 vel = Vec3::Zero();  // [m/s]
  Vec3 acc = Vec3::Zero();  // [m/s^2]
  double t = 0.0;           // [s]
};

// A front-end result: positions, and for kinodynamic planners (or after time
// parametrisation) velocities, accelerations and time stamps of the same length.
struct Path {
  std::vector<Vec3> positions;
  std::vector<Vec3> velocities;     // empty or same size as positions
  std::vector<Vec3> accelerations;  // empty or same size as positions
  std::vector<double> times;        // empty or same size as positions, non-decreasing [s]

  bool empty() const { return positions.empty(); }
  size_t size() const { return positions.size(); }
  bool timed() const { return !times.empty() && times.size() == positions.size(); }
  double length() const;  // polyline length [m]
};

// Axis-aligned box [lo, hi].
struct Box {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  Vec3 size() const { return hi - lo; }
  bool contains(const Vec3& p, double tol = 0.0) const {
    return (p.array() >= lo.array() - tol).all() && (p.array() <= hi.array() + tol).all();
  }
};

// H-polytope {x : A x <= b}; every row of A is a unit outward normal (stated once, here:
// addHalfspace() normalises).
struct Polytope {
  Eigen::Matrix<double, Eigen::Dynamic, 3> A;
  Eigen::VectorXd b;

  int numFaces() const { return static_cast<int>(b.size()); }
  // Adds n.x <= c, normalising n; ignores (returns false) a zero normal.
  bool addHalfspace(const Vec3& n, double c);
  // Largest constraint violation max_i (A_i x - b_i); <= 0 inside.
  double violation(const Vec3& x) const;
  bool contains(const Vec3& x, double tol = 1e-9) const { return violation(x) <= tol; }
  static Polytope fromBox(const Box& box);
};

// Ordered, overlapping polytopes along a path, with the time window [t0, t1] of the timed
// reference spent in each polytope (empty when no timed reference was given).
struct Corridor {
  std::vector<Polytope> polytopes;
  std::vector<std::pair<double, double>> time_windows;
  size_t size() const { return polytopes.size(); }
};

// Piecewise polynomial in R^3. Piece i lives on local time tau in [0, durations[i]] and has
// coefficients coeffs[i] (3 x (degree+1), column k multiplies tau^k).
class Trajectory {
 public:
  using Coeffs = Eigen::Matrix<double, 3, Eigen::Dynamic>;

  Trajectory() = default;
  Trajectory(std::vector<double> durations, std::vector<Coeffs> coeffs);

  bool empty() const { return durations_.empty(); }
  size_t numPieces() const { return durations_.size(); }
  double duration() const;  // total [s]
  const std::vector<double>& durations() const { return durations_; }
  const std::vector<Coeffs>& coeffs() const { return coeffs_; }

  // d-th derivative at global time t (clamped to [0, duration()]).
  Vec3 evaluate(double t, int derivative = 0) const;
  State state(double t) const;
  // Integral of the squared norm of the d-th derivative (exact, per piece).
  double integralSquaredDerivative(int derivative) const;

 private:
  std::vector<double> durations_;
  std::vector<Coeffs> coeffs_;
};

}  // namespace quadplan
