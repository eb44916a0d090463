#include "quadplan/frontend/primitives.h"

#include <algorithm>
#include <cmath>

#include "quadplan/map/path_utils.h"

namespace quadplan {

Vec3 PolySegment::eval(double t, int derivative) const {
  Vec3 r = Vec3::Zero();
  // Horner on the derivative's coefficients.
  for (int k = 5; k >= derivative; --k) {
    double f = 1.0;
    for (int m = 0; m < derivative; ++m) f *= (k - m);
    r = r * t + f * c.col(k);
  }
  return r;
}

State PolySegment::state(double t) const {
  State s;
  s.pos = position(t);
  s.vel = eval(t, 1);
  s.acc = eval(t, 2);
  s.t = t;
  return s;
}

double PolySegment::speedBound() const {
  double b = 0.0, tp = 1.0;
  for (int k = 1; k <= 5; ++k) {
    b += k * c.col(k).norm() * tp;
    tp *= duration;
  }
  return b;
}

double PolySegment::jerkCost() const {
  // jerk = 6 c3 + 24 c4 t + 60 c5 t^2, integrated term by term.
  const double T = duration, T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  const Vec3 c3 = c.col(3), c4 = c.col(4), c5 = c.col(5);
  return 36 * c3.squaredNorm() * T + 144 * c3.dot(c4) * T2 +
         (192 * c4.squaredNorm() + 240 * c3.dot(c5)) * T3 + 720 * c4.dot(c5) * T4 +
         720 * c5.squaredNorm() * T5;
}

double PolySegment::accelerationCost() const {
  // acc = 2 c2 + 6 c3 t + 12 c4 t^2 + 20 c5 t^3: square by coefficients, integrate.
  const Vec3 a[4] = {2 * c.col(2), 6 * c.col(3), 12 * c.col(4), 20 * c.col(5)};
  double total = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) total += a[i].dot(a[j]) * std::pow(duration, i + j + 1) / (i + j + 1);
  return total;
}

PolySegment constantInput(const State& s, const Vec3& u, double duration, int order) {
  PolySegment seg;
  seg.duration = duration;
  seg.c.col(0) = s.pos;
  seg.c.col(1) = s.vel;
  if (order == 2) {
    seg.c.col(2) = 0.5 * u;
  } else {
    seg.c.col(2) = 0.5 * s.acc;
    seg.c.col(3) = u / 6.0;
  }
  return seg;
}

PolySegment quinticConnection(const State& from, const State& to, double duration) {
  PolySegment seg;
  seg.duration = duration;
  // Same closed form as core's hermiteQuintic, on fixed-size storage: the dispersion builder
  // evaluates ~10^6 of these and the dynamic matrix allocation dominated.
  const double T = duration, T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  const Vec3 dp = to.pos - from.pos;
  seg.c.col(0) = from.pos;
  seg.c.col(1) = from.vel;
  seg.c.col(2) = 0.5 * from.acc;
  seg.c.col(3) = (20 * dp - (8 * to.vel + 12 * from.vel) * T - (3 * from.acc - to.acc) * T2) / (2 * T3);
  seg.c.col(4) = (-30 * dp + (14 * to.vel + 16 * from.vel) * T + (3 * from.acc - 2 * to.acc) * T2) /
                 (2 * T4);
  seg.c.col(5) = (12 * dp - 6 * (to.vel + from.vel) * T - (from.acc - to.acc) * T2) / (2 * T5);
  seg.end = to.pos;
  return seg;
}

double minTimeAxis(double distance, double v0, double v_max, double a_max) {
  if (distance <= 0.0) return 0.0;
  const double w = std::min(v0, v_max);  // a start faster than the limit helps no more than it
  // Time to reach v_max and the distance covered meanwhile (accelerating from w).
  const double t1 = (v_max - w) / a_max;
  const double d1 = w * t1 + 0.5 * a_max * t1 * t1;
  if (distance <= d1) return (-w + std::sqrt(w * w + 2.0 * a_max * distance)) / a_max;
  return t1 + (distance - d1) / v_max;
}

double minTimeToGoal(const State& s, const Vec3& goal, double tolerance, const Vec3& axis_v_max,
                     const Vec3& axis_a_max, double v_max) {
  const Vec3 d = goal - s.pos;
  double t = std::max(0.0, d.norm() - tolerance) / v_max;
  for (int i = 0; i < 3; ++i) {
    // Within the ball every axis is within tolerance of the goal.
    const double dist = std::abs(d[i]) - tolerance;
    const double v_towards = d[i] >= 0 ? s.vel[i] : -s.vel[i];
    t = std::max(t, minTimeAxis(dist, v_towards, axis_v_max[i], axis_a_max[i]));
  }
  return t;
}

double PolySegment::pathLengthBound() const {
  // Speeds and accelerations at m + 1 even times. Within an interval of width h, a point is
  // h / 2 from an end, so |v| <= max end speed + h/2 * max |a| on the interval, and
  // max |a| <= max end acceleration + h/2 * max |jerk| (coefficient sums bound the jerk).
  // Much tighter than speedBound() * duration for long quintics, whose high coefficients make
  // that bound (and the old one, speeds + h/2 * a coefficient bound) several times the length.
  constexpr int m = 32;
  const double h = duration / m;
  const double T = duration;
  const double j_bound = 6 * c.col(3).norm() + 24 * c.col(4).norm() * T + 60 * c.col(5).norm() * T * T;
  double len = 0.0;
  double v0 = eval(0.0, 1).norm(), a0 = eval(0.0, 2).norm();
  for (int i = 1; i <= m; ++i) {
    const double v1 = eval(h * i, 1).norm(), a1 = eval(h * i, 2).norm();
    const double a_int = std::max(a0, a1) + 0.5 * h * j_bound;
    len += h * (std::max(v0, v1) + 0.5 * h * a_int);
    v0 = v1;
    a0 = a1;
  }
  return std::min(len, speedBound() * duration);
}

std::vector<double> checkSampleTimes(const PolySegment& seg, double spacing) {
  const double len = seg.pathLengthBound();
  // Also at most kMaxCheckDt apart in time, so that the output (every m-th sample) meets the
  // default output_dt on slow segments too.
  constexpr double kMaxCheckDt = 0.1;  // [s]
  const int n = std::max({1, static_cast<int>(std::ceil(len / spacing)),
                          static_cast<int>(std::ceil(seg.duration / kMaxCheckDt - 1e-9))});
  std::vector<double> ts(n + 1);
  for (int i = 0; i <= n; ++i) ts[i] = seg.duration * i / n;
  ts[n] = seg.duration;
  return ts;
}

SegmentCheck checkSegment(const PolySegment& seg, const VoxelGrid& map,
                          const DynamicLimits& limits, double spacing, int64_t* checks,
                          const Vec3& axis_v_max, const Vec3& axis_a_max) {
  const std::vector<double> ts = checkSampleTimes(seg, spacing);
  constexpr double kTol = 1e-9;
  for (double t : ts) {
    const Vec3 v = seg.eval(t, 1), a = seg.eval(t, 2);
    if (v.norm() > limits.v_max + kTol || a.norm() > limits.a_max + kTol ||
        (v.cwiseAbs().array() > axis_v_max.array() + kTol).any() ||
        (a.cwiseAbs().array() > axis_a_max.array() + kTol).any())
      return SegmentCheck::kLimits;
  }
  Vec3 prev = seg.eval(0.0);
  if (map.pointCollides(prev)) return SegmentCheck::kCollision;
  for (size_t i = 1; i < ts.size(); ++i) {
    const Vec3 q = seg.position(ts[i]);
    if (checks) ++*checks;
    if (segmentCollidesConservative(map, prev, q)) return SegmentCheck::kCollision;
    prev = q;
  }
  return SegmentCheck::kFree;
}

Path sampleSegments(const State& start, const std::vector<PolySegment>& segments, double dt,
                    const VoxelGrid& map, double spacing) {
  Path path;
  auto push = [&](const State& s, double t) {
    path.positions.push_back(s.pos);
    path.velocities.push_back(s.vel);
    path.accelerations.push_back(s.acc);
    path.times.push_back(t);
  };
  push(start, 0.0);
  double t0 = 0.0;
  for (const PolySegment& seg : segments) {
    // Output samples are a subset of the checker's samples (every m-th), so a refined stretch
    // consists of chords that checkSegment verified.
    const std::vector<double> fine = checkSampleTimes(seg, spacing);
    const size_t n = fine.size() - 1;
    const size_t m = std::max<size_t>(1, static_cast<size_t>(std::floor(dt / (seg.duration / n))));
    size_t prev = 0;
    for (size_t i = std::min(m, n);; i = std::min(i + m, n)) {
      const Vec3 q = seg.position(fine[i]);
      if (segmentCollidesConservative(map, path.positions.back(), q))
        for (size_t k = prev + 1; k < i; ++k) push(seg.state(fine[k]), t0 + fine[k]);
      push(seg.state(fine[i]), t0 + fine[i]);
      prev = i;
      if (i == n) break;
    }
    t0 += seg.duration;
  }
  return path;
}

bool stopManeuver(const State& s, const Vec3& goal, double tolerance,
                  const std::vector<double>& durations, const VoxelGrid& map,
                  const DynamicLimits& limits, double spacing, PolySegment* out, int64_t* checks,
                  const Vec3& axis_v_max, const Vec3& axis_a_max) {
  for (int variant = 0; variant < 2; ++variant)
    for (double T : durations) {
      State end;
      end.pos = variant == 0 ? goal : Vec3(s.pos + 0.5 * T * s.vel + T * T / 12.0 * s.acc);
      if ((end.pos - goal).norm() > tolerance + 1e-12) continue;
      const PolySegment seg = quinticConnection(s, end, T);
      if (checkSegment(seg, map, limits, spacing, checks, axis_v_max, axis_a_max) ==
          SegmentCheck::kFree) {
        *out = seg;
        return true;
      }
    }
  return false;
}

}  // namespace quadplan
