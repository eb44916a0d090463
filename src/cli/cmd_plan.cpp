// `plan`: one episode (front-end -> corridor -> back-end -> independent check [-> flight]) on a
// point-cloud map, printed as JSON.
#include <cstdio>
#include <map>
#include <optional>
#include <vector>

#include "args.h"
#include "common.h"
#include "pipeline_config.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/map/cloud_io.h"
#include "quadplan/mapgen/mapgen.h"

namespace quadplan {
namespace cli {

namespace {
// JSON trajectory samples: the step's floor and the count's ceiling (10 numbers a row, ~200
// bytes of JSON: 1e6 rows ~ 200 MB).
constexpr double kMinSamplesDt = 1e-4;  // [s]
constexpr long long kMaxSamples = 1000000;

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
// Rows [t, px, py, pz, vx, vy, vz, qw, qx, qy, qz, rpm0..rpm3, ref_x, ref_y, ref_z] in s, m,
// m/s (world), body->world quaternion, RPM, m.
Json flightLogJson(const std::vector<FlightSample>& log) {
  Json rows = Json::array();
  for (const auto& s : log) {
    rows.push_back(Json::array({s.t, s.pos.x(), s.pos.y(), s.pos.z(), s.vel.x(), s.vel.y(),
                                s.vel.z(), s.att.w(), s.att.x(), s.att.y(), s.att.z(), s.rpm[0],
                                s.rpm[1], s.rpm[2], s.rpm[3], s.ref_pos.x(), s.ref_pos.y(),
                                s.ref_pos.z()}));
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

// Map-relevant parameters: episodes whose configs agree on these share one planning map.
struct MapKey {
  GridSpec grid;
  double inflation;
  double radius;
  bool operator==(const MapKey& o) const {
    return grid.origin == o.grid.origin && grid.size == o.grid.size &&
           grid.resolution == o.grid.resolution && inflation == o.inflation && radius == o.radius;
  }
};
MapKey mapKey(const PipelineConfig& cfg) {
  return {cfg.pipeline.grid, cfg.pipeline.inflation, cfg.vehicle.radius};
}

// Options of the episode shared by `plan` and `plan-batch`.
void addEpisodeOptions(Args& args) {
  args.option("map", "FILE", "point cloud (.pcd .ply .xyz .csv .bt)", true);
  args.option("start", "x,y,z", "start position [m]", true);
  args.option("goal", "x,y,z", "goal position [m]", true);
  args.option("start-vel", "vx,vy,vz", "start velocity [m/s] (default 0: at rest)");
  args.option("start-acc", "ax,ay,az", "start acceleration [m/s^2] (default 0)");
  args.option("goal-vel", "vx,vy,vz", "goal velocity [m/s] (default 0: stop at the goal)");
  args.option("origin", "x,y,z", "map box lower corner [m] (overrides pipeline.grid.origin)");
  args.option("size", "sx,sy,sz", "map box extent [m] (overrides pipeline.grid.size)");
  args.option("resolution", "M", "voxel size [m] (overrides pipeline.grid.resolution)");
  args.option("samples-dt", "S",
              "trajectory sample step in the JSON [s] (default 0.01, >= 1e-4; at most 1e6 samples)");
  args.flag("fly", "fly the trajectory on the simulator");
}

// Reads the options of addEpisodeOptions (config already loaded): grid overrides into cfg,
// boundary states into req.
bool readEpisodeOptions(const Args& args, PipelineConfig* cfg, EpisodeRequest* req,
                        double* samples_dt, std::string* err) {
  if (!args.getVec3("origin", &cfg->pipeline.grid.origin, err) ||
      !args.getVec3("size", &cfg->pipeline.grid.size, err) ||
      !args.getDouble("resolution", &cfg->pipeline.grid.resolution, err) ||
      !args.getVec3("start", &req->start.pos, err) || !args.getVec3("goal", &req->goal.pos, err) ||
      !args.getVec3("start-vel", &req->start.vel, err) ||
      !args.getVec3("start-acc", &req->start.acc, err) ||
      !args.getVec3("goal-vel", &req->goal.vel, err) ||
      !args.getDouble("samples-dt", samples_dt, err))
    return false;
  if (!(*samples_dt >= kMinSamplesDt)) {
    *err = "--samples-dt must be >= 1e-4 s (got " + *args.get("samples-dt") + ")";
    return false;
  }
  const std::string v = cfg->pipeline.validate();
  if (!v.empty()) {
    *err = "plan: " + v;
    return false;
  }
  req->fly = args.flag("fly");
  return true;
}

std::string checkPlannerNames(const EpisodeRequest& req) {
  if (!frontEndRegistry().has(req.frontend))
    return "plan: unknown front-end '" + req.frontend + "' (known: " +
           frontEndRegistry().namesJoined() + ")";
  if (req.backend != "none" && !backEndRegistry().has(req.backend))
    return "plan: unknown back-end '" + req.backend + "' (known: " +
           backEndRegistry().namesJoined() + ", none)";
  return "";
}

// The `plan --json` document of one episode; false (err set) when the samples would be too many.
bool episodeDocument(const EpisodeResult& e, const EpisodeRequest& req, const PipelineConfig& cfg,
                     const PlanningMap& map, double load_time, double samples_dt, Json* out,
                     std::string* err) {
  Json& j = *out;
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
  for (const char* s : {"frontend", "corridor", "backend", "validation", "verify", "flight"}) {
    auto it = e.stages.find(s);
    if (it != e.stages.end()) stages[s] = stageJson(it->second);
  }
  // A flight that ran but crashed or missed the goal: the stage says which.
  if (e.failed_stage == "flight" && stages.contains("flight"))
    stages["flight"]["status"] = e.status.substr(std::string("flight:").size());
  j["stages"] = stages;
  // Before the stages: reading the cloud and building the planning grids [s].
  const PlanningMap::PrepTimes& prep = map.prep_times;
  j["map_preparation"] = {{"load", load_time},
                          {"voxelise", prep.voxelise},
                          {"distance_field", prep.distance_field},
                          {"collision_grid", prep.collision_grid},
                          {"point_index", prep.point_index},
                          {"total", load_time + prep.total()}};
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
    const double n_samples = e.trajectory.duration() / samples_dt + 2.0;
    if (!(n_samples <= kMaxSamples)) {
      *err = "--samples-dt " + std::to_string(samples_dt) + " gives " +
             std::to_string(static_cast<long long>(n_samples)) + " samples over the " +
             std::to_string(e.trajectory.duration()) +
             " s trajectory; the limit is 1e6 (raise --samples-dt)";
      return false;
    }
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
  if (e.verify) {
    metrics["min_clearance"] = finiteOrNull(e.verify->min_clearance);
    metrics["verdicts_disagree"] = e.verdicts_disagree();
  }
  j["metrics"] = metrics;
  // What ran: every section's effective values, planners read back after configure().
  j["parameters"] = effectiveConfigJson(cfg, e.applied_params);
  if (e.flight) {
    const FlightResult& f = *e.flight;
    j["flight"] = {{"tracking_error_mean", f.tracking_error_mean},
                   {"tracking_error_max", f.tracking_error_max},
                   {"energy_rpm3", f.energy_rpm3},
                   {"energy_wh", f.energy_wh},
                   {"mean_power_w", f.mean_power_w},
                   {"profile", f.profile},
                   {"crashed", f.crashed},
                   {"crash_reason", f.crash_reason},
                   {"reached_goal", f.reached_goal},
                   {"duration", f.duration},
                   {"flight_time", f.flight_time}};
    // The disturbance models and values flown (the profile's section of flight.*).
    j["flight"]["disturbance"] = Json::parse(yamlToJsonText(toYaml(f.disturbance)));
    // The flight trace (config flight.log_rate > 0) for export-bag; one row per sample.
    if (!f.log.empty()) j["flight"]["log"] = flightLogJson(f.log);
  }
  return true;
}
}  // namespace

int cmdPlan(int argc, char** argv) {
  Args args("plan",
            "One episode: front-end -> corridor -> back-end -> independent check [-> flight] on a "
            "point-cloud map. Parameters: config/pipeline.yaml with --config merged over it.");
  addEpisodeOptions(args);
  args.option("frontend", "NAME", "front-end (see quadplan list)", true);
  args.option("backend", "NAME", "back-end or 'none' (the timed reference); default none");
  args.option("seed", "N", "episode seed (sampling-based planners)");
  args.option("config", "YAML", "sections merged over config/pipeline.yaml");
  args.flag("json", "print the result as one JSON object");
  if (int rc = args.parse(argc, argv); rc >= 0) return rc;
  std::string err;

  PipelineConfig cfg;
  if (!loadPipelineConfig(args.get("config").value_or(""), &cfg, &err)) return fail(err);
  EpisodeRequest req;
  double samples_dt = 0.01;
  if (!readEpisodeOptions(args, &cfg, &req, &samples_dt, &err) ||
      !args.getUint64("seed", &req.seed, &err))
    return fail(err);
  req.frontend = *args.get("frontend");
  req.backend = args.get("backend").value_or("none");
  err = checkPlannerNames(req);
  if (!err.empty()) return fail(err);

  Stopwatch load_watch;
  auto cloud = loadCloud(*args.get("map"));
  if (!cloud.ok()) return fail(cloud.message);
  const double load_time = load_watch.seconds();
  auto map = buildPlanningMap(cloud.value, cfg.pipeline, cfg.vehicle.radius);
  if (!map.ok()) return fail("plan: " + map.message);

  const EpisodeResult e = runEpisode(map.value, req, cfg);
  Json j;
  if (!episodeDocument(e, req, cfg, map.value, load_time, samples_dt, &j, &err)) return fail(err);
  if (args.flag("json")) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    const PlanningMap::PrepTimes& prep = map.value.prep_times;
    std::printf("status: %s\n", e.status.c_str());
    std::printf("  %-10s %-18s %8.2f ms  (load %.2f, voxelise %.2f, distance field %.2f, "
                "collision grid %.2f, point index %.2f)\n",
                "map", "", (load_time + prep.total()) * 1e3, load_time * 1e3, prep.voxelise * 1e3,
                prep.distance_field * 1e3, prep.collision_grid * 1e3, prep.point_index * 1e3);
    for (const auto& kv : e.stages)
      std::printf("  %-10s %-18s %8.2f ms  %s\n", kv.first.c_str(), toString(kv.second.status),
                  kv.second.time * 1e3, kv.second.message.c_str());
    if (!e.trajectory.empty())
      std::printf("trajectory: %.2f s, jerk integral %.3f, %zu pieces\n", e.trajectory.duration(),
                  e.trajectory.integralSquaredDerivative(3), e.trajectory.numPieces());
  }
  return e.success() ? kExitOk : kExitFailed;
}

// `plan-batch`: several episodes on one map in one process, so that a sweep pays the process
// start, the cloud's loading and the map preparation once per map instead of once per episode.
// Each episode is exactly `plan --json` with its own front-end, back-end, seed and config.
int cmdPlanBatch(int argc, char** argv) {
  Args args("plan-batch",
            "Episodes on one map in one process: one `plan --json` document per line, in the "
            "order of --episodes, each printed (and flushed) as soon as it is done.");
  addEpisodeOptions(args);
  args.option("episodes", "FILE",
              "JSON array of {\"frontend\": NAME, \"backend\": NAME|none, \"seed\": N, "
              "\"config\": YAML file merged over config/pipeline.yaml}",
              true);
  if (int rc = args.parse(argc, argv); rc >= 0) return rc;
  std::string err;

  const std::string episodes_file = *args.get("episodes");
  Json spec;
  {
    std::FILE* f = std::fopen(episodes_file.c_str(), "rb");
    if (!f) return fail("plan-batch: cannot read --episodes " + episodes_file);
    std::string text;
    char buf[65536];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
    std::fclose(f);
    spec = Json::parse(text, nullptr, false);
  }
  if (!spec.is_array() || spec.empty())
    return fail("plan-batch: --episodes must hold a non-empty JSON array");

  struct Episode {
    PipelineConfig cfg;
    EpisodeRequest req;
    double samples_dt = 0.01;
  };
  // Every episode is parsed and checked before any runs: bad input fails the whole batch.
  std::vector<Episode> episodes;
  std::map<std::string, PipelineConfig> configs;  // --config file -> its merged config
  for (size_t i = 0; i < spec.size(); ++i) {
    const Json& s = spec[i];
    const std::string where = "plan-batch: episode " + std::to_string(i) + ": ";
    if (!s.is_object() || !s.contains("frontend") || !s["frontend"].is_string())
      return fail(where + "needs a \"frontend\" name");
    for (const auto& kv : s.items())
      if (kv.key() != "frontend" && kv.key() != "backend" && kv.key() != "seed" &&
          kv.key() != "config")
        return fail(where + "unknown key \"" + kv.key() + "\"");
    Episode ep;
    ep.req.frontend = s["frontend"].get<std::string>();
    if (s.contains("backend")) {
      if (!s["backend"].is_string()) return fail(where + "\"backend\" must be a name");
      ep.req.backend = s["backend"].get<std::string>();
    } else {
      ep.req.backend = "none";
    }
    if (s.contains("seed")) {
      if (!s["seed"].is_number_unsigned()) return fail(where + "\"seed\" must be an integer >= 0");
      ep.req.seed = s["seed"].get<uint64_t>();
    }
    std::string config;
    if (s.contains("config")) {
      if (!s["config"].is_string()) return fail(where + "\"config\" must be a file name");
      config = s["config"].get<std::string>();
    }
    // Sweeps give a map's episodes a few distinct configs: each is read and merged once.
    auto cached = configs.find(config);
    if (cached == configs.end()) {
      PipelineConfig cfg;
      if (!loadPipelineConfig(config, &cfg, &err)) return fail(where + err);
      cached = configs.emplace(config, std::move(cfg)).first;
    }
    ep.cfg = cached->second;
    if (!readEpisodeOptions(args, &ep.cfg, &ep.req, &ep.samples_dt, &err)) return fail(where + err);
    err = checkPlannerNames(ep.req);
    if (!err.empty()) return fail(where + err);
    episodes.push_back(std::move(ep));
  }

  Stopwatch load_watch;
  auto cloud = loadCloud(*args.get("map"));
  if (!cloud.ok()) return fail(cloud.message);
  const double load_time = load_watch.seconds();
  // The last planning map and its key: sweeps order a map's episodes by configuration, so one
  // map is kept at a time (a planning map is tens of MB).
  std::optional<MapKey> key;
  std::optional<PlanningMap> map;
  for (size_t i = 0; i < episodes.size(); ++i) {
    const Episode& ep = episodes[i];
    Stopwatch episode_watch;
    const bool shared = key && *key == mapKey(ep.cfg);
    if (!shared) {
      map.reset();
      auto built = buildPlanningMap(cloud.value, ep.cfg.pipeline, ep.cfg.vehicle.radius);
      if (!built.ok()) return fail("plan-batch: episode " + std::to_string(i) + ": " + built.message);
      map = std::move(built.value);
      key = mapKey(ep.cfg);
    }
    const EpisodeResult e = runEpisode(*map, ep.req, ep.cfg);
    Json j;
    if (!episodeDocument(e, ep.req, ep.cfg, *map, load_time, ep.samples_dt, &j, &err))
      return fail("plan-batch: episode " + std::to_string(i) + ": " + err);
    j["episode"] = i;
    // This episode's own wall time [s] (its map preparation included when it built the map);
    // the process start and the cloud's loading are the batch's.
    j["map_shared"] = shared;
    j["episode_wall"] = episode_watch.seconds();
    std::printf("%s\n", j.dump().c_str());
    std::fflush(stdout);
  }
  return kExitOk;
}

}  // namespace cli
}  // namespace quadplan
