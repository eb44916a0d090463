// Grid-search front-end benchmark on the product's maps: the maps `generate` makes (mazes
// with the wall-deletion probability spread over [0, 0.5] and obstacle maps, seeds as
// bench_stages), the pipeline's planning map (buildPlanningMap) and its front-end problem
// (start, goal, tolerance, limits, budget of the config). Each plan runs on a fresh instance,
// as runEpisode does ("cold": includes the per-map grid build), and again on the instance kept
// ("warm"). Prints per planner and map type the median of per-map medians of the wall time
// (and thread CPU time of the cold plan),
// the setup (grid build) share, expansions and jump steps, the JPS / A* time ratio (median of
// per-map ratios, maps where both succeed) and checks that both return the same grid cost.
// --dump 1 prints every plan's status, grid cost, path cost, expansions, pushes, jump steps and
// a digest of the path points to 17 digits (A/B equality across commits).
//   bench_frontend [--maps 10] [--reps 3] [--seed 1] [--planners jps,astar] [--config FILE]
//                  [--dump 1]
#include <sys/utsname.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "quadplan/core/log.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/frontend/frontend.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;
using bench::median;

namespace {

[[noreturn]] void usageError(const std::string& msg) {
  std::fprintf(stderr, "quadplan: error: %s\n", msg.c_str());
  std::exit(2);
}

double loadAverage1() {
  double l[3] = {0, 0, 0};
  return getloadavg(l, 3) > 0 ? l[0] : std::nan("");
}

struct PerMap {
  bool ok = false;
  double cold = 0, cold_cpu = 0, warm = 0, setup = 0, expansions = 0, jump_steps = 0, grid_cost = 0;
};

struct Column {
  std::vector<double> cold, cold_cpu, warm, setup, expansions, jump_steps;
  int ok = 0, runs = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int maps = 10, reps = 3;
  uint64_t seed = 1;
  std::string config;
  bool dump = false;
  std::vector<std::string> planners = {"jps", "astar"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usageError("option " + a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--maps") {
      maps = std::atoi(v.c_str());
    } else if (a == "--reps") {
      reps = std::atoi(v.c_str());
    } else if (a == "--seed") {
      seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (a == "--config") {
      config = v;
    } else if (a == "--dump") {
      dump = v != "0";
    } else if (a == "--planners") {
      planners.clear();
      std::stringstream ss(v);
      for (std::string p; std::getline(ss, p, ',');) planners.push_back(p);
    } else {
      usageError("unknown option " + a);
    }
  }
  if (maps < 1 || reps < 1) usageError("--maps and --reps must be >= 1");
  for (const auto& p : planners)
    if (!frontEndRegistry().has(p)) usageError("unknown front-end '" + p + "'");
  setLogLevel(LogLevel::kWarn);
  PipelineConfig cfg;
  if (!config.empty()) {
    auto c = PipelineConfig::fromFile(config);
    if (!c.ok()) usageError(config + ": " + c.message);
    cfg = c.value;
  }
  BudgetClock clock = BudgetClock::kThreadCpu;
  parseBudgetClock(cfg.pipeline.budget_clock, &clock);
  utsname un{};
  uname(&un);
  std::printf("bench_frontend: %d maps per type, %d reps, host %s, load %.2f before\n", maps,
              reps, un.nodename, loadAverage1());

  const MapGenParams gen;
  int map_index = 0;
  for (const std::string type : {"maze", "obstacles"}) {
    std::map<std::string, Column> cols;
    std::vector<double> ratios;
    int cost_mismatch = 0, compared = 0;
    for (int k = 0; k < maps; ++k, ++map_index) {
      MapGenParams params = gen;
      if (type == "maze") params.maze.p = maps > 1 ? 0.5 * k / (maps - 1) : 0.1;
      const uint64_t s = seed * 1000003ULL + static_cast<uint64_t>(map_index);
      auto m = generateMap(type, s, params, nullptr, productMapGenHooks(params));
      if (!m.ok()) {
        std::fprintf(stderr, "bench_frontend: %s seed %llu: %s (skipped)\n", type.c_str(),
                     static_cast<unsigned long long>(s), m.message.c_str());
        continue;
      }
      auto pm = buildPlanningMap(m.value.points, cfg.pipeline, cfg.vehicle.radius);
      if (!pm.ok()) usageError("planning map: " + pm.message);
      const Problem prob = frontEndProblem(pm.value, m.value.start, m.value.goal, s, cfg);
      std::map<std::string, PerMap> res;
      for (const std::string& name : planners) {
        std::vector<double> cold, cold_cpu, warm, setup;
        PerMap pmr;
        pmr.ok = true;
        std::unique_ptr<FrontEnd> kept;
        for (int r = 0; r < reps; ++r) {
          auto fe = frontEndRegistry().create(name);
          const std::string err = fe->configure(cfg.plannerYaml(name));
          if (!err.empty()) usageError(name + ": " + err);
          const Stopwatch w;
          const double c0 = bench::cpuSeconds();
          Result<Path> out =
              fe->plan(prob, StopCondition::afterSeconds(cfg.pipeline.frontend_timeout, clock));
          cold_cpu.push_back(bench::cpuSeconds() - c0);
          cold.push_back(w.seconds());
          setup.push_back(out.stats["setup_time"]);
          pmr.ok = pmr.ok && out.ok();
          pmr.expansions = out.stats["expansions"];
          pmr.jump_steps = out.stats["jump_steps"];
          pmr.grid_cost = out.stats["grid_cost"];
          if (dump && r == 0) {
            double digest = 0.0;  // position-weighted sum: any moved or reordered point shows
            for (size_t i = 0; i < out.value.positions.size(); ++i)
              digest += static_cast<double>(i + 1) * out.value.positions[i].dot(Vec3(1, 3, 7));
            std::printf("dump %s %llu %s %s grid_cost %.17g cost %.17g expansions %.0f pushes "
                        "%.0f jump_steps %.0f points %zu digest %.17g\n",
                        type.c_str(), static_cast<unsigned long long>(s), name.c_str(),
                        toString(out.status), out.stats["grid_cost"],
                        out.stats["cost"], out.stats["expansions"], out.stats["pushes"],
                        out.stats["jump_steps"], out.value.positions.size(), digest);
          }
          kept = std::move(fe);
        }
        for (int r = 0; r < reps; ++r) {
          const Stopwatch w;
          kept->plan(prob, StopCondition::afterSeconds(cfg.pipeline.frontend_timeout, clock));
          warm.push_back(w.seconds());
        }
        pmr.cold = median(cold) * 1e3;
        pmr.cold_cpu = median(cold_cpu) * 1e3;
        pmr.warm = median(warm) * 1e3;
        pmr.setup = median(setup) * 1e3;
        Column& c = cols[name];
        ++c.runs;
        if (pmr.ok) {
          ++c.ok;
          c.cold.push_back(pmr.cold);
          c.cold_cpu.push_back(pmr.cold_cpu);
          c.warm.push_back(pmr.warm);
          c.setup.push_back(pmr.setup);
          c.expansions.push_back(pmr.expansions);
          c.jump_steps.push_back(pmr.jump_steps);
        }
        res[name] = pmr;
      }
      if (res.count("jps") && res.count("astar") && res["jps"].ok && res["astar"].ok) {
        ratios.push_back(res["jps"].cold / res["astar"].cold);
        ++compared;
        if (std::abs(res["jps"].grid_cost - res["astar"].grid_cost) > 1e-9) ++cost_mismatch;
      }
    }
    std::printf("\n%-9s %-7s %6s %10s %10s %10s %10s %12s %12s\n", type.c_str(), "planner",
                "ok", "cold_ms", "cold_cpu", "warm_ms", "setup_ms", "expansions", "jump_steps");
    for (const std::string& name : planners) {
      const Column& c = cols[name];
      std::printf("%-9s %-7s %3d/%-2d %10.2f %10.2f %10.2f %10.2f %12.0f %12.0f\n", "",
                  name.c_str(), c.ok, c.runs, median(c.cold), median(c.cold_cpu), median(c.warm),
                  median(c.setup),
                  median(c.expansions), median(c.jump_steps));
    }
    if (compared > 0)
      std::printf("%-9s jps/astar cold time: median ratio %.3f over %d maps; grid cost differs "
                  "on %d\n",
                  "", median(ratios), compared, cost_mismatch);
  }
  std::printf("\nload %.2f after. Targets (issue #11, bench_stages' figure is the product's): "
              "JPS <= 6 ms on mazes, <= 5 ms on obstacle maps, <= 0.2x A* on obstacle maps\n",
              loadAverage1());
  return 0;
}
