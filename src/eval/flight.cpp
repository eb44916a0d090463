#include "quadplan/eval/flight.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "quadplan/control/tracker.h"
#include "quadplan/dynamics/flatness.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/sim/odometry.h"
#include "quadplan/sim/simulator.h"

namespace quadplan {

std::string FlightOptions::validate() const {
  if (!std::isfinite(sim_rate) || sim_rate <= 0.0) return "flight.sim_rate must be positive";
  if (!std::isfinite(control_rate) || control_rate <= 0.0 || control_rate > sim_rate)
    return "flight.control_rate must be positive and <= sim_rate";
  const double ratio = sim_rate / control_rate;
  if (std::abs(ratio - std::round(ratio)) > 1e-9)
    return "flight.sim_rate must be an integer multiple of flight.control_rate";
  if (!std::isfinite(hover_after) || hover_after < 0.0) return "flight.hover_after must be >= 0";
  if (!std::isfinite(divergence_error) || divergence_error <= 0.0)
    return "flight.divergence_error must be positive";
  if (!std::isfinite(log_rate) || log_rate < 0.0) return "flight.log_rate must be >= 0";
  if (!(powertrain_efficiency > 0.0 && powertrain_efficiency <= 1.0))
    return "flight.powertrain_efficiency must be in (0, 1]";
  if (profile != "ideal" && profile != "mocap")
    return "flight.profile must be 'ideal' or 'mocap' (got '" + profile + "')";
  for (const char* name : {"ideal", "mocap"}) {
    const std::string e = (std::string(name) == "ideal" ? ideal : mocap).validate();
    if (!e.empty()) return std::string("flight.") + name + "." + e;
  }
  return "";
}

SphereCollisionChecker::SphereCollisionChecker(const VoxelGrid& grid, double radius)
    : grid_(&grid), radius_(radius) {
  // A point anywhere in voxel 0 can come closer than r to some point of voxel o only if the
  // cube-to-cube distance (voxel units) sum_a max(0, |o_a| - 1)^2 is < r^2.
  const double r = radius / grid.resolution();
  const int n = static_cast<int>(std::ceil(r)) + 1;
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        double d2 = 0.0;
        for (int o : {i, j, k}) {
          const double d = std::max(0, std::abs(o) - 1);
          d2 += d * d;
        }
        if (d2 < r * r || (i == 0 && j == 0 && k == 0)) offsets_.emplace_back(i, j, k);
      }
}

bool SphereCollisionChecker::collides(const Vec3& p) const {
  const Vec3i c = grid_->toIndex(p);
  // offsets_ holds every voxel a point anywhere in voxel c can reach: with all of them free,
  // no point of c collides. A flight spends tens of steps per voxel, so this scans once per
  // voxel entered in free space.
  if (clear_voxel_valid_ && c == clear_voxel_) return false;
  const double r2 = radius_ * radius_;
  const double res = grid_->resolution();
  bool any_occupied = false;
  for (const Vec3i& o : offsets_) {
    const Vec3i v = c + o;
    if (!grid_->inBounds(v) || !grid_->occupied(v)) continue;
    any_occupied = true;
    // Distance from p to the voxel's cube: an inserted point may lie anywhere in it.
    const Vec3 lo = grid_->origin() + v.cast<double>() * res;
    const Vec3 d = (lo - p).cwiseMax(p - (lo + Vec3::Constant(res))).cwiseMax(0.0);
    if (d.squaredNorm() < r2 || (radius_ <= 0.0 && o == Vec3i::Zero())) return true;
  }
  if (!any_occupied) {
    clear_voxel_ = c;
    clear_voxel_valid_ = true;
  }
  return false;
}

namespace {
VehicleState measured(const OdometryEstimate& e) {
  VehicleState v;
  v.pos = e.pos;
  v.vel = e.vel;
  v.att = e.att;
  v.omega = e.omega;
  return v;
}
}  // namespace

Result<FlightResult> flyTrajectory(const Trajectory& traj, const VoxelGrid* raw_map,
                                   const VehicleModel& vehicle, const TrackerParams& tracker,
                                   const FlightOptions& options, const Vec3* goal,
                                   double goal_tolerance) {
  using R = Result<FlightResult>;
  Stopwatch watch;
  for (const std::string& err :
       {vehicle.validate(), tracker.validate(), options.validate(), checkTrajectory(traj)}) {
    if (!err.empty()) return R::failure(Status::kInvalidInput, "flyTrajectory: " + err);
  }
  if (goal && !goal->allFinite())
    return R::failure(Status::kInvalidInput, "flyTrajectory: non-finite goal");
  const bool check_map = raw_map && options.check_collision;
  if (check_map && raw_map->numVoxels() == 0)
    return R::failure(Status::kInvalidInput, "flyTrajectory: empty map grid");

  SimParams sp;
  sp.rate = options.sim_rate;
  const DisturbanceParams& dist = options.disturbance();
  const std::string sim_err = Simulator::check(vehicle, sp, dist);
  if (!sim_err.empty()) return R::failure(Status::kInvalidInput, "flyTrajectory: " + sim_err);
  const DisturbanceSeeds seeds = DisturbanceSeeds::fromRunSeed(options.seed);
  Simulator sim(vehicle, sp, dist, seeds.wind);
  OdometrySensor sensor(dist.odometry, sim.dt(), seeds.sensor);
  const double dt = sim.dt();
  const int ratio = static_cast<int>(std::lround(options.sim_rate / options.control_rate));
  const double T = traj.duration();
  const int64_t n_steps = static_cast<int64_t>(std::ceil((T + options.hover_after) / dt - 1e-9));
  const Vec3 goal_pos = goal ? *goal : traj.evaluate(T, 0);

  // Start exactly on the trajectory, in the flat-output state.
  const Reference ref0 = sampleTrajectory(traj, 0.0);
  FlatnessMap flatness(vehicle);
  const FlatState flat = flatness.forward(ref0.vel, ref0.acc, ref0.jerk, ref0.yaw, ref0.yaw_rate);
  SimState s0;
  s0.pos = ref0.pos;
  s0.vel = ref0.vel;
  s0.att = flat.attitude();
  s0.omega = flat.body_rate;
  s0.rpm = Mixer(vehicle).mix(flat.thrust, Vec3::Zero()).rpm;
  sim.setState(s0);
  sim.setCommand(s0.rpm, true);
  sensor.reset(0.0, s0);

  Tracker trk(vehicle, tracker);
  trk.update(0.0, measured(sensor.output()));
  trk.hover();
  const auto accepted = trk.followTrajectory(traj, 0.0);
  if (!accepted.ok())
    return R::failure(Status::kInternalError, "flyTrajectory: " + accepted.message);

  std::unique_ptr<SphereCollisionChecker> checker;
  if (check_map) checker = std::make_unique<SphereCollisionChecker>(*raw_map, vehicle.radius);

  FlightResult res;
  res.profile = options.profile;
  res.disturbance = dist;
  double err_sum = 0.0, energy_sum = 0.0, joules = 0.0;
  int64_t traj_samples = 0, control_steps = 0, saturated_steps = 0;
  double in_goal_since = -1.0;
  const int64_t log_every =
      options.log_rate > 0.0
          ? std::max<int64_t>(1, std::llround(options.sim_rate / options.log_rate))
          : 0;
  auto crash = [&](const std::string& why, double t, const Vec3& p) {
    if (res.crashed) return;
    res.crashed = true;
    res.crash_reason = why;
    res.crash_time = t;
    res.crash_position = p;
  };

  for (int64_t k = 0;; ++k) {
    const double t = k * dt;
    const SimState& s = sim.state();
    // --- metrics of the state at time t ---
    if (!s.pos.allFinite() || !s.vel.allFinite() || !s.att.coeffs().allFinite() ||
        !s.omega.allFinite()) {
      crash("non-finite simulator state", t, Vec3::Zero());
      break;
    }
    const Vec3 ref = traj.evaluate(std::min(t, T), 0);
    const double err = (s.pos - ref).norm();
    if (t <= T + 1e-12) {
      err_sum += err;
      res.tracking_error_max = std::max(res.tracking_error_max, err);
      energy_sum += s.rpm.array().cube().sum() / 4.0;
      if (t < T - 1e-12)
        joules += electricalPower(vehicle, s.rpm, options.powertrain_efficiency) * dt;
      ++traj_samples;
    }
    if (err > options.divergence_error) {
      std::ostringstream os;
      os << "diverged: tracking error " << err << " m";
      crash(os.str(), t, s.pos);
    }
    if (raw_map) {
      if (!raw_map->box().contains(s.pos)) res.left_map = true;
      // The floor is an obstacle like any other: the sphere must stay above it.
      if (sphereTouchesFloor(s.pos, raw_map->box().lo.z(), vehicle.radius))
        crash("touched the map floor", t, s.pos);
    }
    if (checker && checker->collides(s.pos)) crash("collision with the map", t, s.pos);
    if ((s.pos - goal_pos).norm() <= goal_tolerance) {
      if (in_goal_since < 0.0) in_goal_since = t;
    } else {
      in_goal_since = -1.0;
    }
    if (log_every > 0 && k % log_every == 0) {
      FlightSample fs;
      fs.t = t;
      fs.pos = s.pos;
      fs.vel = s.vel;
      fs.att = s.att;
      fs.ref_pos = ref;
      fs.rpm = s.rpm;
      res.log.push_back(fs);
    }
    res.flight_time = t;
    if (k == n_steps || (res.crashed && options.stop_on_crash)) break;
    // --- control at the tracker rate, then one simulator step ---
    if (k % ratio == 0) {
      const TrackerOutput out = trk.update(t, measured(sensor.output()));
      // The tracker's stability check fails loudly: the flight ends as a crash with its reason.
      if (!trk.report().instability.empty()) {
        crash(trk.report().instability, t, s.pos);
        if (options.stop_on_crash) break;
      }
      if (dist.attitudeInterface()) {
        sim.setAttitudeCommand(attitudeSetpoint(out.control), out.armed);
      } else {
        sim.setCommand(out.rpm, out.armed);
      }
      ++control_steps;
      if (out.control.mix.saturated) ++saturated_steps;
    }
    sim.step();
    sensor.observe(sim.time(), sim.state());
  }

  res.tracking_error_mean = traj_samples ? err_sum / traj_samples : 0.0;
  res.energy_rpm3 = traj_samples ? energy_sum / traj_samples : 0.0;
  res.energy_wh = joules / 3600.0;
  res.mean_power_w = T > 0.0 ? joules / std::min(T, std::max(res.flight_time, dt)) : 0.0;
  res.reached_goal = !res.crashed && in_goal_since >= 0.0;
  res.duration = res.reached_goal ? in_goal_since : res.flight_time;
  res.saturation_fraction =
      control_steps ? static_cast<double>(saturated_steps) / control_steps : 0.0;
  res.sim_steps = static_cast<int64_t>(std::llround(res.flight_time / dt));
  std::map<std::string, double> stats{{"sim_steps", static_cast<double>(res.sim_steps)},
                                      {"control_steps", static_cast<double>(control_steps)},
                                      {"flight_wall_time", watch.seconds()}};
  return R::success(std::move(res), std::move(stats));
}

}  // namespace quadplan
