#include "quadplan/check/trajectory_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace quadplan {

std::string TrajectoryLimits::validate() const {
  if (!(v_max > 0.0)) return "limits: v_max must be > 0";
  if (!(a_max > 0.0)) return "limits: a_max must be > 0";
  if (!(thrust_min_floor >= 0.0)) return "limits: thrust_min_floor must be >= 0";
  if (!(body_rate_max > 0.0)) return "limits: body_rate_max must be > 0";
  if (!(tilt_max > 0.0) || !(tilt_max < M_PI)) return "limits: tilt_max must be in (0, pi)";
  return "";
}

std::string TrajectoryCheckParams::validate() const {
  if (!(sample_dt > 0.0)) return "check: sample_dt must be > 0";
  if (!(corridor_tol >= 0.0)) return "check: corridor_tol must be >= 0";
  if (!(relative_tol >= 0.0)) return "check: relative_tol must be >= 0";
  if (!(endpoint_tol >= 0.0) || !(endpoint_vel_tol >= 0.0))
    return "check: endpoint tolerances must be >= 0";
  if (max_samples < 2) return "check: max_samples must be >= 2";
  return "";
}

const ConstraintCheck* TrajectoryCheckReport::find(const std::string& name) const {
  for (const auto& c : checks)
    if (c.name == name) return &c;
  return nullptr;
}

namespace {

// Tracks the worst sample of an upper bound (or a lower bound, with lower = true).
struct Tracker {
  ConstraintCheck c;
  bool lower = false;
  bool seen = false;
  Tracker(const char* name, double limit, double allowed, const char* unit, bool is_lower)
      : lower(is_lower) {
    c.name = name;
    c.limit = limit;
    c.allowed = allowed;
    c.unit = unit;
  }
  void add(double value, double t) {
    if (!seen || (lower ? value < c.worst : value > c.worst)) {
      c.worst = value;
      c.time = t;
      seen = true;
    }
  }
  ConstraintCheck finish() {
    c.ok = lower ? c.worst >= c.allowed : c.worst <= c.allowed;
    return c;
  }
};

// max_i (A_i x - b_i) without temporaries (Polytope::violation allocates).
double violationOf(const Polytope& p, const Vec3& x) {
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < p.numFaces(); ++i)
    worst = std::max(worst, p.A(i, 0) * x.x() + p.A(i, 1) * x.y() + p.A(i, 2) * x.z() - p.b(i));
  return worst;
}

// Derivatives 0..3 of a polynomial piece (3 x n coefficients, column k multiplies tau^k).
// Simultaneous Horner: afterwards p = P, v = P', a = P''/2, j = P'''/6. Templated on the
// coefficient matrix so that the quintic pieces every back-end makes run fully unrolled.
template <class C>
inline void evalDerivatives(const C& c, double tau, Vec3* p, Vec3* v, Vec3* a, Vec3* j) {
  Vec3 P = Vec3::Zero(), V = Vec3::Zero(), A = Vec3::Zero(), J = Vec3::Zero();
  for (int k = static_cast<int>(c.cols()) - 1; k >= 0; --k) {
    J = J * tau + A;
    A = A * tau + V;
    V = V * tau + P;
    P = P * tau + c.col(k);
  }
  *p = P;
  *v = V;
  *a = 2.0 * A;
  *j = 6.0 * J;
}

// Samples one polynomial piece. snap_bound bounds the 4th derivative's norm on [0, T] (sum over
// k >= 4 of k!/(k-4)! |c_k| T^(k-4)), so that from a sample's velocity, acceleration and jerk
// |p(tau + h) - p(tau)| <= |v| h + |a| h^2/2 + |j| h^3/6 + snap_bound h^4/24 (Taylor).
struct PieceSampler {
  const Trajectory::Coeffs* coeffs = nullptr;
  Eigen::Matrix<double, 3, 6> quintic;  // a copy of *coeffs when it has 6 columns
  double snap_bound = 0.0;
  void reset(const Trajectory::Coeffs& c, double T) {
    coeffs = &c;
    if (c.cols() == 6) quintic = c;
    snap_bound = 0.0;
    double Tk = 1.0;  // T^(k-4)
    for (int k = 4; k < static_cast<int>(c.cols()); ++k, Tk *= T)
      snap_bound += static_cast<double>(k * (k - 1) * (k - 2) * (k - 3)) * c.col(k).norm() * Tk;
  }
  void eval(double tau, Vec3* p, Vec3* v, Vec3* a, Vec3* j) const {
    if (coeffs->cols() == 6) {
      evalDerivatives(quintic, tau, p, v, a, j);
    } else {
      evalDerivatives(*coeffs, tau, p, v, a, j);
    }
  }
  // A time step h >= 0 over which the piece moves less than dist from a sample with these
  // derivative norms (the Taylor bound above): the step the speed alone allows, halved until
  // the bound holds.
  double stepWithin(double dist, double v, double a, double j) const {
    auto moved = [&](double h) {
      return h * (v + h * (0.5 * a + h * (j / 6.0 + h * (snap_bound / 24.0))));
    };
    double h = v > 0.0 ? 0.9 * dist / v : 0.1;
    for (int i = 0; i < 8; ++i, h *= 0.5)
      if (moved(h) <= dist) return h;
    return 0.0;
  }
};

// Cheap bounds on what FlatnessMap::forward (yaw 0) returns at one sample, from the thrust
// vector z = m (a + g e3) + D v and dz = m j + D a as forward() forms them (dynamics/flatness.h):
// thrust |z| and cos tilt z_z / |z| are forward()'s own expressions (1e-12 to spare); for the
// body rate w, with n = z / f and dn = (I - n n^T) dz / f, w_x^2 + w_y^2 = |dn|^2 and
// |w_z| = |n_y dn_x - n_x dn_y| / (1 + n_z) <= |dn| sqrt((1 - n_z) / (1 + n_z)), so
// |w|^2 <= |dn|^2 2 / (1 + n_z) (relative 1e-6 to spare). Where forward() takes its free-fall
// branch or 1 + n_z is small the bounds are infinite, i.e. the sample always goes to forward().
struct SampleBounds {
  double f, cos_lo, rate2_hi;  // thrust (up to 1e-12), lower bound on cos tilt, upper on |w|^2
};
inline SampleBounds flatBounds(const Vec3& v, const Vec3& a, const Vec3& j, double mass,
                               double gravity, const Vec3& drag) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Vec3 z = mass * (a + gravity * Vec3::UnitZ()) + drag.cwiseProduct(v);
  const double f = z.norm();
  if (!(f > 1e-6) || !(f < 1e150)) return SampleBounds{f, -kInf, kInf};
  const double inv_f = 1.0 / f;
  const double c = z.z() * inv_f;
  SampleBounds b{f, c - 1e-12, kInf};
  const double opc = 1.0 + c;
  if (!(opc > 0.5)) return b;
  const Vec3 dz = mass * j + drag.cwiseProduct(a);
  const double along = z.dot(dz) * inv_f;
  const double dz2 = dz.squaredNorm();
  const double r2 =
      ((dz2 - along * along) + 1e-12 * dz2) * (inv_f * inv_f) * (2.0 / opc) * (1.0 + 1e-6);
  if (r2 >= 0.0 && r2 < kInf) b.rate2_hi = r2;
  return b;
}

std::string describe(const ConstraintCheck& c) {
  char buf[256];
  if (c.name == "map") {
    std::snprintf(buf, sizeof(buf), "map: %.0f samples in collision, first at t = %.3f s", c.worst,
                  c.time);
  } else if (c.name == "finite") {
    std::snprintf(buf, sizeof(buf), "finite: trajectory has non-finite or empty data");
  } else {
    std::snprintf(buf, sizeof(buf), "%s %.4g %s %s allowed %.4g %s (limit %.4g) at t = %.3f s",
                  c.name.c_str(), c.worst, c.unit.c_str(), c.worst > c.allowed ? ">" : "<",
                  c.allowed, c.unit.c_str(), c.limit, c.time);
  }
  return buf;
}

}  // namespace

TrajectoryCheckReport checkTrajectory(const Trajectory& traj, const CheckTarget& target,
                                      const TrajectoryLimits& limits,
                                      const TrajectoryCheckParams& params) {
  TrajectoryCheckReport rep;
  auto fail_early = [&](const std::string& name, const std::string& msg) {
    ConstraintCheck c;
    c.name = name;
    c.ok = false;
    rep.checks.push_back(c);
    rep.ok = false;
    rep.failed = name;
    rep.message = msg;
    return rep;
  };
  std::string err = limits.validate();
  if (err.empty()) err = params.validate();
  if (err.empty()) err = target.vehicle.validate();
  if (!err.empty()) return fail_early("params", err);

  bool finite = !traj.empty();
  for (size_t i = 0; finite && i < traj.numPieces(); ++i)
    finite = std::isfinite(traj.durations()[i]) && traj.durations()[i] >= 0.0 &&
             traj.coeffs()[i].allFinite();
  if (!finite) return fail_early("finite", "finite: trajectory is empty or has non-finite data");
  const double total = traj.duration();
  if (total / params.sample_dt > params.max_samples)
    return fail_early("samples", "trajectory too long for the post-check sampling step");

  const double rt = 1.0 + params.relative_tol;
  Tracker start_err("start", 0.0, params.endpoint_tol, "m", false);
  Tracker goal_err("goal", 0.0, params.endpoint_tol, "m", false);
  Tracker start_vel("start_velocity", 0.0, params.endpoint_vel_tol, "m/s", false);
  Tracker goal_vel("goal_velocity", 0.0, params.endpoint_vel_tol, "m/s", false);
  Tracker corridor("corridor", 0.0, params.corridor_tol, "m", false);
  Tracker map_hits("map", 0.0, 0.0, "samples", false);
  Tracker speed("speed", limits.v_max, limits.v_max * rt, "m/s", false);
  Tracker acc("acceleration", limits.a_max, limits.a_max * rt, "m/s^2", false);
  const double thrust_max = target.vehicle.maxTotalThrust();
  const double thrust_min = std::max(limits.thrust_min_floor, target.vehicle.minTotalThrust());
  Tracker thr_max("thrust_max", thrust_max, thrust_max * rt, "N", false);
  Tracker thr_min("thrust_min", thrust_min, thrust_min * (1.0 - params.relative_tol), "N", true);
  Tracker rate("body_rate", limits.body_rate_max, limits.body_rate_max * rt, "rad/s", false);
  Tracker tilt("tilt", limits.tilt_max, limits.tilt_max * rt, "rad", false);

  start_err.add((traj.evaluate(0.0) - target.start.pos).norm(), 0.0);
  goal_err.add((traj.evaluate(total) - target.goal.pos).norm(), total);
  start_vel.add((traj.evaluate(0.0, 1) - target.start.vel).norm(), 0.0);
  // The goal's velocity is the request's (the pipeline's default: at rest). Ending at rest is
  // always an accepted end: the ALTRO-style back-end stops whatever the request.
  const Vec3 v_end = traj.evaluate(total, 1);
  goal_vel.add(std::min((v_end - target.goal.vel).norm(), v_end.norm()), total);

  const bool use_corridor = target.corridor && target.corridor->size() > 0;
  const bool use_map = params.check_map && target.map && target.map->numVoxels() > 0;
  // Largest face-normal norm per polytope: a point d * norm inside every face of a polytope has
  // all points within d of it inside too (the corridor skip below).
  std::vector<double> normal_max;
  if (use_corridor) {
    for (const Polytope& poly : target.corridor->polytopes) {
      double m = 0.0;
      for (int i = 0; i < poly.numFaces(); ++i) m = std::max(m, poly.A.row(i).norm());
      normal_max.push_back(m);
    }
  }
  // FlatnessMap's drag: horizontal = mean of the body x and y coefficients (dynamics/flatness.h).
  const Vec3& dc = target.vehicle.drag_coefficient;
  const Vec3 drag(0.5 * (dc.x() + dc.y()), 0.5 * (dc.x() + dc.y()), dc.z());
  const double mass = target.vehicle.mass, gravity = target.vehicle.gravity;
  // Pass 1 bounds per sample (thread-local: no allocation per check).
  static thread_local std::vector<SampleBounds> bounds;
  // Sampling steps of a piece of duration T: every piece is sampled on [0, T] inclusive, so
  // knots are checked from both sides.
  auto stepsOf = [&](double T) {
    return std::max(1, static_cast<int>(std::ceil(T / params.sample_dt)));
  };
  {
    size_t count = 0;
    for (double T : traj.durations()) count += 1 + stepsOf(T);
    bounds.resize(count);
  }
  SampleBounds* const bound = bounds.data();  // one TLS lookup, not one per sample
  size_t last_poly = 0;
  double hits = 0.0, first_hit = 0.0;
  double t0 = 0.0;
  int samples = 0;
  PieceSampler sampler;
  size_t arg_fmax = 0, arg_fmin = 0, arg_cmin = 0, arg_rate = 0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double f_hi = -kInf, f_lo = kInf, cos_lo = kInf, rate2_hi = -kInf;
  // Pass 1: every sample's corridor, map, speed and acceleration (exact), and cheap bounds on
  // its thrust, tilt and body rate.
  for (size_t piece = 0; piece < traj.numPieces(); ++piece) {
    const double T = traj.durations()[piece];
    const int steps = stepsOf(T);
    sampler.reset(traj.coeffs()[piece], T);
    double inside_until = -1.0;  // [s] piece time up to which the samples are in last_poly
    double free_until = -1.0;    // [s] piece time up to which the samples are in a free voxel
    for (int s = 0; s <= steps; ++s) {
      const double tau = T * static_cast<double>(s) / steps;
      const double t = t0 + tau;
      Vec3 p, v, a, j;
      sampler.eval(tau, &p, &v, &a, &j);
      ++samples;
      const double vn = v.norm(), an = a.norm();
      if (use_corridor && !(tau < inside_until)) {
        const auto& polys = target.corridor->polytopes;
        double best = violationOf(polys[last_poly], p);
        if (best > 0.0) {
          for (size_t k = 0; k < polys.size(); ++k) {
            const double vk = violationOf(polys[k], p);
            if (vk < best) {
              best = vk;
              last_poly = k;
            }
          }
        }
        corridor.add(std::max(best, 0.0), t);
        // Inside last_poly by a distance of -best / normal_max: the samples of this piece that
        // the Taylor bound keeps closer than that (1 % and 1 nm to spare for rounding) are
        // inside it too, so they would add a violation of 0 and leave last_poly as it is.
        if (best < 0.0 && normal_max[last_poly] > 0.0) {
          const double dist = 0.99 * (-best / normal_max[last_poly]) - 1e-9;
          if (dist > 0.0) inside_until = tau + sampler.stepWithin(dist, vn, an, j.norm());
        }
      }
      if (use_map && !(tau < free_until)) {
        // pointCollides(p), with the voxel kept: the samples that the Taylor bound keeps inside
        // a free voxel (1 nm to spare for rounding) are free too.
        const VoxelGrid& map = *target.map;
        bool collides = !map.inBounds(p);
        if (!collides) {
          const Vec3i ijk = map.toIndex(p);
          collides = map.occupied(ijk);
          if (!collides) {
            const double margin =
                0.5 * map.resolution() - (p - map.center(ijk)).cwiseAbs().maxCoeff() - 1e-9;
            if (margin > 0.0) free_until = tau + sampler.stepWithin(margin, vn, an, j.norm());
          }
        }
        if (collides) {
          if (hits == 0.0) first_hit = t;
          hits += 1.0;
        }
      }
      speed.add(vn, t);
      acc.add(an, t);
      const SampleBounds b = flatBounds(v, a, j, mass, gravity, drag);
      const size_t i = static_cast<size_t>(samples - 1);
      bound[i] = b;
      if (b.f > f_hi) f_hi = b.f, arg_fmax = i;
      if (b.f < f_lo) f_lo = b.f, arg_fmin = i;
      if (b.cos_lo < cos_lo) cos_lo = b.cos_lo, arg_cmin = i;
      if (b.rate2_hi > rate2_hi) rate2_hi = b.rate2_hi, arg_rate = i;
    }
    t0 += T;
  }
  map_hits.add(hits, first_hit);

  // Pass 2: the flatness map at the samples whose bounds reach the worst exact value found at
  // the samples with the extreme bounds. Any other sample's value is strictly below (above, for
  // the lower limits) the final worst, so it would change neither the worst value nor its time:
  // the trackers end as if every sample had gone through the flatness map.
  FlatnessMap flat(target.vehicle);
  auto exactAt = [&](size_t index) {
    size_t k = 0;
    for (size_t piece = 0; piece < traj.numPieces(); ++piece) {
      const double T = traj.durations()[piece];
      const int steps = stepsOf(T);
      if (index > k + steps) {
        k += steps + 1;
        continue;
      }
      const int s = static_cast<int>(index - k);
      sampler.reset(traj.coeffs()[piece], T);
      Vec3 p, v, a, j;
      sampler.eval(T * static_cast<double>(s) / steps, &p, &v, &a, &j);
      return flat.forward(v, a, j);
    }
    return FlatState();
  };
  double f_max = exactAt(arg_fmax).thrust, f_min = exactAt(arg_fmin).thrust;
  double cos_min = exactAt(arg_cmin).cosTilt();
  const double rate_lo = exactAt(arg_rate).body_rate.norm();
  double rate2_lo = rate_lo * rate_lo * (1.0 - 1e-9);
  if (!std::isfinite(f_max) || !std::isfinite(f_min) || !std::isfinite(cos_min) ||
      !std::isfinite(rate2_lo)) {  // overflowing values: every sample through forward()
    f_max = rate2_lo = -kInf;
    f_min = cos_min = kInf;
  }
  double min_cos = 1.0, min_cos_t = 0.0;
  t0 = 0.0;
  size_t index = 0;
  for (size_t piece = 0; piece < traj.numPieces(); ++piece) {
    const double T = traj.durations()[piece];
    const int steps = stepsOf(T);
    bool reset = false;
    for (int s = 0; s <= steps; ++s, ++index) {
      const SampleBounds& b = bound[index];
      if (!(b.f * (1.0 + 1e-12) >= f_max || b.f * (1.0 - 1e-12) <= f_min ||
            b.cos_lo <= cos_min || b.rate2_hi >= rate2_lo))
        continue;
      if (!reset) {
        sampler.reset(traj.coeffs()[piece], T);
        reset = true;
      }
      const double tau = T * static_cast<double>(s) / steps;
      const double t = t0 + tau;
      Vec3 p, v, a, j;
      sampler.eval(tau, &p, &v, &a, &j);
      const FlatState fs = flat.forward(v, a, j);
      thr_max.add(fs.thrust, t);
      thr_min.add(fs.thrust, t);
      rate.add(fs.body_rate.norm(), t);
      if (fs.cosTilt() < min_cos) {  // acos is monotone: convert the worst sample only
        min_cos = fs.cosTilt();
        min_cos_t = t;
      }
    }
    t0 += T;
  }
  tilt.add(std::acos(std::clamp(min_cos, -1.0, 1.0)), min_cos_t);
  // Do not keep a long trajectory's buffer (24 bytes a sample) for the thread's lifetime.
  if (bounds.capacity() > (size_t{1} << 18)) std::vector<SampleBounds>().swap(bounds);

  rep.samples = samples;
  rep.max_speed = speed.c.worst;
  rep.max_acc = acc.c.worst;
  rep.checks.push_back(start_err.finish());
  rep.checks.push_back(goal_err.finish());
  rep.checks.push_back(start_vel.finish());
  rep.checks.push_back(goal_vel.finish());
  if (use_corridor) rep.checks.push_back(corridor.finish());
  if (use_map) rep.checks.push_back(map_hits.finish());
  rep.checks.push_back(speed.finish());
  if (limits.check_acceleration) rep.checks.push_back(acc.finish());
  rep.checks.push_back(thr_max.finish());
  rep.checks.push_back(thr_min.finish());
  rep.checks.push_back(rate.finish());
  rep.checks.push_back(tilt.finish());
  rep.ok = true;
  for (const auto& c : rep.checks) {
    if (c.ok) continue;
    if (rep.ok) {
      rep.ok = false;
      rep.failed = c.name;
      rep.message = describe(c);
    } else {
      rep.message += "; " + describe(c);
    }
  }
  if (rep.ok) rep.message = "ok";
  return rep;
}

}  // namespace quadplan
