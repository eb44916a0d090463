#include "quadplan/frontend/time_parametrization.h"

#include <algorithm>
#include <cmath>

namespace quadplan {

namespace {
// Peak speed and acceleration of s(u) = L (10u^3 - 15u^4 + 6u^5), u = t/T.
constexpr double kPeakSpeedFactor = 1.875;                // max ds/dt = 1.875 L / T
const double kPeakAccFactor = 10.0 / std::sqrt(3.0);      // max d2s/dt2 = 5.7735 L / T^2
constexpr double kPeakJerkFactor = 60.0;                  // max d3s/dt3 = 60 L / T^3 (at u = 0, 1)
}  // namespace

std::string TimeParamParams::validate() const {
  return checkRanges(*this);
}

namespace {
// Sampled peaks of speed, acceleration and jerk of one quintic piece within the limits.
bool withinLimits(const Trajectory::Coeffs& c, double T, const DynamicLimits& limits,
                  double max_jerk) {
  const Trajectory piece({T}, {c});
  constexpr int kSamples = 64;
  for (int k = 0; k <= kSamples; ++k) {
    const double t = T * k / kSamples;
    if (piece.evaluate(t, 1).norm() > limits.v_max || piece.evaluate(t, 2).norm() > limits.a_max ||
        piece.evaluate(t, 3).norm() > max_jerk)
      return false;
  }
  return true;
}
}  // namespace

Result<Path> timeParametrize(const Path& path, const DynamicLimits& limits,
                             const TimeParamParams& params, const State& start,
                             const State& goal) {
  if (path.empty()) return Result<Path>::failure(Status::kInvalidInput, "empty path");
  std::string err = limits.validate();
  if (err.empty()) err = params.validate();
  for (const State* s : {&start, &goal})
    if (err.empty() && (!s->vel.allFinite() || !s->acc.allFinite()))
      err = "start/goal velocity and acceleration must be finite";
  if (err.empty() && (start.vel.norm() > limits.v_max || goal.vel.norm() > limits.v_max))
    err = "start/goal speed exceeds v_max";
  if (err.empty() && (start.acc.norm() > limits.a_max || goal.acc.norm() > limits.a_max))
    err = "start/goal acceleration exceeds a_max";
  if (!err.empty()) return Result<Path>::failure(Status::kInvalidInput, err);
  Path out;
  for (const Vec3& p : path.positions) {
    if (!p.allFinite()) return Result<Path>::failure(Status::kInvalidInput, "non-finite path point");
    if (!out.positions.empty() && (p - out.positions.back()).norm() <= params.merge_distance)
      continue;
    out.positions.push_back(p);
  }
  double t = 0.0;
  out.times.push_back(0.0);
  for (size_t i = 1; i < out.positions.size(); ++i) {
    const double L = (out.positions[i] - out.positions[i - 1]).norm();
    const double T = std::max({kPeakSpeedFactor * L / limits.v_max,
                               std::sqrt(kPeakAccFactor * L / limits.a_max),
                               std::cbrt(kPeakJerkFactor * L / params.max_jerk),
                               params.min_segment_duration});
    t += T;
    out.times.push_back(t);
  }
  const size_t n = out.positions.size();
  out.velocities.assign(n, Vec3::Zero());
  out.accelerations.assign(n, Vec3::Zero());
  out.velocities.front() = start.vel;
  out.accelerations.front() = start.acc;
  if (n >= 2) {
    out.velocities.back() = goal.vel;
    out.accelerations.back() = goal.acc;
  }
  // Stretch the end segments whose boundary state is not rest until the Hermite piece fits.
  constexpr double kStretch = 1.1;
  constexpr int kMaxStretches = 200;
  for (size_t i = 0; i + 1 < n; ++i) {
    auto moving = [](const State& s) { return s.vel.squaredNorm() + s.acc.squaredNorm() > 0.0; };
    const bool moving_end = (i == 0 && moving(start)) || (i + 2 == n && moving(goal));
    if (!moving_end) continue;
    double T = out.times[i + 1] - out.times[i];
    int k = 0;
    for (; k < kMaxStretches; ++k, T *= kStretch)
      if (withinLimits(hermiteQuintic(out.positions[i], out.velocities[i], out.accelerations[i],
                                      out.positions[i + 1], out.velocities[i + 1],
                                      out.accelerations[i + 1], T),
                       T, limits, params.max_jerk))
        break;
    if (k == kMaxStretches)
      return Result<Path>::failure(Status::kInvalidInput,
                                   "no segment duration meets the limits from the end state");
    const double shift = T - (out.times[i + 1] - out.times[i]);
    for (size_t j = i + 1; j < n; ++j) out.times[j] += shift;
  }
  return Result<Path>::success(out);
}

Trajectory timedPathToTrajectory(const Path& p) {
  std::vector<double> durations;
  std::vector<Trajectory::Coeffs> coeffs;
  if (!p.timed() || p.size() < 2) return Trajectory();
  auto vel = [&](size_t i) {
    return p.velocities.size() == p.size() ? p.velocities[i] : Vec3::Zero().eval();
  };
  auto acc = [&](size_t i) {
    return p.accelerations.size() == p.size() ? p.accelerations[i] : Vec3::Zero().eval();
  };
  for (size_t i = 0; i + 1 < p.size(); ++i) {
    const double T = p.times[i + 1] - p.times[i];
    if (!(T > 1e-9)) continue;
    durations.push_back(T);
    coeffs.push_back(hermiteQuintic(p.positions[i], vel(i), acc(i), p.positions[i + 1],
                                    vel(i + 1), acc(i + 1), T));
  }
  return Trajectory(durations, coeffs);
}

}  // namespace quadplan
