// Benchmark of the GCOPTER back-end on synthetic maze-like and obstacle-like corridors.
//
//   bench_gcopter [--runs N] [--seed S] [--optimizer lbfgs|ceres|both]
//                 [--piece-length L|inf|sweep] [--width W] [--config YAML]
//   bench_gcopter --maps N [--repeats R] [--types maze,obstacles,real] [--realmaps DIR]
//                 [--frontend jps[,rrt_star,...]] [--config YAML] [--compare YAML]
//
// --maps: the product's inputs instead of synthetic corridors: N generated maps per type (same
// seeds as bench_stages), the front-end and corridor stages once, then the back-end stage as
// the pipeline runs it R times per map; every success goes through the validation and verify
// stages. Prints the median of per-map medians (wall, CPU), p90, iterations, evaluations and
// the setup / optimise / post-check split, and the corridor stage's CPU time.
// --compare: a second pipeline configuration B run on the same front-end paths, A and B
// alternating map by map, with the per-map ratios B / A (time, iterations, cost, duration).
//
// --config applies a YAML mapping of GcopterParams keys first (e.g. "rel_cost_tol: 1e-6").
// Prints per set: success rate, median back-end time (wall and thread CPU time), median
// trajectory duration, jerk integral and iterations, failure statuses, and whether the time
// targets (maze <= 30 ms, obstacle <= 20 ms) are met. Targets are judged on the thread CPU
// time, i.e. compute time without contention from other processes on a shared machine (on an
// idle machine wall ~= CPU). Every reported success is re-validated here with the
// shared post-check at a finer step (0.5 ms) than the back-end's own.
#include "bench_util.h"
#include "quadplan/backend/gcopter/gcopter.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "product_cases.h"
#include "quadplan/backend/gcopter/synthetic_corridors.h"
#include "quadplan/corridor/corridor_generator.h"
#include "quadplan/core/log.h"
#include "quadplan/core/rng.h"
#include "quadplan/check/trajectory_check.h"

using namespace quadplan;
using bench::cpuSeconds;
using bench::median;
using bench::quantile;
using namespace quadplan::gcopter;

namespace {



struct SetResult {
  int runs = 0, successes = 0, recheck_failures = 0;
  std::vector<double> wall, cpu, duration, jerk, iterations, attempts, evaluations, cost, setup,
      opt, check;
  std::map<std::string, int> failures;
};

SetResult runSet(const std::vector<BackEndInput>& inputs, const GcopterParams& params) {
  SetResult r;
  GcopterBackEnd be;
  if (!be.setParams(params).empty()) std::abort();
  TrajectoryCheckParams fine = params.check;
  fine.sample_dt = 5e-4;
  for (const BackEndInput& in : inputs) {
    ++r.runs;
    const double c0 = cpuSeconds();
    const auto res = be.optimize(in, StopCondition());
    const double cpu = cpuSeconds() - c0;
    if (!res.ok()) {
      ++r.failures[std::string(toString(res.status)) + " (" +
                   res.message.substr(0, res.message.find(" at t =")) + ")"];
      continue;
    }
    CheckTarget t;
    t.start = in.start;
    t.goal = in.goal;
    t.corridor = &in.corridor;
    t.map = in.map.get();
    const auto check = checkTrajectory(res.value, t, be.checkLimits(in), fine);
    if (!check.ok) {
      ++r.recheck_failures;
      logWarn("bench: success failed the independent re-check: ", check.message);
      continue;
    }
    ++r.successes;
    r.wall.push_back(res.stats.at("time"));
    r.cpu.push_back(cpu);
    r.duration.push_back(res.value.duration());
    r.jerk.push_back(res.value.integralSquaredDerivative(3));
    r.iterations.push_back(res.stats.at("iterations"));
    r.attempts.push_back(res.stats.at("attempts"));
    r.evaluations.push_back(res.stats.at("evaluations"));
    r.cost.push_back(res.stats.at("cost"));
    r.setup.push_back(res.stats.at("setup_time"));
    r.opt.push_back(res.stats.at("opt_time"));
    r.check.push_back(res.stats.at("check_time"));
  }
  return r;
}

// target_ms <= 0: no time target; paper_success < 0: no success reference.
void print(const char* set, const char* config, const SetResult& r, double target_ms,
           double paper_success) {
  const double wall_ms = 1e3 * median(r.wall), cpu_ms = 1e3 * median(r.cpu);
  char target[96] = "no target";
  if (target_ms > 0.0)
    std::snprintf(target, sizeof(target), "target %s (cpu <= %.0f ms)",
                  cpu_ms <= target_ms ? "MET" : "NOT MET", target_ms);
  std::printf(
      "%-9s %-22s success %3d/%3d  time %6.2f ms (cpu %6.2f)  duration %6.2f s  jerk %7.2f  "
      "iters %5.0f  retried %d  %s%s\n",
      set, config, r.successes, r.runs, wall_ms, cpu_ms, median(r.duration), median(r.jerk),
      median(r.iterations),
      static_cast<int>(
          std::count_if(r.attempts.begin(), r.attempts.end(), [](double a) { return a > 1.0; })),
      target, r.recheck_failures ? "  RECHECK FAILURES!" : "");
  if (paper_success >= 0.0) {
    const double rate = 100.0 * r.successes / std::max(1, r.runs);
    std::printf("%32s success %.1f%% vs paper Table I JPS+GCOPTER %.1f%%: %s\n", "", rate,
                paper_success, rate >= paper_success ? "MET" : "NOT MET");
  }
  std::printf(
      "%32s evaluations %5.0f  final cost %8.2f  setup %5.2f ms  optimise %6.2f ms  "
      "post-check %5.2f ms (medians)\n",
      "", median(r.evaluations), median(r.cost), 1e3 * median(r.setup), 1e3 * median(r.opt),
      1e3 * median(r.check));
  for (const auto& kv : r.failures)
    std::printf("%12s failure x%d: %s\n", "", kv.second, kv.first.c_str());
}


// One map's back-end measurement under one configuration.
struct MapRun {
  bool ok = false, valid = false;
  double wall = NAN, cpu = NAN, corridor_cpu = NAN, iters = NAN, evals = NAN, setup = NAN,
         opt = NAN, check = NAN, pieces = NAN, duration = NAN, jerk = NAN, cost = NAN;
  std::string failure;
};

// The corridor and back-end stages as the pipeline runs them, each `repeats` times (medians of
// the CPU time), then validation and verify of the last trajectory.
MapRun runMap(const bench::ProductCase& c, const PipelineConfig& cfg, int repeats) {
  MapRun m;
  auto gen = corridorRegistry().create(cfg.pipeline.corridor);
  gen->configure(cfg.plannerYaml(cfg.pipeline.corridor));
  Result<Corridor> corridor;
  std::vector<double> cu;
  for (int k = 0; k < repeats; ++k) {
    corridor = runCorridorStage(*gen, c.path, c.map, cfg);
    cu.push_back(corridor.stats["cpu_time"]);
  }
  if (!corridor.ok()) {
    m.failure = "corridor: " + corridor.message.substr(0, 60);
    return m;
  }
  m.corridor_cpu = 1e3 * median(cu);
  auto be = backEndRegistry().create("gcopter");
  be->configure(cfg.plannerYaml("gcopter"));
  std::vector<double> w, u;
  Result<Trajectory> r;
  for (int k = 0; k < repeats; ++k) {
    r = runBackEndStage(be.get(), c.path, corridor.value, c.map, cfg);
    w.push_back(r.stats["time"]);
    u.push_back(r.stats["cpu_time"]);
  }
  if (!r.ok()) {
    m.failure = std::string(toString(r.status)) + ": " + r.message.substr(0, 60);
    return m;
  }
  m.ok = true;
  const auto v = runValidationStage(r.value, c.path, c.map, cfg);
  const auto vr = runVerifyStage(r.value, c.map, cfg);
  m.valid = v.ok && vr.ok;
  if (!m.valid)
    std::fprintf(stderr, "bench_gcopter: %s seed %llu: success NOT valid: %s %s\n",
                 c.type.c_str(), static_cast<unsigned long long>(c.seed), v.message.c_str(),
                 vr.message.c_str());
  m.wall = 1e3 * median(w);
  m.cpu = 1e3 * median(u);
  m.iters = r.stats["iterations"];
  m.evals = r.stats["evaluations"];
  m.setup = 1e3 * r.stats["setup_time"];
  m.opt = 1e3 * r.stats["opt_time"];
  m.check = 1e3 * r.stats["check_time"];
  m.pieces = r.stats["pieces"];
  m.duration = r.value.duration();
  m.jerk = r.value.integralSquaredDerivative(3);
  m.cost = r.stats["cost"];
  return m;
}

void printRow(const std::string& label, const std::vector<MapRun>& runs, bool verbose) {
  std::vector<double> wall, cpu, corr, iters, evals, setup, opt, check, pieces, duration, jerk,
      cost;
  std::map<std::string, int> failures;
  int ok = 0, valid = 0;
  for (const MapRun& m : runs) {
    if (!std::isnan(m.corridor_cpu)) corr.push_back(m.corridor_cpu);
    if (!m.ok) {
      ++failures[m.failure];
      continue;
    }
    ++ok;
    valid += m.valid;
    wall.push_back(m.wall);
    cpu.push_back(m.cpu);
    iters.push_back(m.iters);
    evals.push_back(m.evals);
    setup.push_back(m.setup);
    opt.push_back(m.opt);
    check.push_back(m.check);
    pieces.push_back(m.pieces);
    duration.push_back(m.duration);
    jerk.push_back(m.jerk);
    cost.push_back(m.cost);
  }
  std::printf(
      "%-12s %3d/%-3d %6d %9.2f %8.2f %8.2f %8.2f %6.0f %6.0f %7.2f %7.2f %7.2f %7.1f %9.3f "
      "%8.2f %8.2f %8.2f\n",
      label.c_str(), ok, static_cast<int>(runs.size()), valid, median(wall), median(cpu),
      quantile(cpu, 0.9), cpu.empty() ? NAN : *std::max_element(cpu.begin(), cpu.end()),
      median(iters), median(evals), median(setup), median(opt), median(check), median(pieces),
      median(duration), median(jerk), median(cost), median(corr));
  if (verbose)
    for (size_t i = 0; i < runs.size(); ++i)
      if (runs[i].ok)
        std::printf("  %s map %zu: duration %.4f s jerk %.3f cost %.4f iterations %.0f "
                    "evaluations %.0f cpu %.2f ms corridor %.2f ms\n",
                    label.c_str(), i, runs[i].duration, runs[i].jerk, runs[i].cost, runs[i].iters,
                    runs[i].evals, runs[i].cpu, runs[i].corridor_cpu);
  for (const auto& kv : failures)
    std::printf("%14s failure x%d: %s\n", "", kv.second, kv.first.c_str());
}

// Paired ratios B / A over the maps where both succeeded: the front-end paths are the same,
// so the ratio removes the map-to-map spread that dominates a difference of two medians.
void printPaired(const std::string& type, const std::vector<MapRun>& a,
                 const std::vector<MapRun>& b) {
  std::vector<double> cpu, corr, iters, cost, duration;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!std::isnan(a[i].corridor_cpu) && !std::isnan(b[i].corridor_cpu))
      corr.push_back(b[i].corridor_cpu / a[i].corridor_cpu);
    if (!a[i].ok || !b[i].ok) continue;
    cpu.push_back(b[i].cpu / a[i].cpu);
    iters.push_back(b[i].iters / a[i].iters);
    cost.push_back(b[i].cost / a[i].cost);
    duration.push_back(b[i].duration / a[i].duration);
  }
  std::printf("%-12s B/A over %zu maps, median [p10, p90]: back-end cpu %.3f [%.3f, %.3f]  "
              "iterations %.3f  cost %.4f [%.4f, %.4f]  duration %.4f  corridor cpu %.3f\n",
              type.c_str(), cpu.size(), median(cpu), quantile(cpu, 0.1), quantile(cpu, 0.9),
              median(iters), median(cost), quantile(cost, 0.1), quantile(cost, 0.9),
              median(duration), median(corr));
}

Result<PipelineConfig> configFrom(const std::string& yaml) {
  if (yaml.empty()) return Result<PipelineConfig>::success(PipelineConfig());
  return PipelineConfig::fromYaml(yaml);
}

int productMain(int maps, int repeats, const std::string& types, const std::string& realmaps,
                const std::string& frontends, const std::string& config_yaml,
                const std::string& compare_yaml, bool verbose) {
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string t; std::getline(ss, t, ',');)
      if (!t.empty()) out.push_back(t);
    return out;
  };
  const std::vector<std::string> type_list = split(types);
  const auto cfg_a = configFrom(config_yaml);
  const auto cfg_b = configFrom(compare_yaml);
  if (!cfg_a.ok() || !cfg_b.ok()) {
    std::fprintf(stderr, "bench_gcopter: error: %s: %s\n", cfg_a.ok() ? "--compare" : "--config",
                 (cfg_a.ok() ? cfg_b : cfg_a).message.c_str());
    return 2;
  }
  // Planner sections are YAML text until a planner reads them: configure both here, so that a
  // bad value is an error, not a default silently used.
  for (const auto* c : {&cfg_a, &cfg_b}) {
    std::string err = backEndRegistry().create("gcopter")->configure(c->value.plannerYaml("gcopter"));
    if (err.empty())
      err = corridorRegistry()
                .create(c->value.pipeline.corridor)
                ->configure(c->value.plannerYaml(c->value.pipeline.corridor));
    if (!err.empty()) {
      std::fprintf(stderr, "bench_gcopter: error: %s: %s\n",
                   c == &cfg_a ? "--config" : "--compare", err.c_str());
      return 2;
    }
  }
  const bool paired = !compare_yaml.empty();
  int invalid = 0;
  double load[3] = {0, 0, 0};
  for (const std::string& frontend : split(frontends)) {
    getloadavg(load, 3);
    const auto cases = bench::productCases(type_list, maps, realmaps, cfg_a.value, 1, frontend);
    std::printf("bench_gcopter: %zu generated maps, %s paths, %d back-end runs each%s; load "
                "average %.2f %.2f %.2f\n",
                cases.size(), frontend.c_str(), repeats,
                paired ? " per configuration, A (--config) and B (--compare) alternating per map"
                       : "",
                load[0], load[1], load[2]);
    std::printf("%-12s %7s %6s %9s %8s %8s %8s %6s %6s %7s %7s %7s %7s %9s %8s %8s %8s\n", "map",
                "ok", "valid", "wall[ms]", "cpu[ms]", "p90[ms]", "max[ms]", "iters", "evals",
                "setup", "opt", "check", "pieces", "dur[s]", "jerk", "cost", "corr[ms]");
    for (const std::string& type : type_list) {
      std::vector<MapRun> a, b;
      for (const auto& c : cases) {
        if (c.type != type) continue;
        a.push_back(runMap(c, cfg_a.value, repeats));
        if (paired) b.push_back(runMap(c, cfg_b.value, repeats));
      }
      for (const auto* runs : {&a, &b})
        for (const MapRun& m : *runs) invalid += m.ok && !m.valid;
      printRow(paired ? type + " A" : type, a, verbose);
      if (paired) {
        printRow(type + " B", b, verbose);
        printPaired(type, a, b);
      }
    }
  }
  getloadavg(load, 3);
  std::printf("load average after: %.2f %.2f %.2f; targets (issue #11): <= 5 ms mazes, <= 8 ms "
              "obstacle maps%s\n",
              load[0], load[1], load[2], invalid ? "; INVALID SUCCESSES (see stderr)" : "");
  return invalid ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; i += 2)
    if (std::string(argv[i]) == "--maps") {
      int maps = 10, repeats = 3;
      std::string types = "maze,obstacles", realmaps = "../shared/realmaps", frontend = "jps",
                  config, compare;
      for (int j = 1; j + 1 < argc; j += 2) {
        const std::string k = argv[j], v = argv[j + 1];
        if (k == "--maps") maps = std::atoi(v.c_str());
        else if (k == "--repeats") repeats = std::atoi(v.c_str());
        else if (k == "--types") types = v;
        else if (k == "--realmaps") realmaps = v;
        else if (k == "--frontend") frontend = v;
        else if (k == "--config") config = v;
        else if (k == "--compare") compare = v;
        else {
          std::fprintf(stderr, "bench_gcopter: error: unknown option %s\n", k.c_str());
          return 2;
        }
      }
      if (maps < 1 || repeats < 1) {
        std::fprintf(stderr, "bench_gcopter: error: --maps and --repeats must be >= 1\n");
        return 2;
      }
      setLogLevel(LogLevel::kWarn);
      return productMain(maps, repeats, types, realmaps, frontend, config, compare,
                         std::getenv("BENCH_VERBOSE") != nullptr);
    }

  int runs = 50;
  uint64_t seed = 1;
  std::string optimizer = "both", piece = "default";
  double width = 1.0;
  std::string config_yaml;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--runs")
      runs = std::atoi(v.c_str());
    else if (k == "--seed")
      seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--optimizer")
      optimizer = v;
    else if (k == "--piece-length")
      piece = v;
    else if (k == "--width")
      width = std::atof(v.c_str());
    else if (k == "--config")
      config_yaml = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  setLogLevel(LogLevel::kWarn);

  Rng rng(seed);
  std::vector<BackEndInput> maze, obstacle, dense;
  int maze_polys = 0, obstacle_polys = 0, dense_polys = 0;
  for (int i = 0; i < runs; ++i) {
    MazeCorridorSpec ms;
    ms.polytopes = static_cast<int>(rng.integer(10, 20));
    ms.width = width;
    maze.push_back(makeMazeCorridor(rng, ms));
    maze_polys += ms.polytopes;
    ObstacleCorridorSpec os;
    os.polytopes = static_cast<int>(rng.integer(4, 10));
    obstacle.push_back(makeObstacleCorridor(rng, os));
    obstacle_polys += os.polytopes;
    // Harder, informational: 10-20 short segments with 0.3-1.0 m clearances.
    ObstacleCorridorSpec ds = os;
    ds.polytopes = static_cast<int>(rng.integer(10, 20));
    ds.clearance_min = 0.3;
    ds.clearance_max = 1.0;
    ds.segment_min = 1.0;
    ds.segment_max = 3.0;
    ds.cap = 0.4;
    dense.push_back(makeObstacleCorridor(rng, ds));
    dense_polys += ds.polytopes;
  }
  std::printf(
      "bench_gcopter: seed %llu\n  maze:     %d maze-like corridors (2 m cells, %.2f m free "
      "width, mean %.1f boxes, a turn at every box)\n  obstacle: %d obstacle-like corridors "
      "(mean %.1f random polytopes of 20 faces, 0.5-2 m clearance)\n  dense:    %d dense "
      "obstacle-like corridors (mean %.1f polytopes, 0.3-1 m clearance, 1-3 m segments)\n",
      static_cast<unsigned long long>(seed), runs, width, static_cast<double>(maze_polys) / runs,
      runs, static_cast<double>(obstacle_polys) / runs, runs,
      static_cast<double>(dense_polys) / runs);

  GcopterParams base;
  if (!config_yaml.empty()) {
    GcopterBackEnd be;
    const std::string err = be.configure(config_yaml);
    if (!err.empty()) {
      std::fprintf(stderr, "bad --config: %s\n", err.c_str());
      return 2;
    }
    base = be.params();
    std::printf("config: %s\n", config_yaml.c_str());
  }
  std::vector<std::string> optimizers = optimizer == "both"
                                            ? std::vector<std::string>{"lbfgs", "ceres"}
                                            : std::vector<std::string>{optimizer};
  std::vector<double> lengths;
  if (piece == "sweep") {
    lengths = {std::numeric_limits<double>::infinity(), 4.0, 3.0, 2.0};
  } else if (piece == "default") {
    lengths = {base.max_piece_length};
  } else {
    lengths = {piece == "inf" ? std::numeric_limits<double>::infinity() : std::atof(piece.c_str())};
  }
  for (const std::string& opt : optimizers) {
    for (double len : lengths) {
      GcopterParams p = base;
      p.optimizer = opt;
      p.max_piece_length = len;
      char config[64];
      std::snprintf(config, sizeof(config), "%s L=%g", opt.c_str(), len);
      print("maze", config, runSet(maze, p), 30.0, 87.1);
      print("obstacle", config, runSet(obstacle, p), 20.0, 69.8);
      print("dense", config, runSet(dense, p), 0.0, -1.0);
    }
  }
  return 0;
}
