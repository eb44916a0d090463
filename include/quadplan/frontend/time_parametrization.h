// Time parametrisation of a geometric polyline: a trapezoidal speed profile along the path
// (accelerate at a_max, cruise at <= v_max, brake at a_max), starting and ending at rest.
//
// Corners: the polyline's direction jumps at interior vertices, so any non-zero speed there
// needs an (instantaneous) turn. Two modes:
//  * "stop": rest at every interior vertex; the reference then respects a_max exactly.
//  * "junction" (default): the speed at a vertex is limited as if the corner were rounded by a
//    circular arc that stays within `corner_deviation` of the vertex (the "junction deviation"
//    rule of CNC motion planners): with interior angle phi between the segments,
//    R = delta sin(phi/2) / (1 - sin(phi/2)), also capped so the arc's tangent points fit on the
//    adjacent segments (tangent length R / tan(phi/2) <= half of each), and
//    v_corner = min(v_max, sqrt(a_max R)), i.e. centripetal acceleration <= a_max on that arc.
//    Collinear vertices get v_max, reversals 0. The reference itself stays on the polyline
//    (direction switches at the vertex); the accelerations it reports are the tangential ones,
//    bounded by a_max. (Speeds are speeds: the authors' variant used a length as a corner
//    speed.)
// Between vertices the speed follows the fastest profile within the vertex caps (forward and
// backward passes), so times are minimal for the given caps.
#pragma once

#include <string>
#include <vector>

#include "quadplan/core/result.h"
#include "quadplan/core/types.h"
#include "quadplan/frontend/frontend.h"

namespace quadplan {

struct TimeParametrizationParams {
  std::string corner_mode = "junction";  // "junction" or "stop"
  double corner_deviation = 0.1;         // [m] junction mode: allowed blend distance to the corner
  double sample_dt = 0.05;               // [s] output spacing (vertices always included), 0 = none

  template <class V>
  void visit(V& v) {
    v("corner_mode", corner_mode, "", "junction (speed limited by turn angle) | stop (rest)");
    v("corner_deviation", corner_deviation, "m",
      "junction mode: largest distance of the virtual corner blend from the vertex");
    v("sample_dt", sample_dt, "s", "spacing of the output samples (0: only the vertices)");
  }
  std::string validate() const;
};

// The continuous profile; evaluate it exactly or sample it.
class SpeedProfile {
 public:
  // Fails (kInvalidInput) for an empty path, non-finite points, invalid limits or params.
  static Result<SpeedProfile> build(const Path& path, const DynamicLimits& limits,
                                    const TimeParametrizationParams& params = {});

  double duration() const { return phases_.empty() ? 0.0 : phases_.back().t0 + phases_.back().dt; }
  double length() const { return length_; }
  // Position, velocity, tangential acceleration and time at t (clamped to [0, duration()]); at a
  // vertex time the outgoing segment is used.
  State stateAt(double t) const;
  // Times at the (deduplicated) input vertices and the speed cap/speed reached there.
  const std::vector<double>& vertexTimes() const { return vertex_t_; }
  const std::vector<double>& vertexSpeeds() const { return vertex_v_; }
  // Time at which arclength s is reached (s clamped to [0, length()]).
  double timeAtArclength(double s) const;
  // Samples every `dt` (plus every vertex and the end); dt <= 0: vertices only.
  Path sample(double dt) const;
  // The same motion as a piecewise-quadratic trajectory (one piece per phase).
  Trajectory toTrajectory() const;

 private:
  struct Phase {    // constant tangential acceleration on one segment
    double t0, dt;  // start time, duration [s]
    double s0;      // arclength at the start [m]
    double v0, a;   // speed at the start [m/s], tangential acceleration [m/s^2]
    int seg;        // segment index
  };
  std::vector<Vec3> points_;   // deduplicated vertices
  std::vector<double> cum_s_;  // arclength at each vertex
  std::vector<Vec3> dirs_;     // unit direction per segment
  std::vector<Phase> phases_;
  std::vector<double> vertex_t_, vertex_v_;
  double length_ = 0.0;
  int phaseAt(double t) const;
};

// Convenience: build + sample(params.sample_dt). The returned Path has times, velocities and
// accelerations filled and starts at t = 0.
Result<Path> timeParametrize(const Path& path, const DynamicLimits& limits,
                             const TimeParametrizationParams& params = {});

}  // namespace quadplan
