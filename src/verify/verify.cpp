#include "quadplan/verify/verify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <nanoflann.hpp>

namespace quadplan {

// --- kd-tree --------------------------------------------------------------------------------

namespace {
struct CloudAdaptor {
  const std::vector<Vec3>* pts;
  size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return (*pts)[i](static_cast<int>(dim)); }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>, CloudAdaptor, 3, size_t>;
}  // namespace

struct RawPointIndex::Impl {
  std::vector<Vec3> pts;
  CloudAdaptor adaptor{&pts};
  std::unique_ptr<KdTree> tree;
};

RawPointIndex::RawPointIndex(std::vector<Vec3> points) : impl_(std::make_unique<Impl>()) {
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const Vec3& p) { return !p.allFinite(); }),
               points.end());
  impl_->pts = std::move(points);
  impl_->adaptor.pts = &impl_->pts;
  if (!impl_->pts.empty()) {
    impl_->tree = std::make_unique<KdTree>(3, impl_->adaptor,
                                           nanoflann::KDTreeSingleIndexAdaptorParams(24));
    impl_->tree->buildIndex();
  }
}

RawPointIndex::~RawPointIndex() = default;
size_t RawPointIndex::size() const { return impl_->pts.size(); }
const std::vector<Vec3>& RawPointIndex::points() const { return impl_->pts; }

double RawPointIndex::nearest(const Vec3& p, size_t* index) const {
  if (!impl_->tree) return std::numeric_limits<double>::infinity();
  size_t idx = 0;
  double d2 = 0.0;
  const double q[3] = {p.x(), p.y(), p.z()};
  impl_->tree->knnSearch(q, 1, &idx, &d2);
  if (index) *index = idx;
  return std::sqrt(d2);
}

// --- parameters -----------------------------------------------------------------------------

std::string VerifyLimits::validate() const {
  if (!(v_max > 0.0)) return "verify: v_max must be > 0";
  if (check_acceleration && !(a_max > 0.0)) return "verify: a_max must be > 0";
  if (!(thrust_min >= 0.0) || !(thrust_max > thrust_min))
    return "verify: need 0 <= thrust_min < thrust_max";
  if (!(body_rate_max > 0.0)) return "verify: body_rate_max must be > 0";
  if (!(tilt_max > 0.0) || !(tilt_max < M_PI)) return "verify: tilt_max must be in (0, pi)";
  if (!(relative_tol >= 0.0)) return "verify: relative_tol must be >= 0";
  if (!(mass > 0.0) || !(gravity > 0.0)) return "verify: mass and gravity must be > 0";
  if (!(drag_h >= 0.0) || !(drag_v >= 0.0)) return "verify: drag must be >= 0";
  return "";
}

std::string VerifyParams::validate() const {
  if (!(max_arc_step > 0.0)) return "verify.max_arc_step must be > 0";
  if (!(max_time_step > 0.0)) return "verify.max_time_step must be > 0";
  if (!(derivative_step > 0.0) || !(derivative_step < 0.1))
    return "verify.derivative_step must be in (0, 0.1) s";
  if (max_samples < 2) return "verify.max_samples must be >= 2";
  return "";
}

// --- verification ---------------------------------------------------------------------------

namespace {

// Value and first two derivatives of one polynomial piece (column k multiplies tau^k).
struct PieceEval {
  Vec3 p, v, a;
};
PieceEval evalPiece(const Trajectory::Coeffs& c, double tau) {
  PieceEval e{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  double tk = 1.0;  // tau^k
  for (int k = 0; k < c.cols(); ++k) {
    e.p += c.col(k) * tk;
    if (k + 1 < c.cols()) e.v += (k + 1) * c.col(k + 1) * tk;
    if (k + 2 < c.cols()) e.a += (k + 2) * (k + 1) * c.col(k + 2) * tk;
    tk *= tau;
  }
  return e;
}

// Upper bound of |a| on [0, T] by the triangle inequality over the monomials.
double accelerationBound(const Trajectory::Coeffs& c, double T) {
  double b = 0.0;
  for (int k = 2; k < c.cols(); ++k) b += k * (k - 1) * c.col(k).norm() * std::pow(T, k - 2);
  return b;
}

struct Attitude {
  Eigen::Matrix3d R;
  double thrust;
};

// Thrust vector of m a = f zb - m g e3 - D v; attitude: the minimal rotation taking world z to
// zb (yaw 0), R = I + [k]x + [k]x^2 / (1 + c), k = e3 x zb, c = zb . e3.
Attitude attitudeOf(const PieceEval& e, const VerifyLimits& L) {
  const Vec3 f = L.mass * (e.a + Vec3(0.0, 0.0, L.gravity)) +
                 Vec3(L.drag_h * e.v.x(), L.drag_h * e.v.y(), L.drag_v * e.v.z());
  Attitude out;
  out.thrust = f.norm();
  const Vec3 zb = out.thrust > 1e-12 ? Vec3(f / out.thrust) : Vec3(Vec3::UnitZ());
  const Vec3 k(-zb.y(), zb.x(), 0.0);  // e3 x zb
  Eigen::Matrix3d K;
  K << 0.0, -k.z(), k.y(), k.z(), 0.0, -k.x(), -k.y(), k.x(), 0.0;
  const double c = std::max(zb.z(), -1.0 + 1e-9);
  out.R = Eigen::Matrix3d::Identity() + K + K * K / (1.0 + c);
  return out;
}

struct Worst {
  double value;
  double time = 0.0;
  void max(double v, double t) {
    if (v > value) value = v, time = t;
  }
  void min(double v, double t) {
    if (v < value) value = v, time = t;
  }
};

}  // namespace

VerifyReport verifyTrajectory(const Trajectory& traj, const VerifyTarget& target,
                              const VerifyLimits& limits, const VerifyParams& params) {
  VerifyReport rep;
  auto fail = [&](const char* what, const std::string& msg) {
    rep.ok = false;
    rep.failed = what;
    rep.message = msg;
    return rep;
  };
  std::string err = limits.validate();
  if (err.empty()) err = params.validate();
  if (err.empty() && !(target.robot_radius >= 0.0)) err = "verify: robot_radius must be >= 0";
  if (err.empty() && target.check_goal &&
      (!target.goal.allFinite() || !(target.goal_tolerance >= 0.0) ||
       !target.goal_velocity.allFinite() || !(target.goal_velocity_tolerance >= 0.0)))
    err = "verify: the goal and its velocity must be finite and their tolerances >= 0";
  if (!err.empty()) return fail("params", err);
  bool finite = !traj.empty();
  for (size_t i = 0; finite && i < traj.numPieces(); ++i)
    finite = std::isfinite(traj.durations()[i]) && traj.durations()[i] >= 0.0 &&
             traj.coeffs()[i].allFinite();
  if (!finite) return fail("finite", "verify: trajectory is empty or has non-finite data");
  if (traj.duration() / params.max_time_step > static_cast<double>(params.max_samples))
    return fail("samples", "verify: trajectory too long for the sampling step");

  const bool use_points = target.points && target.points->size() > 0;
  const double floor_z = target.bounds.lo.z();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Worst clearance{kInf}, floor_cl{kInf}, outside{0.0};
  Worst speed{0.0}, acc{0.0}, thr_max{0.0}, thr_min{kInf}, rate{0.0}, tilt{0.0};
  double prev_d = kInf, prev_fz = kInf;
  bool have_prev = false;
  double pending_arc = 0.0;  // arc bound from the previous sample to the current one

  double t0 = 0.0;
  for (size_t piece = 0; piece < traj.numPieces(); ++piece) {
    const double T = traj.durations()[piece];
    const Trajectory::Coeffs& c = traj.coeffs()[piece];
    const double A = accelerationBound(c, T);
    double tau = 0.0;
    for (;;) {
      const PieceEval e = evalPiece(c, tau);
      const double t = t0 + tau;
      ++rep.samples;
      if (rep.samples > params.max_samples)
        return fail("samples", "verify: more samples than verify.max_samples");
      // Clearance (points and floor): bound over the arc from the previous sample.
      const double d = use_points ? target.points->nearest(e.p) : kInf;
      const double fz = e.p.z() - floor_z;
      if (have_prev) {
        clearance.min(0.5 * (d + prev_d - pending_arc), t);
        floor_cl.min(0.5 * (fz + prev_fz - pending_arc), t);
      } else {
        clearance.min(d, t);
        floor_cl.min(fz, t);
      }
      prev_d = d;
      prev_fz = fz;
      have_prev = true;
      // Bounds of the centre (sides and top; the floor is an obstacle above).
      const Vec3 below = (target.bounds.lo - e.p).cwiseMax(0.0);
      const Vec3 above = (e.p - target.bounds.hi).cwiseMax(0.0);
      outside.max(std::max(below.maxCoeff(), above.maxCoeff()), t);
      // Limits.
      speed.max(e.v.norm(), t);
      acc.max(e.a.norm(), t);
      const Attitude att = attitudeOf(e, limits);
      thr_max.max(att.thrust, t);
      thr_min.min(att.thrust, t);
      tilt.max(std::acos(std::clamp(att.R(2, 2), -1.0, 1.0)), t);
      // Body rate: w^ = R^T dR/dt by central differences inside the piece (one-sided at its
      // ends, so the jerk discontinuity at a knot is not smeared across it).
      const double h = params.derivative_step;
      const double ta = std::max(0.0, tau - h), tb = std::min(T, tau + h);
      if (tb > ta) {
        const Eigen::Matrix3d dR =
            (attitudeOf(evalPiece(c, tb), limits).R - attitudeOf(evalPiece(c, ta), limits).R) /
            (tb - ta);
        const Eigen::Matrix3d W = att.R.transpose() * dR;
        const Vec3 w(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)),
                     0.5 * (W(1, 0) - W(0, 1)));
        rate.max(w.norm(), t);
      }
      if (tau >= T) break;
      // Next step: arc <= |v| dt + A dt^2 / 2 <= max_arc_step.
      const double vn = e.v.norm(), s = params.max_arc_step;
      double dt = A > 1e-12 ? (std::sqrt(vn * vn + 2.0 * A * s) - vn) / A
                            : (vn > 1e-12 ? s / vn : params.max_time_step);
      dt = std::min(dt, params.max_time_step);
      const double next = std::min(T, tau + dt);
      pending_arc = vn * (next - tau) + 0.5 * A * (next - tau) * (next - tau);
      rep.max_arc_step = std::max(rep.max_arc_step, pending_arc);
      tau = next;
    }
    t0 += T;
    pending_arc = 0.0;  // the next piece starts at the same point
  }

  rep.min_clearance = clearance.value;
  rep.min_clearance_time = clearance.time;
  rep.min_floor_clearance = floor_cl.value;
  rep.max_speed = speed.value;
  rep.max_acc = acc.value;
  rep.max_thrust = thr_max.value;
  rep.min_thrust = thr_min.value;
  rep.max_body_rate = rate.value;
  rep.max_tilt = tilt.value;
  if (target.check_goal) {
    const PieceEval end = evalPiece(traj.coeffs().back(), traj.durations().back());
    rep.goal_distance = (end.p - target.goal).norm();
    rep.goal_velocity_error = std::min((end.v - target.goal_velocity).norm(), end.v.norm());
  }

  const double up = 1.0 + limits.relative_tol, down = 1.0 - limits.relative_tol;
  char buf[256];
  struct Item {
    const char* name;
    bool ok;
    double value, allowed, time;
    const char* unit;
  };
  const Item items[] = {
      {"clearance", !use_points || clearance.value >= target.robot_radius, clearance.value,
       target.robot_radius, clearance.time, "m"},
      {"floor", !target.floor_is_obstacle || floor_cl.value >= target.robot_radius,
       floor_cl.value, target.robot_radius, floor_cl.time, "m"},
      {"bounds", outside.value <= 0.0, outside.value, 0.0, outside.time, "m"},
      {"speed", speed.value <= limits.v_max * up, speed.value, limits.v_max * up, speed.time,
       "m/s"},
      {"acceleration", !limits.check_acceleration || acc.value <= limits.a_max * up, acc.value,
       limits.a_max * up, acc.time, "m/s^2"},
      {"thrust_max", thr_max.value <= limits.thrust_max * up, thr_max.value,
       limits.thrust_max * up, thr_max.time, "N"},
      {"thrust_min", thr_min.value >= limits.thrust_min * down, thr_min.value,
       limits.thrust_min * down, thr_min.time, "N"},
      {"body_rate", rate.value <= limits.body_rate_max * up, rate.value,
       limits.body_rate_max * up, rate.time, "rad/s"},
      {"tilt", tilt.value <= limits.tilt_max * up, tilt.value, limits.tilt_max * up, tilt.time,
       "rad"},
      {"goal", !target.check_goal || rep.goal_distance <= target.goal_tolerance,
       rep.goal_distance, target.goal_tolerance, traj.duration(), "m"},
      {"goal_velocity",
       !target.check_goal || rep.goal_velocity_error <= target.goal_velocity_tolerance,
       rep.goal_velocity_error, target.goal_velocity_tolerance, traj.duration(), "m/s"},
  };
  rep.ok = true;
  for (const Item& it : items) {
    if (it.ok) continue;
    std::snprintf(buf, sizeof(buf), "%s %.4g %s (allowed %.4g %s) at t = %.3f s", it.name,
                  it.value, it.unit, it.allowed, it.unit, it.time);
    if (rep.ok) {
      rep.ok = false;
      rep.failed = it.name;
      rep.message = buf;
    } else {
      rep.message += std::string("; ") + buf;
    }
  }
  if (rep.ok) rep.message = "ok";
  return rep;
}

}  // namespace quadplan
