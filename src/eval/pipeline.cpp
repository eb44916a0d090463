#include "quadplan/eval/pipeline.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "quadplan/core/log.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/frontend/time_parametrization.h"
#include "quadplan/mapgen/feasibility.h"

namespace quadplan {

std::string PipelineParams::validate() const {
  std::string e = grid.validate();
  if (!e.empty()) return e;
  e = limits.validate();
  if (!e.empty()) return e;
  if (!(inflation >= 0.0)) return "inflation must be >= 0";
  if (!(goal_tolerance >= 0.0)) return "goal_tolerance must be >= 0";
  if (!(goal_margin >= 0.0) || !std::isfinite(goal_margin)) return "goal_margin must be >= 0";
  if (!(frontend_timeout > 0.0) || !(corridor_timeout > 0.0) || !(backend_timeout > 0.0))
    return "stage timeouts must be positive";
  if (corridor.empty()) return "corridor generator name is empty";
  BudgetClock clock;
  if (!parseBudgetClock(budget_clock, &clock))
    return "budget_clock must be cpu or wall, not '" + budget_clock + "'";
  return "";
}

namespace {
const char* kFixedSections[] = {"pipeline", "time_parametrization", "check",  "limits",
                                "verify",   "vehicle",              "tracker", "flight"};

template <class P>
bool readSection(const YAML::Node& root, const char* key, P* p, std::string* err) {
  if (!readYaml(root[key], p, err)) {
    *err = std::string(key) + "." + *err;
    return false;
  }
  *err = p->validate();
  if (!err->empty()) *err = std::string(key) + ": " + *err;
  return err->empty();
}

bool isPlannerName(const std::string& n) {
  return frontEndRegistry().has(n) || corridorRegistry().has(n) || backEndRegistry().has(n);
}
}  // namespace

Result<PipelineConfig> PipelineConfig::fromYaml(const std::string& text) {
  using R = Result<PipelineConfig>;
  PipelineConfig c;
  if (text.empty()) return R::success(c);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return R::failure(Status::kInvalidInput, std::string("config: ") + e.what());
  }
  if (root.IsNull()) return R::success(c);
  if (!root.IsMap()) return R::failure(Status::kInvalidInput, "config: expected a mapping");
  std::string err;
  if (!readSection(root, "pipeline", &c.pipeline, &err) ||
      !readSection(root, "time_parametrization", &c.time_param, &err) ||
      !readSection(root, "check", &c.check, &err) ||
      !readSection(root, "limits", &c.limits, &err) ||
      !readSection(root, "verify", &c.verify, &err) ||
      !readSection(root, "vehicle", &c.vehicle, &err) ||
      !readSection(root, "tracker", &c.tracker, &err) ||
      !readSection(root, "flight", &c.flight, &err))
    return R::failure(Status::kInvalidInput, "config: " + err);
  // One speed limit: the check's v_max follows the planners' (a second, silently overridden
  // value would be a parameter read but ignored).
  if (root["limits"] && root["limits"]["v_max"] &&
      c.limits.v_max != c.pipeline.limits.v_max)
    return R::failure(Status::kInvalidInput,
                      "config: limits.v_max differs from pipeline.limits.v_max; set the speed "
                      "limit once, in pipeline.limits");
  c.limits.v_max = c.pipeline.limits.v_max;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    bool fixed = false;
    for (const char* s : kFixedSections) fixed = fixed || key == s;
    if (fixed) continue;
    if (!isPlannerName(key))
      return R::failure(Status::kInvalidInput,
                        "config: unknown section '" + key +
                            "' (not a parameter group or a registered planner)");
    YAML::Emitter out;
    out << kv.second;
    c.planner_yaml[key] = out.c_str();
  }
  return R::success(c);
}

Result<PipelineConfig> PipelineConfig::fromFile(const std::string& path) {
  YAML::Node root;
  std::string err;  // a directory, a multi-document file, ... are refused here
  if (!loadYamlDocument(path, &root, &err))
    return Result<PipelineConfig>::failure(Status::kIoError, err);
  YAML::Emitter out;
  out << root;
  return fromYaml(out.c_str());
}

std::string PipelineConfig::plannerYaml(const std::string& name) const {
  auto it = planner_yaml.find(name);
  return it == planner_yaml.end() ? std::string() : it->second;
}

Result<PlanningMap> buildPlanningMap(const std::vector<Vec3>& points, const PipelineParams& p,
                                     double radius) {
  const std::string err = p.validate();
  if (!err.empty()) return Result<PlanningMap>::failure(Status::kInvalidInput, err);
  if (!(radius > 0.0) || !std::isfinite(radius))
    return Result<PlanningMap>::failure(Status::kInvalidInput, "vehicle.radius must be positive");
  auto grid = VoxelGrid::create(p.grid);
  if (!grid.ok()) return Result<PlanningMap>::failureFrom(grid);
  PlanningMap m;
  Stopwatch sw;
  auto lap = [&sw]() {
    const double t = sw.seconds();
    sw = Stopwatch();
    return t;
  };
  m.insert_stats = grid.value.insertPoints(points);
  auto raw = std::make_shared<VoxelGrid>(std::move(grid.value));
  m.prep_times.voxelise = lap();
  const double plan_radius = radius + p.inflation;
  auto inflated = std::make_shared<VoxelGrid>(
      raw->inflated(plan_radius, truncatedDistanceField(*raw, plan_radius)));
  inflated->markFloor(plan_radius);
  m.inflated = inflated;
  m.prep_times.distance_field = lap();
  m.collision = std::make_shared<VoxelGrid>(raw->clearanceGrid(radius, true));
  m.prep_times.collision_grid = lap();
  m.raw = raw;
  m.points = std::make_shared<const RawPointIndex>(points);
  m.prep_times.point_index = lap();
  return Result<PlanningMap>::success(m);
}

Problem frontEndProblem(const PlanningMap& map, const State& start, const State& goal,
                        uint64_t seed, const PipelineConfig& cfg) {
  Problem prob;
  prob.start = start;
  prob.goal = goal;
  prob.map = map.inflated;
  prob.limits = cfg.pipeline.limits;
  prob.goal_tolerance = cfg.pipeline.frontEndGoalTolerance();
  prob.seed = seed;
  return prob;
}

Result<Path> runFrontEndStage(FrontEnd& frontend, const PlanningMap& map, const State& start,
                              const State& goal, uint64_t seed, const PipelineConfig& cfg) {
  const Problem prob = frontEndProblem(map, start, goal, seed, cfg);
  BudgetClock clock = BudgetClock::kThreadCpu;
  parseBudgetClock(cfg.pipeline.budget_clock, &clock);  // validated with the config
  Stopwatch sw;
  Result<Path> r =
      frontend.plan(prob, StopCondition::afterSeconds(cfg.pipeline.frontend_timeout, clock));
  r.stats["time"] = sw.seconds();
  r.stats["cpu_time"] = sw.cpuSeconds();
  if (!r.ok()) return r;
  if (r.value.empty())
    return Result<Path>::failure(Status::kInternalError,
                                 frontend.name() + " returned an empty path");
  if (!r.value.timed()) {
    auto timed = timeParametrize(r.value, cfg.pipeline.limits, cfg.time_param, start, goal);
    if (!timed.ok()) {
      Result<Path> f = Result<Path>::failureFrom(timed);
      f.stats = r.stats;
      f.message = "time parametrisation: " + timed.message;
      return f;
    }
    r.value = timed.value;
  }
  r.stats["points"] = static_cast<double>(r.value.size());  // of the timed reference
  return r;
}

namespace {
// Knot i of a timed path as a full state (missing derivatives are zero).
State boundaryState(const Path& p, size_t i) {
  State s;
  s.pos = p.positions[i];
  if (p.velocities.size() == p.size()) s.vel = p.velocities[i];
  if (p.accelerations.size() == p.size()) s.acc = p.accelerations[i];
  if (p.timed()) s.t = p.times[i];
  return s;
}

// Where the back-end must end: the path's last position and time, the requested velocity,
// no acceleration.
State requestedEnd(const Path& p, const Vec3& goal_velocity) {
  State s = boundaryState(p, p.size() - 1);
  s.vel = goal_velocity;
  s.acc = Vec3::Zero();
  return s;
}
}  // namespace

Result<Corridor> runCorridorStage(CorridorGenerator& gen, const Path& timed_path,
                                  const PlanningMap& map, const PipelineConfig& cfg) {
  Stopwatch sw;
  Result<Corridor> r = gen.generate(timed_path, *map.inflated,
                                    StopCondition::afterSeconds(cfg.pipeline.corridor_timeout));
  r.stats["time"] = sw.seconds();
  r.stats["cpu_time"] = sw.cpuSeconds();
  if (r.ok()) r.stats["polytopes"] = static_cast<double>(r.value.size());
  return r;
}

Result<Trajectory> runBackEndStage(BackEnd* backend, const Path& timed_path,
                                   const Corridor& corridor, const PlanningMap& map,
                                   const PipelineConfig& cfg, const Vec3& goal_velocity) {
  Stopwatch sw;
  if (!backend) {
    Trajectory t = timedPathToTrajectory(timed_path);
    auto r = t.empty() ? Result<Trajectory>::failure(Status::kInvalidInput,
                                                     "reference has fewer than two timed points")
                       : Result<Trajectory>::success(t);
    r.stats["time"] = sw.seconds();
    return r;
  }
  BackEndInput in;
  in.start = boundaryState(timed_path, 0);
  in.goal = requestedEnd(timed_path, goal_velocity);
  in.reference = timed_path;
  in.corridor = corridor;
  in.limits = cfg.pipeline.limits;
  in.map = map.collision;
  in.vehicle = cfg.vehicle;
  Result<Trajectory> r =
      backend->optimize(in, StopCondition::afterSeconds(cfg.pipeline.backend_timeout));
  r.stats["time"] = sw.seconds();
  r.stats["cpu_time"] = sw.cpuSeconds();
  return r;
}

TrajectoryCheckReport runValidationStage(const Trajectory& traj, const Path& timed_path,
                                         const PlanningMap& map, const PipelineConfig& cfg,
                                         const Vec3& goal_velocity) {
  CheckTarget target;
  target.start = boundaryState(timed_path, 0);
  target.goal = requestedEnd(timed_path, goal_velocity);
  target.map = map.collision.get();
  target.vehicle = cfg.vehicle;
  return checkTrajectory(traj, target, cfg.limits, cfg.check);
}

VerifyReport runVerifyStage(const Trajectory& traj, const PlanningMap& map,
                            const PipelineConfig& cfg, const Vec3* goal,
                            const Vec3& goal_velocity) {
  VerifyLimits L;
  L.v_max = cfg.limits.v_max;
  L.a_max = cfg.limits.a_max;
  L.check_acceleration = cfg.limits.check_acceleration;
  // The vehicle's collective thrust range (the check's rule: the lower end raised to the floor).
  L.thrust_min = std::max(cfg.limits.thrust_min_floor, cfg.vehicle.minTotalThrust());
  L.thrust_max = cfg.vehicle.maxTotalThrust();
  L.body_rate_max = cfg.limits.body_rate_max;
  L.tilt_max = cfg.limits.tilt_max;
  L.relative_tol = cfg.check.relative_tol;
  L.mass = cfg.vehicle.mass;
  L.gravity = cfg.vehicle.gravity;
  L.drag_h = 0.5 * (cfg.vehicle.drag_coefficient.x() + cfg.vehicle.drag_coefficient.y());
  L.drag_v = cfg.vehicle.drag_coefficient.z();
  VerifyTarget target;
  target.points = map.points.get();
  target.robot_radius = cfg.vehicle.radius;
  target.bounds = map.raw->box();
  target.floor_is_obstacle = true;
  if (goal) {
    target.check_goal = true;
    target.goal = *goal;
    target.goal_tolerance = cfg.pipeline.goal_tolerance;
    target.goal_velocity = goal_velocity;
    target.goal_velocity_tolerance = cfg.check.endpoint_vel_tol;
  }
  return verifyTrajectory(traj, target, L, cfg.verify);
}

std::vector<std::string> backEndNames() {
  std::vector<std::string> n = backEndRegistry().names();
  n.push_back("none");
  return n;
}

namespace {
void failStage(EpisodeResult* e, const std::string& stage, Status s) {
  e->failed_stage = stage;
  e->status = stage + ":" + toString(s);
}
template <class T>
void record(EpisodeResult* e, const std::string& stage, const Result<T>& r) {
  auto it = r.stats.find("time");
  e->stages[stage] = toRecord(r, it == r.stats.end() ? 0.0 : it->second);
}
}  // namespace

EpisodeResult runEpisode(const PlanningMap& map, const EpisodeRequest& req,
                         const PipelineConfig& cfg) {
  EpisodeResult e;
  auto frontend = frontEndRegistry().create(req.frontend);
  if (!frontend) {
    e.stages["frontend"] = {Status::kUnknownName, 0.0,
                            "unknown front-end '" + req.frontend + "' (known: " +
                                frontEndRegistry().namesJoined() + ")",
                            {}};
    failStage(&e, "frontend", Status::kUnknownName);
    return e;
  }
  std::unique_ptr<BackEnd> backend;
  if (req.backend != "none") {
    backend = backEndRegistry().create(req.backend);
    if (!backend) {
      e.stages["backend"] = {Status::kUnknownName, 0.0,
                             "unknown back-end '" + req.backend + "' (known: " +
                                 backEndRegistry().namesJoined() + ", none)",
                             {}};
      failStage(&e, "backend", Status::kUnknownName);
      return e;
    }
  }
  auto corridor_gen = corridorRegistry().create(cfg.pipeline.corridor);
  if (!corridor_gen) {
    e.stages["corridor"] = {Status::kUnknownName, 0.0,
                            "unknown corridor generator '" + cfg.pipeline.corridor + "'", {}};
    failStage(&e, "corridor", Status::kUnknownName);
    return e;
  }
  // configure() errors are bad input for that stage.
  const std::pair<std::string, std::string> cfg_errors[] = {
      {"frontend", frontend->configure(cfg.plannerYaml(req.frontend))},
      {"corridor", corridor_gen->configure(cfg.plannerYaml(cfg.pipeline.corridor))},
      {"backend", backend ? backend->configure(cfg.plannerYaml(req.backend)) : std::string()}};
  for (const auto& ce : cfg_errors)
    if (!ce.second.empty()) {
      e.stages[ce.first] = {Status::kInvalidInput, 0.0, ce.second, {}};
      failStage(&e, ce.first, Status::kInvalidInput);
      return e;
    }
  e.applied_params[req.frontend] = frontend->paramsYaml();
  e.applied_params[cfg.pipeline.corridor] = corridor_gen->paramsYaml();
  if (backend) e.applied_params[req.backend] = backend->paramsYaml();

  auto path = runFrontEndStage(*frontend, map, req.start, req.goal, req.seed, cfg);
  record(&e, "frontend", path);
  if (!path.ok()) {
    failStage(&e, "frontend", path.status);
    return e;
  }
  e.path = path.value;
  e.distance_to_goal = (e.path.positions.back() - req.goal.pos).norm();

  auto corridor = runCorridorStage(*corridor_gen, e.path, map, cfg);
  record(&e, "corridor", corridor);
  if (!corridor.ok()) {
    failStage(&e, "corridor", corridor.status);
    return e;
  }
  e.corridor = corridor.value;

  auto traj = runBackEndStage(backend.get(), e.path, e.corridor, map, cfg, req.goal.vel);
  record(&e, "backend", traj);
  if (!traj.ok()) {
    failStage(&e, "backend", traj.status);
    return e;
  }
  e.trajectory = traj.value;
  e.distance_to_goal = (e.trajectory.evaluate(e.trajectory.duration()) - req.goal.pos).norm();

  Stopwatch sw;
  e.check = runValidationStage(e.trajectory, e.path, map, cfg, req.goal.vel);
  StageRecord v{e.check->ok ? Status::kSuccess : Status::kValidationFailed,
                sw.seconds(),
                e.check->message,
                {{"samples", static_cast<double>(e.check->samples)},
                 {"max_speed", e.check->max_speed},
                 {"max_acc", e.check->max_acc},
                 {"cpu_time", sw.cpuSeconds()}}};
  e.stages["validation"] = v;

  // The independent verdict runs whatever the check said, so disagreements are counted.
  Stopwatch vw;
  e.verify = runVerifyStage(e.trajectory, map, cfg, &req.goal.pos, req.goal.vel);
  StageRecord vr{e.verify->ok ? Status::kSuccess : Status::kValidationFailed,
                 vw.seconds(),
                 e.verify->message,
                 {{"samples", static_cast<double>(e.verify->samples)},
                  {"min_clearance", e.verify->min_clearance},
                  {"min_floor_clearance", e.verify->min_floor_clearance},
                  {"max_arc_step", e.verify->max_arc_step},
                  {"disagrees_with_check", e.verdicts_disagree() ? 1.0 : 0.0},
                  {"cpu_time", vw.cpuSeconds()}}};
  e.stages["verify"] = vr;
  if (!e.check->ok) {
    failStage(&e, "validation", Status::kValidationFailed);
    return e;
  }
  if (!e.verify->ok) {
    failStage(&e, "verify", Status::kValidationFailed);
    return e;
  }
  e.status = "success";

  if (req.fly) {
    Stopwatch fw;
    // The flight's noise and gusts come from the run seed, as in ROS mode (SetState.seed).
    FlightOptions flight_options = cfg.flight;
    flight_options.seed = req.seed;
    auto flight = flyTrajectory(e.trajectory, map.raw.get(), cfg.vehicle, cfg.tracker,
                                flight_options, &req.goal.pos, cfg.pipeline.goal_tolerance);
    StageRecord f{flight.status, fw.seconds(), flight.message, flight.stats};
    if (!flight.ok()) {
      e.stages["flight"] = f;
      failStage(&e, "flight", flight.status);
      return e;
    }
    e.flight = flight.value;
    // A flown run succeeds only if the vehicle neither crashed nor missed the goal.
    if (flight.value.crashed) {
      f.message = "crashed: " + flight.value.crash_reason;
      e.failed_stage = "flight";
      e.status = "flight:crashed";
    } else if (!flight.value.reached_goal) {
      f.message = "goal not reached";
      e.failed_stage = "flight";
      e.status = "flight:goal_not_reached";
    }
    e.stages["flight"] = f;
  }
  return e;
}

}  // namespace quadplan
