// Core value types shared by every stage. SI units, ENU world frame.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadplan/core/result.h"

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

// The faces of a followed by those of b: their intersection.
Polytope intersect(const Polytope& a, const Polytope& b);

// Ordered, overlapping polytopes along a path, with the time window [t0, t1] of the timed
// reference spent in each polytope (empty when no timed reference was given).
struct Corridor {
  std::vector<Polytope> polytopes;
  std::vector<std::pair<double, double>> time_windows;
  size_t size() const { return polytopes.size(); }
};

// The knot form of a trajectory: states (and inputs) of a full-dynamics solver at a fixed step,
// knot k at t = k dt. Its interpolation, stated once here: position by the quintic Hermite
// through each pair of knots' position, velocity and acceleration (C^2, exact at the knots);
// attitude by slerp; body rate linearly; rotor thrusts held over [t_k, t_k+1) as the solver
// applied them (the last input holds at the end).
struct KnotSequence {
  double dt = 0.1;                               // [s] knot spacing
  std::vector<Vec3> positions;                   // [m] N knots
  std::vector<Vec3> velocities;                  // [m/s] N
  std::vector<Vec3> accelerations;               // [m/s^2] N
  std::vector<Eigen::Quaterniond> attitudes;     // body -> world, N or empty
  std::vector<Vec3> body_rates;                  // [rad/s] body frame, N or empty
  std::vector<Eigen::Vector4d> rotor_thrusts;    // [N] per rotor, N - 1 or empty
  size_t size() const { return positions.size(); }
  std::string validate() const;  // "" when sizes agree, dt > 0, N >= 2 and all entries finite
};

// What any trajectory gives at one instant: position and its derivatives up to snap, and the
// attitude, body rate and rotor thrusts when the trajectory carries them (knot form).
struct TrajectorySample {
  double t = 0.0;  // [s]
  Vec3 pos = Vec3::Zero(), vel = Vec3::Zero(), acc = Vec3::Zero(), jerk = Vec3::Zero(),
       snap = Vec3::Zero();
  std::optional<Eigen::Quaterniond> attitude;
  std::optional<Vec3> body_rate;           // [rad/s]
  std::optional<Eigen::Vector4d> rotor_thrusts;  // [N]
};

// The trajectory contract that every back-end (and a kinodynamic front-end) returns and every
// consumer (checks, tracker, flight, JSON, messages, markers) reads. Two forms:
//  - piecewise polynomial: piece i lives on local time tau in [0, durations[i]] with
//    coefficients coeffs[i] (3 x (degree+1), column k multiplies tau^k);
//  - knot sequence (fromKnots): the same position curve as quintic Hermite pieces between the
//    knots, plus the knots themselves for attitude, body rate and inputs (sample()).
// Position queries (evaluate, state, integrals, pieces) are the same for both, so a consumer
// that needs only the flat outputs never distinguishes them.
class Trajectory {
 public:
  using Coeffs = Eigen::Matrix<double, 3, Eigen::Dynamic>;

  Trajectory() = default;
  Trajectory(std::vector<double> durations, std::vector<Coeffs> coeffs);
  // Fails (kInvalidInput) when knots.validate() does.
  static Result<Trajectory> fromKnots(KnotSequence knots);

  // The knots of the knot form, nullptr for a polynomial.
  const KnotSequence* knots() const { return knots_.get(); }
  const char* kind() const { return knots_ ? "knots" : "polynomial"; }
  TrajectorySample sample(double t) const;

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
  // Piece holding global time t (clamped to the trajectory) and the local time in it.
  size_t pieceAt(double t, double* tau) const;

  std::vector<double> durations_;
  std::vector<double> ends_;  // ends_[i] = durations_[0] + ... + durations_[i]: lookup by bisection
  std::vector<Coeffs> coeffs_;
  std::shared_ptr<const KnotSequence> knots_;  // shared: trajectories are copied by value
};

// Quintic matching position, velocity and acceleration at both ends of [0, T].
Trajectory::Coeffs hermiteQuintic(const Vec3& p0, const Vec3& v0, const Vec3& a0, const Vec3& p1,
                                  const Vec3& v1, const Vec3& a1, double T);

}  // namespace quadplan
