#include "quadplan/control/tracker.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace quadplan {

namespace {
double yawOf(const Eigen::Quaterniond& q) {
  const Vec3 fwd = q * Vec3::UnitX();
  return std::atan2(fwd.y(), fwd.x());
}
double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}  // namespace

const char* toString(TrackerMode m) {
  switch (m) {
    case TrackerMode::kIdle:
      return "idle";
    case TrackerMode::kTakeoff:
      return "takeoff";
    case TrackerMode::kHover:
      return "hover";
    case TrackerMode::kGoto:
      return "goto";
    case TrackerMode::kTrajectory:
      return "trajectory";
    case TrackerMode::kLand:
      return "land";
    case TrackerMode::kEstop:
      return "estop";
  }
  return "unknown";
}

Tracker::Tracker(const VehicleModel& vehicle, const TrackerParams& params)
    : controller_(vehicle, params), vp_(vehicle), tp_(params) {}

bool Tracker::airborne() const { return report_.armed && report_.mode != TrackerMode::kLand; }

Result<uint32_t> Tracker::refuse(const std::string& why) {
  report_.message = why;
  return Result<uint32_t>::failure(Status::kInvalidInput, why);
}

Result<uint32_t> Tracker::accept(TrackerMode mode, const std::string& name) {
  report_.mode = mode;
  report_.command = name;
  report_.command_id += 1;
  report_.command_done = false;
  report_.command_time = t_;
  report_.tracking_error_mean = 0.0;
  report_.tracking_error_max = 0.0;
  report_.message.clear();
  error_sum_ = 0.0;
  error_count_ = 0;
  touchdown_since_ = -1.0;
  return Result<uint32_t>::success(report_.command_id);
}

void Tracker::finish(TrackerMode next, const std::string& message) {
  report_.mode = next;
  report_.command_done = true;
  report_.message = message;
}

void Tracker::holdHere(const Vec3& pos, double yaw) {
  kind_ = RefKind::kHold;
  hold_pos_ = pos;
  yaw0_ = wrapAngle(yaw);
  dyaw_ = 0.0;
}

Result<uint32_t> Tracker::takeoff(double height) {
  if (!has_state_) return refuse("takeoff refused: no state received yet");
  if (report_.armed) return refuse("takeoff refused: already armed (use goto)");
  const double h = height > 0.0 ? height : tp_.supervisor.takeoff_height;
  if (!std::isfinite(h)) return refuse("takeoff refused: non-finite height");
  State start;
  start.pos = state_.pos;
  const double T = std::max(tp_.supervisor.min_move_duration, h / tp_.supervisor.takeoff_speed);
  plan_ = minimumJerkMove(start, state_.pos + Vec3(0.0, 0.0, h), T);
  plan_t0_ = t_;
  kind_ = RefKind::kPlan;
  yaw0_ = yawOf(state_.att);
  dyaw_ = 0.0;
  report_.armed = true;
  report_.instability.clear();
  return accept(TrackerMode::kTakeoff, "takeoff");
}

Result<uint32_t> Tracker::hover() {
  if (!has_state_) return refuse("hover refused: no state received yet");
  holdHere(state_.pos, report_.armed ? report_.ref.yaw : yawOf(state_.att));
  report_.armed = true;
  report_.instability.clear();
  auto r = accept(TrackerMode::kHover, "hover");
  finish(TrackerMode::kHover, "holding position");
  return r;
}

Result<uint32_t> Tracker::goTo(const Vec3& target, double yaw, double duration) {
  if (!has_state_ || !airborne()) return refuse("goto refused: not flying (take off first)");
  if (!target.allFinite() || !std::isfinite(yaw) || !std::isfinite(duration))
    return refuse("goto refused: non-finite target, yaw or duration");
  State start;
  start.pos = report_.ref.pos;
  start.vel = report_.ref.vel;
  start.acc = report_.ref.acc;
  const double dist = (target - start.pos).norm();
  const double T =
      duration > 0.0 ? duration
                     : std::max(tp_.supervisor.min_move_duration, dist / tp_.supervisor.goto_speed);
  plan_ = minimumJerkMove(start, target, T);
  plan_t0_ = t_;
  kind_ = RefKind::kPlan;
  yaw0_ = report_.ref.yaw;
  dyaw_ = wrapAngle(yaw - yaw0_);
  return accept(TrackerMode::kGoto, "goto");
}

Result<uint32_t> Tracker::followTrajectory(const Trajectory& traj, double start_time) {
  if (!has_state_ || !airborne()) return refuse("trajectory refused: not flying (take off first)");
  const std::string bad = checkTrajectory(traj);
  if (!bad.empty()) return refuse("trajectory refused: " + bad);
  if (!std::isfinite(start_time)) return refuse("trajectory refused: non-finite start time");
  const Vec3 join = traj.evaluate(std::max(0.0, t_ - start_time), 0);
  const double gap = (join - state_.pos).norm();
  if (gap > tp_.supervisor.max_start_distance) {
    std::ostringstream os;
    os << "trajectory refused: it starts " << gap << " m from the vehicle (max "
       << tp_.supervisor.max_start_distance << " m)";
    return refuse(os.str());
  }
  // Until start_time the current reference position is held.
  const Vec3 hold = report_.ref.pos;
  const double yaw = report_.ref.yaw;
  holdHere(hold, yaw);
  plan_ = traj;
  plan_t0_ = start_time;
  kind_ = RefKind::kPlan;
  return accept(TrackerMode::kTrajectory, "trajectory");
}

Result<uint32_t> Tracker::land() {
  if (!has_state_ || !airborne()) return refuse("land refused: not flying");
  kind_ = RefKind::kDescend;
  descend_from_ =
      Vec3(state_.pos.x(), state_.pos.y(), std::min(state_.pos.z(), report_.ref.pos.z()));
  yaw0_ = report_.ref.yaw;
  dyaw_ = 0.0;
  plan_t0_ = t_;
  return accept(TrackerMode::kLand, "land");
}

uint32_t Tracker::estop() {
  report_.armed = false;
  accept(TrackerMode::kEstop, "estop");
  finish(TrackerMode::kEstop, "emergency stop: motors off");
  holdHere(state_.pos, yawOf(state_.att));
  return report_.command_id;
}

Reference Tracker::referenceAt(double t) const {
  Reference r;
  switch (kind_) {
    case RefKind::kHold:
      r.pos = hold_pos_;
      r.yaw = yaw0_;
      break;
    case RefKind::kPlan: {
      if (t < plan_t0_) {  // trajectory not started yet
        r.pos = hold_pos_;
        r.yaw = yaw0_;
        break;
      }
      const double T = plan_.duration();
      const double tau = t - plan_t0_;
      r = sampleTrajectory(plan_, tau);
      // Yaw follows the minimum-jerk profile s(x) = 10x^3 - 15x^4 + 6x^5 over the plan.
      const double x = std::clamp(tau / T, 0.0, 1.0);
      const double s = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
      const double ds = 30.0 * x * x * (1.0 - x) * (1.0 - x) / T;
      r.yaw = wrapAngle(yaw0_ + dyaw_ * s);
      r.yaw_rate = (x > 0.0 && x < 1.0) ? dyaw_ * ds : 0.0;
      break;
    }
    case RefKind::kDescend:
      r.pos = descend_from_ - Vec3(0.0, 0.0, tp_.supervisor.land_speed * (t - plan_t0_));
      r.vel = Vec3(0.0, 0.0, -tp_.supervisor.land_speed);
      r.yaw = yaw0_;
      break;
  }
  return r;
}

TrackerOutput Tracker::update(double t, const VehicleState& s) {
  t_ = t;
  state_ = s;
  has_state_ = true;
  TrackerOutput out;
  const Reference ref = report_.armed ? referenceAt(t) : Reference{s.pos};
  out.ref = ref;
  report_.ref = ref;
  if (!report_.armed) {
    report_.tracking_error = 0.0;
    return out;
  }
  out.control = controller_.compute(s, ref);
  out.rpm = out.control.mix.rpm;
  out.armed = true;
  if ((tp_.stability_tilt > 0.0 || tp_.stability_error > 0.0) && report_.instability.empty()) {
    // The commanded tilt never exceeds max_tilt: a measured tilt far beyond it means the loop
    // lost the vehicle (too much latency, too little inner-loop bandwidth, ...). Said once.
    const double tilt =
        std::acos(std::clamp((s.att.normalized() * Vec3::UnitZ()).z(), -1.0, 1.0));
    const double err = (s.pos - ref.pos).norm();
    // The error bound holds while a reference moves; not after a plan that ends in motion
    // (the reference stops dead there and any vehicle overshoots).
    const bool following = kind_ == RefKind::kPlan && t >= plan_t0_ &&
                           t <= plan_t0_ + plan_.duration();
    const bool tilted = tp_.stability_tilt > 0.0 && tilt > tp_.stability_tilt;
    if (tilted || (tp_.stability_error > 0.0 && err > tp_.stability_error && following)) {
      std::ostringstream os;  // built only on failure: this runs at the control rate
      if (tilted)
        os << "unstable: tilt " << tilt * 180.0 / M_PI << " deg exceeds stability_tilt "
           << tp_.stability_tilt * 180.0 / M_PI << " deg at t=" << t << " s";
      else
        os << "unstable: tracking error " << err << " m exceeds stability_error "
           << tp_.stability_error << " m at t=" << t << " s";
      report_.instability = os.str();
      report_.message = report_.instability;
    }
  }

  const double err = (s.pos - ref.pos).norm();
  report_.tracking_error = err;
  const bool started = !(kind_ == RefKind::kPlan && t < plan_t0_);
  if (!report_.command_done && started) {
    error_sum_ += err;
    ++error_count_;
    report_.tracking_error_mean = error_sum_ / static_cast<double>(error_count_);
    report_.tracking_error_max = std::max(report_.tracking_error_max, err);
  }

  const SupervisorParams& sp = tp_.supervisor;
  if (kind_ == RefKind::kPlan && !report_.command_done) {
    const double t_end = plan_t0_ + plan_.duration();
    if (t >= t_end) {
      const Vec3 end = plan_.evaluate(plan_.duration(), 0);
      const bool settled = (s.pos - end).norm() <= sp.done_position_tolerance &&
                           s.vel.norm() <= sp.done_velocity_tolerance;
      if (settled || t >= t_end + sp.settle_timeout) {
        holdHere(end, wrapAngle(yaw0_ + dyaw_));
        finish(TrackerMode::kHover,
               std::string(report_.command) + (settled ? " done" : " done (settle timeout)"));
      }
    }
  }
  if (kind_ == RefKind::kDescend) {
    // Touchdown: the vehicle stopped while the reference kept going down.
    const bool blocked =
        s.vel.norm() < sp.touchdown_velocity && s.pos.z() - ref.pos.z() > sp.touchdown_depth;
    if (!blocked) {
      touchdown_since_ = -1.0;
    } else if (touchdown_since_ < 0.0) {
      touchdown_since_ = t;
    }
    if (blocked && t - touchdown_since_ >= sp.touchdown_time) {
      report_.armed = false;
      holdHere(s.pos, yawOf(s.att));
      finish(TrackerMode::kIdle, "landed: motors off");
      out.armed = false;
      out.rpm.setZero();
    }
  }
  return out;
}

}  // namespace quadplan
