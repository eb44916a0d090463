#include "quadplan/check/trajectory_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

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
void evalDerivatives(const Trajectory::Coeffs& c, double tau, Vec3* p, Vec3* v, Vec3* a, Vec3* j) {
  p->setZero();
  v->setZero();
  a->setZero();
  j->setZero();
  // Simultaneous Horner: afterwards p = P, v = P', a = P''/2, j = P'''/6.
  for (int k = static_cast<int>(c.cols()) - 1; k >= 0; --k) {
    *j = *j * tau + *a;
    *a = *a * tau + *v;
    *v = *v * tau + *p;
    *p = *p * tau + c.col(k);
  }
  *a *= 2.0;
  *j *= 6.0;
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
  // Ending at rest is always an accepted end: a moving goal state is where a front-end's
  // reference arrived (SST), not a requirement to keep flying (the ALTRO-style back-end stops).
  const Vec3 v_end = traj.evaluate(total, 1);
  goal_vel.add(std::min((v_end - target.goal.vel).norm(), v_end.norm()), total);

  const bool use_corridor = target.corridor && target.corridor->size() > 0;
  const bool use_map = params.check_map && target.map && target.map->numVoxels() > 0;
  FlatnessMap flat(target.vehicle);
  size_t last_poly = 0;
  double hits = 0.0, first_hit = 0.0;
  double min_cos = 1.0, min_cos_t = 0.0;
  double t0 = 0.0;
  int samples = 0;
  for (size_t piece = 0; piece < traj.numPieces(); ++piece) {
    const double T = traj.durations()[piece];
    const int steps = std::max(1, static_cast<int>(std::ceil(T / params.sample_dt)));
    const Trajectory::Coeffs& coeffs = traj.coeffs()[piece];
    // Every piece is sampled on [0, T] inclusive, so knots are checked from both sides.
    for (int s = 0; s <= steps; ++s) {
      const double tau = T * static_cast<double>(s) / steps;
      const double t = t0 + tau;
      Vec3 p, v, a, j;
      evalDerivatives(coeffs, tau, &p, &v, &a, &j);
      ++samples;
      if (use_corridor) {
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
      }
      if (use_map && target.map->pointCollides(p)) {
        if (hits == 0.0) first_hit = t;
        hits += 1.0;
      }
      speed.add(v.norm(), t);
      acc.add(a.norm(), t);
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
  map_hits.add(hits, first_hit);
  tilt.add(std::acos(std::clamp(min_cos, -1.0, 1.0)), min_cos_t);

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
