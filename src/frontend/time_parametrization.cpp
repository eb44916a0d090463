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

Result<Path> timeParametrize(const Path& path, const DynamicLimits& limits,
                             const TimeParamParams& params) {
  if (path.empty()) return Result<Path>::failure(Status::kInvalidInput, "empty path");
  std::string err = limits.validate();
  if (err.empty()) err = params.validate();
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
  out.velocities.assign(out.positions.size(), Vec3::Zero());
  out.accelerations.assign(out.positions.size(), Vec3::Zero());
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
    // Quintic matching p, v, a at both ends (Hermite basis in closed form).
    const Vec3 p0 = p.positions[i], v0 = vel(i), a0 = acc(i);
    const Vec3 p1 = p.positions[i + 1], v1 = vel(i + 1), a1 = acc(i + 1);
    const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
    Trajectory::Coeffs c(3, 6);
    c.col(0) = p0;
    c.col(1) = v0;
    c.col(2) = 0.5 * a0;
    c.col(3) = (20 * (p1 - p0) - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T2) / (2 * T3);
    c.col(4) = (30 * (p0 - p1) + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T2) / (2 * T4);
    c.col(5) = (12 * (p1 - p0) - 6 * (v1 + v0) * T - (a0 - a1) * T2) / (2 * T5);
    durations.push_back(T);
    coeffs.push_back(c);
  }
  return Trajectory(durations, coeffs);
}

}  // namespace quadplan
