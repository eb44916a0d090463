#include "quadplan/control/reference.h"

#include <cmath>
#include <sstream>

namespace quadplan {

Reference sampleTrajectory(const Trajectory& traj, double t, double yaw, double yaw_rate) {
  Reference r;
  r.yaw = yaw;
  r.yaw_rate = yaw_rate;
  if (traj.empty()) return r;
  const double T = traj.duration();
  if (t < 0.0 || t > T) {
    r.pos = traj.evaluate(t < 0.0 ? 0.0 : T, 0);
    return r;
  }
  r.pos = traj.evaluate(t, 0);
  r.vel = traj.evaluate(t, 1);
  r.acc = traj.evaluate(t, 2);
  r.jerk = traj.evaluate(t, 3);
  return r;
}

Trajectory::Coeffs quinticCoeffs(const State& a, const State& b, double T) {
  Trajectory::Coeffs c(3, 6);
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  for (int i = 0; i < 3; ++i) {
    const double p0 = a.pos(i), v0 = a.vel(i), a0 = a.acc(i);
    const double p1 = b.pos(i), v1 = b.vel(i), a1 = b.acc(i);
    c(i, 0) = p0;
    c(i, 1) = v0;
    c(i, 2) = 0.5 * a0;
    c(i, 3) = (20.0 * (p1 - p0) - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T2) / (2.0 * T3);
    c(i, 4) =
        (30.0 * (p0 - p1) + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T2) / (2.0 * T4);
    c(i, 5) = (12.0 * (p1 - p0) - 6.0 * (v1 + v0) * T - (a0 - a1) * T2) / (2.0 * T5);
  }
  return c;
}

Trajectory minimumJerkMove(const State& start, const Vec3& goal, double duration) {
  State end;
  end.pos = goal;
  return Trajectory({duration}, {quinticCoeffs(start, end, duration)});
}

Result<Trajectory> quinticHermite(const std::vector<State>& states) {
  if (states.size() < 2)
    return Result<Trajectory>::failure(Status::kInvalidInput, "need at least 2 states");
  std::vector<double> durations;
  std::vector<Trajectory::Coeffs> coeffs;
  for (size_t i = 0; i + 1 < states.size(); ++i) {
    const State& a = states[i];
    const State& b = states[i + 1];
    const double T = b.t - a.t;
    if (!std::isfinite(T) || T <= 0.0) {
      std::ostringstream os;
      os << "state times must strictly increase (states " << i << " and " << i + 1 << ")";
      return Result<Trajectory>::failure(Status::kInvalidInput, os.str());
    }
    if (!a.pos.allFinite() || !a.vel.allFinite() || !a.acc.allFinite() || !b.pos.allFinite() ||
        !b.vel.allFinite() || !b.acc.allFinite())
      return Result<Trajectory>::failure(Status::kInvalidInput, "non-finite state");
    durations.push_back(T);
    coeffs.push_back(quinticCoeffs(a, b, T));
  }
  return Result<Trajectory>::success(Trajectory(std::move(durations), std::move(coeffs)));
}

std::string checkTrajectory(const Trajectory& traj) {
  if (traj.empty()) return "trajectory is empty";
  if (traj.coeffs().size() != traj.durations().size())
    return "trajectory has different numbers of durations and coefficient blocks";
  for (size_t i = 0; i < traj.numPieces(); ++i) {
    const double d = traj.durations()[i];
    if (!std::isfinite(d) || d <= 0.0) {
      std::ostringstream os;
      os << "trajectory piece " << i << " has a non-positive or non-finite duration " << d;
      return os.str();
    }
    if (traj.coeffs()[i].cols() == 0 || !traj.coeffs()[i].allFinite()) {
      std::ostringstream os;
      os << "trajectory piece " << i << " has no or non-finite coefficients";
      return os.str();
    }
  }
  return "";
}

}  // namespace quadplan
