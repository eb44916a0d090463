// Shared pieces of the kinodynamic front-ends ("mpl", "dispersion"): polynomial segments
// (constant-input primitives of a per-axis double or triple integrator, and quintic
// connections), the closed-form minimum-time heuristic, exact collision / limit checks along a
// segment and the conversion of a chain of segments to a timed Path.
//
// Hand-written: no packaged library (OMPL control, ompl::base) offers closed-form constant-input
// propagation with per-axis bounds plus voxel-exact checking; each piece is a few lines.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "quadplan/core/limits.h"
#include "quadplan/core/types.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

// Position p(t) = sum_k c.col(k) t^k on t in [0, duration], degree <= 5.
struct PolySegment {
  Eigen::Matrix<double, 3, 6> c = Eigen::Matrix<double, 3, 6>::Zero();
  double duration = 0.0;  // [s]
  // The exact end position where the segment is built to meet one (quinticConnection's
  // target, a graph node), NaN otherwise. The polynomial at `duration` misses it by rounding
  // (~1e-15 m), and a chord from that point can cross a voxel corner the checked chords from
  // the exact point do not; position() and state() return it at the end, so chained segments
  // meet bit for bit where the next one starts.
  Vec3 end = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());

  Vec3 eval(double t, int derivative = 0) const;
  Vec3 position(double t) const { return t >= duration && end.allFinite() ? end : eval(t); }
  State state(double t) const;  // position(t), vel, acc at t (State::t = t)
  // Upper bound of the speed over [0, duration] (sum of |derivative coefficient| terms).
  double speedBound() const;
  // Upper bound of the path length over [0, duration] (sampled speeds + an acceleration bound
  // for between the samples); even samples at this length / spacing are <= spacing apart.
  double pathLengthBound() const;
  // Integral of |d^3 p / dt^3|^2 over the segment (closed form).
  double jerkCost() const;
  // Integral of |d^2 p / dt^2|^2 over the segment (closed form).
  double accelerationCost() const;
};

// Constant input held for `duration`: order 2 = acceleration input (the segment's
// acceleration is `u`, the state's acceleration is ignored), order 3 = jerk input (the state's
// acceleration is the initial acceleration). Closed form: p + v t + a t^2/2 + j t^3/6.
PolySegment constantInput(const State& s, const Vec3& u, double duration, int order);

// Quintic from (p0, v0, a0) to (p1, v1, a1) in `duration` (the minimum-jerk connection for a
// fixed duration; the closed form of core's hermiteQuintic).
PolySegment quinticConnection(const State& from, const State& to, double duration);

// Minimum time for one axis of a double integrator to cover `distance` >= 0 from initial
// velocity `v0` (signed, positive towards the target) with |a| <= a_max and |v| <= v_max,
// final velocity free: accelerate towards the target until v_max, then cruise. Exact for that
// relaxed problem, so a lower bound of the time of any feasible trajectory (jerk-limited or
// stopping at the goal ones included).
double minTimeAxis(double distance, double v0, double v_max, double a_max);

// Lower bound [s] of the time from `s` to any position within `tolerance` of `goal`: the max
// over axes of minTimeAxis (per-axis bounds axis_v_max / axis_a_max) and of the straight-line
// distance at the speed limit.
double minTimeToGoal(const State& s, const Vec3& goal, double tolerance, const Vec3& axis_v_max,
                     const Vec3& axis_a_max, double v_max);

enum class SegmentCheck { kFree, kCollision, kLimits };

// Checks a segment starting at time 0 against the inflated map and the limits: sample times at
// spacing <= `spacing` [m] along the curve (from pathLengthBound()), every sample's speed and
// acceleration norm within limits (+1e-9), and every chord between consecutive samples free
// under segmentCollidesConservative (out-of-box counts as collision), so the polyline through
// the samples is verified too. `checks` (optional) counts chord queries.
// Optional per-axis bounds |v_i| <= axis_v_max[i], |a_i| <= axis_a_max[i] (inf = none).
SegmentCheck checkSegment(const PolySegment& seg, const VoxelGrid& map,
                          const DynamicLimits& limits, double spacing, int64_t* checks = nullptr,
                          const Vec3& axis_v_max = Vec3::Constant(INFINITY),
                          const Vec3& axis_a_max = Vec3::Constant(INFINITY));

// Sample times in [0, duration] of checkSegment (first 0, last duration): evenly spaced, at
// most `spacing` [m] along the curve and 0.1 s in time apart.
std::vector<double> checkSampleTimes(const PolySegment& seg, double spacing);

// A chain of segments (each starting where the previous one ended) as a timed Path: samples
// every `dt` [s] plus every segment end. Where the chord between two consecutive output
// samples is not free on `map` (segmentCollidesConservative), the checker's sample times of
// that stretch are inserted, whose chords checkSegment verified, so the returned polyline is
// collision-free whenever every segment passed checkSegment with the same `spacing`. The
// first point is exactly `start` (position, velocity, acceleration).
Path sampleSegments(const State& start, const std::vector<PolySegment>& segments, double dt,
                    const VoxelGrid& map, double spacing);

// Terminal connection to rest: quintic from `s` to (p_end, 0, 0), trying p_end = goal and
// then the natural stopping point p + v T / 2 + a T^2 / 12 (if within `tolerance` of the goal),
// for each duration in `durations` (ascending); returns the first that passes checkSegment.
bool stopManeuver(const State& s, const Vec3& goal, double tolerance,
                  const std::vector<double>& durations, const VoxelGrid& map,
                  const DynamicLimits& limits, double spacing, PolySegment* out,
                  int64_t* checks = nullptr, const Vec3& axis_v_max = Vec3::Constant(INFINITY),
                  const Vec3& axis_a_max = Vec3::Constant(INFINITY));

// True if the state is at rest (|v|, |a| <= 1e-9).
inline bool atRest(const State& s) { return s.vel.norm() <= 1e-9 && s.acc.norm() <= 1e-9; }

}  // namespace quadplan
