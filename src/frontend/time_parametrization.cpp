#include "quadplan/frontend/time_parametrization.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace quadplan {

namespace {
constexpr double kDuplicateTol = 1e-12;  // [m] consecutive points closer than this are merged
constexpr double kStraightTol = 1e-12;   // 1 - cos(turn) below this: no corner
constexpr double kTimeMergeTol = 1e-9;   // [s] sample times closer than this are merged
}  // namespace

std::string TimeParametrizationParams::validate() const {
  if (corner_mode != "junction" && corner_mode != "stop")
    return "corner_mode must be 'junction' or 'stop' (got '" + corner_mode + "')";
  if (!(corner_deviation >= 0.0) || !std::isfinite(corner_deviation))
    return "corner_deviation must be >= 0";
  if (!(sample_dt >= 0.0) || !std::isfinite(sample_dt)) return "sample_dt must be >= 0";
  return "";
}

Result<SpeedProfile> SpeedProfile::build(const Path& path, const DynamicLimits& limits,
                                         const TimeParametrizationParams& params) {
  using R = Result<SpeedProfile>;
  if (path.empty()) return R::failure(Status::kInvalidInput, "cannot time an empty path");
  std::string err = limits.validate();
  if (err.empty()) err = params.validate();
  if (!err.empty()) return R::failure(Status::kInvalidInput, err);
  SpeedProfile p;
  for (const Vec3& q : path.positions) {
    if (!q.allFinite()) return R::failure(Status::kInvalidInput, "path has a non-finite point");
    if (p.points_.empty() || (q - p.points_.back()).norm() > kDuplicateTol) p.points_.push_back(q);
  }
  const int n = static_cast<int>(p.points_.size());
  const double vmax = limits.v_max, amax = limits.a_max;
  p.cum_s_.assign(n, 0.0);
  std::vector<double> len(std::max(0, n - 1));
  for (int i = 0; i + 1 < n; ++i) {
    const Vec3 d = p.points_[i + 1] - p.points_[i];
    len[i] = d.norm();
    p.dirs_.push_back(d / len[i]);
    p.cum_s_[i + 1] = p.cum_s_[i] + len[i];
  }
  p.length_ = p.cum_s_.back();

  // Speed caps at the vertices.
  std::vector<double> v(n, 0.0);
  for (int i = 1; i + 1 < n; ++i) {
    if (params.corner_mode == "stop") continue;
    const double c = std::clamp(p.dirs_[i - 1].dot(p.dirs_[i]), -1.0, 1.0);  // cos(turn)
    if (1.0 - c < kStraightTol) {
      v[i] = vmax;
      continue;
    }
    // Interior angle phi = pi - turn; sin(phi/2) = cos(turn/2) = sqrt((1 + c) / 2).
    const double sh = std::sqrt(0.5 * (1.0 + c));
    double radius = sh >= 1.0 ? 0.0 : params.corner_deviation * sh / (1.0 - sh);
    // tan(phi/2) = sin/cos with cos(phi/2) = sin(turn/2) = sqrt((1 - c) / 2).
    const double tan_half = sh / std::sqrt(0.5 * (1.0 - c));
    radius = std::min(radius, tan_half * 0.5 * std::min(len[i - 1], len[i]));
    v[i] = std::min(vmax, std::sqrt(amax * radius));
  }
  // Reachability: backward (braking) then forward (accelerating) passes.
  for (int i = n - 2; i >= 0; --i)
    v[i] = std::min(v[i], std::sqrt(v[i + 1] * v[i + 1] + 2 * amax * len[i]));
  for (int i = 0; i + 1 < n; ++i)
    v[i + 1] = std::min(v[i + 1], std::sqrt(v[i] * v[i] + 2 * amax * len[i]));

  double t = 0.0;
  p.vertex_t_.assign(n, 0.0);
  p.vertex_v_ = v;
  for (int i = 0; i + 1 < n; ++i) {
    const double v0 = v[i], v1 = v[i + 1], L = len[i];
    const double peak = std::min(vmax, std::sqrt(0.5 * (2 * amax * L + v0 * v0 + v1 * v1)));
    const double vp = std::max(peak, std::max(v0, v1));  // rounding guard
    const double d1 = (vp * vp - v0 * v0) / (2 * amax);
    const double d3 = (vp * vp - v1 * v1) / (2 * amax);
    const double d2 = std::max(0.0, L - d1 - d3);
    const double s0 = p.cum_s_[i];
    auto add = [&](double dt, double vstart, double a, double sstart) {
      if (dt <= 0.0) return;
      p.phases_.push_back({t, dt, sstart, vstart, a, i});
      t += dt;
    };
    add((vp - v0) / amax, v0, amax, s0);
    add(vp > 0.0 ? d2 / vp : 0.0, vp, 0.0, s0 + d1);
    add((vp - v1) / amax, vp, -amax, s0 + d1 + d2);
    p.vertex_t_[i + 1] = t;
  }
  return R::success(std::move(p));
}

int SpeedProfile::phaseAt(double t) const {
  // Last phase starting at or before t (right-continuous at boundaries).
  auto it = std::upper_bound(phases_.begin(), phases_.end(), t,
                             [](double x, const Phase& ph) { return x < ph.t0; });
  return std::max(0, static_cast<int>(it - phases_.begin()) - 1);
}

State SpeedProfile::stateAt(double t) const {
  State s;
  if (phases_.empty()) {
    s.pos = points_.empty() ? Vec3::Zero() : points_.front();
    s.t = 0.0;
    return s;
  }
  const double T = duration();
  t = std::clamp(t, 0.0, T);
  s.t = t;
  if (t >= T) {
    s.pos = points_.back();
    return s;  // at rest
  }
  const Phase& ph = phases_[phaseAt(t)];
  const double tau = std::clamp(t - ph.t0, 0.0, ph.dt);
  const double speed = std::max(0.0, ph.v0 + ph.a * tau);
  const double arc = ph.s0 + ph.v0 * tau + 0.5 * ph.a * tau * tau;
  const Vec3& u = dirs_[ph.seg];
  s.pos = points_[ph.seg] +
          u * std::clamp(arc - cum_s_[ph.seg], 0.0, cum_s_[ph.seg + 1] - cum_s_[ph.seg]);
  s.vel = u * speed;
  s.acc = u * ph.a;
  return s;
}

double SpeedProfile::timeAtArclength(double s) const {
  if (phases_.empty()) return 0.0;
  s = std::clamp(s, 0.0, length_);
  // Last phase starting at or before s, then invert s(tau) on it.
  auto it = std::upper_bound(phases_.begin(), phases_.end(), s,
                             [](double x, const Phase& ph) { return x < ph.s0; });
  const Phase& ph = phases_[std::max(0, static_cast<int>(it - phases_.begin()) - 1)];
  const double ds = std::max(0.0, s - ph.s0);
  double tau;
  if (std::abs(ph.a) < 1e-15) {
    tau = ph.v0 > 0.0 ? ds / ph.v0 : 0.0;
  } else {
    // ds = v0 tau + a tau^2 / 2; the root where the speed is still >= 0.
    const double disc = std::max(0.0, ph.v0 * ph.v0 + 2 * ph.a * ds);
    tau = (std::sqrt(disc) - ph.v0) / ph.a;
  }
  return ph.t0 + std::clamp(tau, 0.0, ph.dt);
}

Path SpeedProfile::sample(double dt) const {
  std::vector<double> times = vertex_t_;
  const double T = duration();
  if (dt > 0.0)
    for (int k = 1; k * dt < T; ++k) times.push_back(k * dt);
  times.push_back(T);
  std::sort(times.begin(), times.end());
  Path out;
  for (double t : times) {
    if (!out.times.empty() && t - out.times.back() < kTimeMergeTol) continue;
    const State st = stateAt(t);
    out.positions.push_back(st.pos);
    out.velocities.push_back(st.vel);
    out.accelerations.push_back(st.acc);
    out.times.push_back(t);
  }
  // Vertices exactly (stateAt reconstructs them up to rounding).
  for (size_t i = 0, j = 0; i < vertex_t_.size() && j < out.times.size(); ++j)
    if (std::abs(out.times[j] - vertex_t_[i]) < kTimeMergeTol) out.positions[j] = points_[i++];
  return out;
}

Trajectory SpeedProfile::toTrajectory() const {
  std::vector<double> durations;
  std::vector<Trajectory::Coeffs> coeffs;
  for (const Phase& ph : phases_) {
    Trajectory::Coeffs c(3, 3);
    const Vec3& u = dirs_[ph.seg];
    c.col(0) = points_[ph.seg] + u * (ph.s0 - cum_s_[ph.seg]);
    c.col(1) = u * ph.v0;
    c.col(2) = u * (0.5 * ph.a);
    durations.push_back(ph.dt);
    coeffs.push_back(c);
  }
  if (durations.empty() && !points_.empty()) {  // a single point: one zero-length piece
    Trajectory::Coeffs c = Trajectory::Coeffs::Zero(3, 3);
    c.col(0) = points_.front();
    durations.push_back(0.0);
    coeffs.push_back(c);
  }
  return Trajectory(std::move(durations), std::move(coeffs));
}

Result<Path> timeParametrize(const Path& path, const DynamicLimits& limits,
                             const TimeParametrizationParams& params) {
  auto prof = SpeedProfile::build(path, limits, params);
  if (!prof.ok()) return Result<Path>::failureFrom(prof);
  Result<Path> r = Result<Path>::success(prof.value.sample(params.sample_dt));
  r.stats["duration"] = prof.value.duration();
  r.stats["length"] = prof.value.length();
  return r;
}

}  // namespace quadplan
