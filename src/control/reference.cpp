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
  const TrajectorySample s = traj.sample(t);
  r.pos = s.pos;
  r.vel = s.vel;
  r.acc = s.acc;
  r.jerk = s.jerk;
  return r;
}

Trajectory minimumJerkMove(const State& start, const Vec3& goal, double duration) {
  State end;
  end.pos = goal;
  return Trajectory({duration}, {hermiteQuintic(start.pos, start.vel, start.acc, end.pos, end.vel,
                                                end.acc, duration)});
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
    coeffs.push_back(hermiteQuintic(a.pos, a.vel, a.acc, b.pos, b.vel, b.acc, T));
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
