// `plan`: one episode (front-end -> corridor -> back-end -> independent check [-> flight]) on a
// point-cloud map, printed as JSON. `list`: the registered planner names.
#include <cstdio>
#include <vector>

#include "args.h"
#include "common.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/map/cloud_io.h"
#include "quadplan/mapgen/mapgen.h"

namespace quadplan {
namespace cli {

namespace {
Json stageJson(const StageRecord& s) {
  Json j;
  j["status"] = toString(s.status);
  j["time"] = s.time;
  j["message"] = s.message;
  Json st = Json::object();
  for (const auto& kv : s.stats) st[kv.first] = finiteOrNull(kv.second);
  j["stats"] = st;
  return j;
}

Json corridorJson(const Corridor& c) {
  Json polys = Json::array();
  for (const auto& p : c.polytopes) {
    Json A = Json::array(), b = Json::array();
    for (int i = 0; i < p.numFaces(); ++i) {
      A.push_back(Json::array({p.A(i, 0), p.A(i, 1), p.A(i, 2)}));
      b.push_back(p.b(i));
    }
    polys.push_back({{"A", A}, {"b", b}});
  }
  Json tw = Json::array();
  for (const auto& w : c.time_windows) tw.push_back(Json::array({w.first, w.second}));
  return {{"polytopes", polys}, {"time_windows", tw}};
}

Json samplesJson(const Trajectory& t, double dt) {
  Json rows = Json::array();
  const double T = t.duration();
  const int n = static_cast<int>(std::floor(T / dt + 1e-9));
  for (int i = 0; i <= n + 1; ++i) {
    const double ti = i <= n ? i * dt : T;  // always end exactly at T
    if (i == n + 1 && std::abs(ti - n * dt) < 1e-12) break;
    const TrajectorySample s = t.sample(ti);
    rows.push_back(Json::array({ti, s.pos.x(), s.pos.y(), s.pos.z(), s.vel.x(), s.vel.y(),
                                s.vel.z(), s.acc.x(), s.acc.y(), s.acc.z()}));
  }
  return rows;
}

// The knot form as stored: rows [t, x, y, z, vx, vy, vz, ax, ay, az, qw, qx, qy, qz, wx, wy, wz]
// (attitude and body rate null when absent) and rotor thrust rows [t, f0, f1, f2, f3].
Json knotsJson(const KnotSequence& k) {
  Json states = Json::array(), inputs = Json::array();
  for (size_t i = 0; i < k.size(); ++i) {
    const Vec3 &p = k.positions[i], &v = k.velocities[i], &a = k.accelerations[i];
    Json row = Json::array({i * k.dt, p.x(), p.y(), p.z(), v.x(), v.y(), v.z(), a.x(), a.y(), a.z()});
    for (int c = 0; c < 7; ++c) row.push_back(nullptr);
    if (!k.attitudes.empty()) {
      const auto& q = k.attitudes[i];
      row[10] = q.w(), row[11] = q.x(), row[12] = q.y(), row[13] = q.z();
    }
    if (!k.body_rates.empty())
      for (int c = 0; c < 3; ++c) row[14 + c] = k.body_rates[i](c);
    states.push_back(row);
  }
  for (size_t i = 0; i < k.rotor_thrusts.size(); ++i) {
    const auto& u = k.rotor_thrusts[i];
    inputs.push_back(Json::array({i * k.dt, u(0), u(1), u(2), u(3)}));
  }
  return {{"dt", k.dt}, {"states", states}, {"rotor_thrusts", inputs}};
}
}  // namespace

int cmdList(int argc, char** argv) {
  Args args;
  OptionSpec spec{{}, {"json"}};
  std::string err;
  if (!args.parse(std::vector<std::string>(argv, argv + argc), spec, &err)) return fail(err);
  Json j;
  j["frontends"] = frontEndRegistry().names();
  j["backends"] = backEndNames();
  j["corridors"] = corridorRegistry().names();
  j["map_types"] = mapTypes();
  if (args.flag("json")) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    for (const auto& kv : j.items()) {
      std::printf("%s:", kv.key().c_str());
      for (const auto& n : kv.value()) std::printf(" %s", n.get<std::string>().c_str());
      std::printf("\n");
    }
  }
  return kExitOk;
}

int cmdPlan(int argc, char** argv) {
  Args args;
  OptionSpec spec{{"map", "origin", "size", "resolution", "start", "goal", "frontend", "backend",
                   "seed", "config", "samples-dt", "start-vel", "start-acc", "goal-vel"},
                  {"json", "fly"}};
  std::string err;
  if (!args.parse(std::vector<std::string>(argv, argv + argc), spec, &err)) return fail(err);
  if (!args.positional().empty()) return fail("plan: unexpected argument '" + args.positional()[0] + "'");
  for (const char* req : {"map", "start", "goal", "frontend"})
    if (!args.get(req)) return fail(std::string("plan: --") + req + " is required");

  PipelineConfig cfg;
  if (auto c = args.get("config")) {
    auto loaded = PipelineConfig::fromFile(*c);
    if (!loaded.ok()) return fail(loaded.message);
    cfg = loaded.value;
  }
  EpisodeRequest req;
  double samples_dt = 0.01;
  if (!args.getVec3("origin", &cfg.pipeline.grid.origin, &err) ||
      !args.getVec3("size", &cfg.pipeline.grid.size, &err) ||
      !args.getDouble("resolution", &cfg.pipeline.grid.resolution, &err) ||
      !args.getVec3("start", &req.start.pos, &err) || !args.getVec3("goal", &req.goal.pos, &err) ||
      !args.getVec3("start-vel", &req.start.vel, &err) ||
      !args.getVec3("start-acc", &req.start.acc, &err) ||
      !args.getVec3("goal-vel", &req.goal.vel, &err) ||
      !args.getUint64("seed", &req.seed, &err) || !args.getDouble("samples-dt", &samples_dt, &err))
    return fail(err);
  if (!(samples_dt > 0.0)) return fail("--samples-dt must be positive");
  err = cfg.pipeline.validate();
  if (!err.empty()) return fail("plan: " + err);
  req.frontend = *args.get("frontend");
  req.backend = args.get("backend").value_or("none");
  req.fly = args.flag("fly");
  if (!frontEndRegistry().has(req.frontend))
    return fail("plan: unknown front-end '" + req.frontend + "' (known: " +
                frontEndRegistry().namesJoined() + ")");
  if (req.backend != "none" && !backEndRegistry().has(req.backend))
    return fail("plan: unknown back-end '" + req.backend + "' (known: " +
                backEndRegistry().namesJoined() + ", none)");

  auto cloud = loadCloud(*args.get("map"));
  if (!cloud.ok()) return fail(cloud.message);
  auto map = buildPlanningMap(cloud.value, cfg.pipeline, cfg.vehicle.radius);
  if (!map.ok()) return fail("plan: " + map.message);

  const EpisodeResult e = runEpisode(map.value, req, cfg);

  Json j;
  j["status"] = e.status;
  j["failed_stage"] = e.failed_stage;
  j["frontend"] = req.frontend;
  j["backend"] = req.backend;
  j["seed"] = req.seed;
  j["start"] = toJson(req.start.pos);
  j["goal"] = toJson(req.goal.pos);
  j["start_velocity"] = toJson(req.start.vel);
  j["start_acceleration"] = toJson(req.start.acc);
  j["goal_velocity"] = toJson(req.goal.vel);
  Json stages = Json::object();
  for (const char* s : {"frontend", "corridor", "backend", "validation", "flight"}) {
    auto it = e.stages.find(s);
    if (it != e.stages.end()) stages[s] = stageJson(it->second);
  }
  j["stages"] = stages;
  Json path = Json::array();
  for (const Vec3& p : e.path.positions) path.push_back(toJson(p));
  j["path"] = path;
  j["path_times"] = e.path.times;
  j["corridor"] = corridorJson(e.corridor);
  Json metrics;
  metrics["path_length"] = e.path.length();
  metrics["num_polytopes"] = e.corridor.size();
  metrics["distance_to_goal"] = finiteOrNull(e.distance_to_goal);
  if (!e.trajectory.empty()) {
    Json tj;
    tj["duration"] = e.trajectory.duration();
    tj["jerk_integral"] = e.trajectory.integralSquaredDerivative(3);
    tj["pieces"] = e.trajectory.numPieces();
    tj["kind"] = e.trajectory.kind();
    if (const KnotSequence* k = e.trajectory.knots()) tj["knots"] = knotsJson(*k);
    tj["samples_dt"] = samples_dt;
    tj["samples"] = samplesJson(e.trajectory, samples_dt);
    j["trajectory"] = tj;
    metrics["traj_duration"] = tj["duration"];
    metrics["jerk_integral"] = tj["jerk_integral"];
  }
  if (e.check) {
    metrics["collision"] = e.check->find("map") ? !e.check->find("map")->ok : false;
    metrics["max_speed"] = e.check->max_speed;
    metrics["max_acc"] = e.check->max_acc;
  }
  j["metrics"] = metrics;
  if (e.flight) {
    const FlightResult& f = *e.flight;
    j["flight"] = {{"tracking_error_mean", f.tracking_error_mean},
                   {"tracking_error_max", f.tracking_error_max},
                   {"energy_rpm3", f.energy_rpm3},
                   {"crashed", f.crashed},
                   {"crash_reason", f.crash_reason},
                   {"reached_goal", f.reached_goal},
                   {"duration", f.duration},
                   {"flight_time", f.flight_time}};
  }
  if (args.flag("json")) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("status: %s\n", e.status.c_str());
    for (const auto& kv : e.stages)
      std::printf("  %-10s %-18s %8.2f ms  %s\n", kv.first.c_str(), toString(kv.second.status),
                  kv.second.time * 1e3, kv.second.message.c_str());
    if (!e.trajectory.empty())
      std::printf("trajectory: %.2f s, jerk integral %.3f, %zu pieces\n", e.trajectory.duration(),
                  e.trajectory.integralSquaredDerivative(3), e.trajectory.numPieces());
  }
  return e.success() ? kExitOk : kExitFailed;
}

}  // namespace cli
}  // namespace quadplan
