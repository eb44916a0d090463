// Sampling front-end benchmark (RRT*, SST; any registered front-end with --only) on maps of the
// product generator (generateMap: maze, obstacles, real) turned into planning maps as the
// pipeline does (buildPlanningMap: vehicle radius + inflation, floor), goal tolerance and
// limits from the default PipelineConfig, budget 0.2 s on the chosen clock (cpu by default).
// Prints per map type and planner: success (of all maps, and of those JPS solves on the
// planning map: the generator's feasibility filter ignores the floor), median time, median samples / vertices, next to
// the paper's figures (labelled as such).
//   bench_sampling [--maps N] [--only NAME[,NAME]] [--types maze,obstacles,real]
//                  [--clock cpu|wall] [--budget S] [--config YAML] [--cloud-dir DIR]
//                  [--seed0 N] [--verbose]
// --config may list several YAML mappings separated by ';' (one row per variant).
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
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/frontend/frontend.h"
#include "quadplan/map/cloud_io.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;
using bench::median;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ','))
    if (!x.empty()) out.push_back(x);
  return out;
}

struct Case {
  std::string type;
  uint64_t seed;
  PlanningMap map;
  State start, goal;
  double occupancy = 0.0, start_clear = 0.0, goal_clear = 0.0;
  bool feasible = true;  // JPS (no deadline) connects start and goal region on the planning map
};

// The paper's Table I front-end success (%) and Table II front-end time (ms).
struct PaperRow {
  double maze, obstacles, real, ms;
};
const std::map<std::string, PaperRow> kPaper = {
    {"rrt_star", {99.8, 99.8, 98.5, -1}},
    {"sst", {33.8, 73.1, -1, 204}},
};

}  // namespace

int main(int argc, char** argv) {
  int maps = 50;
  uint64_t seed0 = 100;
  std::string only = "rrt_star,sst", types = "maze,obstacles", clock_name = "cpu", config;
  std::string cloud_dir = "/work/shared/realmaps";
  double budget = 0.2;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : "";
    if (a == "--verbose") {
      verbose = true;
      continue;
    }
    if (a == "--maps") maps = std::atoi(v);
    else if (a == "--only") only = v;
    else if (a == "--types") types = v;
    else if (a == "--clock") clock_name = v;
    else if (a == "--budget") budget = std::atof(v);
    else if (a == "--config") config = v;
    else if (a == "--cloud-dir") cloud_dir = v;
    else if (a == "--seed0") seed0 = std::strtoull(v, nullptr, 10);
    else {
      std::fprintf(stderr, "quadplan: error: unknown option %s\n", a.c_str());
      return 2;
    }
    ++i;
  }
  BudgetClock clock;
  if (!parseBudgetClock(clock_name, &clock)) {
    std::fprintf(stderr, "quadplan: error: --clock must be cpu or wall\n");
    return 2;
  }
  setLogLevel(LogLevel::kWarn);
  PipelineConfig cfg;
  MapGenParams gen;
  // Real maps: the shared clouds in turn (the .pcd ones; octomap .bt duplicates one of them).
  std::vector<std::string> clouds;
  for (const char* c : {"forest_als_bcts1_lasR.pcd", "forest_tls_lonestar_pdal.pcd",
                        "indoor_corridor_octomap_geb079.pcd", "indoor_room_pcl_room_scan1.pcd",
                        "street_pandar64_pjlab.pcd", "urban_als_ahn_2386_9702.pcd"})
    clouds.push_back(cloud_dir + "/" + c);
  std::map<std::string, std::vector<Vec3>> cloud_cache;

  std::vector<Case> cases;
  for (const std::string& type : split(types)) {
    for (int i = 0; i < maps; ++i) {
      const uint64_t seed = seed0 + i;
      MapGenParams mp = gen;
      const std::vector<Vec3>* cloud = nullptr;
      if (type == "real") {
        const std::string& file = clouds[i % clouds.size()];
        if (!cloud_cache.count(file)) {
          auto loaded = loadCloud(file);
          if (!loaded.ok()) {
            std::fprintf(stderr, "skip %s: %s\n", file.c_str(), loaded.message.c_str());
            cloud_cache[file] = {};
          } else {
            cloud_cache[file] = std::move(loaded.value);
          }
        }
        if (cloud_cache[file].empty()) continue;
        cloud = &cloud_cache[file];
      }
      auto g = generateMap(type, seed, mp, cloud, productMapGenHooks(mp));
      if (!g.ok()) {
        std::fprintf(stderr, "skip %s seed %llu: %s\n", type.c_str(),
                     static_cast<unsigned long long>(seed), g.message.c_str());
        continue;
      }
      PipelineParams pp = cfg.pipeline;
      pp.grid.origin = g.value.box.origin;
      pp.grid.size = g.value.box.size;
      auto pm = buildPlanningMap(g.value.points, pp, cfg.vehicle.radius);
      if (!pm.ok()) continue;
      Case c{type, seed, pm.value, g.value.start, g.value.goal, 0.0, 0.0, 0.0};
      if (g.value.info.count("start_clearance")) c.start_clear = g.value.info.at("start_clearance");
      if (g.value.info.count("goal_clearance")) c.goal_clear = g.value.info.at("goal_clearance");
      if (g.value.info.count("occupancy")) c.occupancy = g.value.info.at("occupancy");
      {
        auto jps = frontEndRegistry().create("jps");
        c.feasible =
            jps && jps->plan(frontEndProblem(c.map, c.start, c.goal, 0, cfg), StopCondition()).ok();
      }
      cases.push_back(std::move(c));
    }
  }

  std::printf("budget %.3f s on the %s clock; goal region %.2f m (goal_tolerance - goal_margin); "
              "%zu maps\n",
              budget, toString(clock), cfg.pipeline.frontEndGoalTolerance(), cases.size());
  std::printf("%-9s %-10s %7s %8s %8s %9s %9s %10s %10s %9s | %s\n", "planner", "maps", "ok",
              "ok[%]", "feas[%]", "time[ms]", "cpu[ms]", "samples", "vertices", "first[ms]",
              "paper: success %, front-end ms");
  std::vector<std::string> variants;
  {
    std::stringstream ss(config);
    std::string x;
    while (std::getline(ss, x, ';')) variants.push_back(x);
    if (variants.empty()) variants.push_back("");
  }
  for (const std::string& name : split(only)) {
    for (const std::string& variant : variants) {
    if (!variant.empty()) std::printf("%s %s\n", name.c_str(), variant.c_str());
    for (const std::string& type : split(types)) {
      auto fe = frontEndRegistry().create(name);
      if (!fe) {
        std::fprintf(stderr, "quadplan: error: unknown front-end %s\n", name.c_str());
        return 2;
      }
      std::string err = fe->configure(cfg.plannerYaml(name));
      if (err.empty() && !variant.empty()) err = fe->configure(variant);
      if (!err.empty()) {
        std::fprintf(stderr, "quadplan: error: %s: %s\n", name.c_str(), err.c_str());
        return 2;
      }
      std::vector<double> time, cpu, samples, vertices, first;
      int ok = 0, runs = 0, feasible = 0, ok_feasible = 0;
      std::string failed;
      for (const Case& c : cases) {
        if (c.type != type) continue;
        const Problem p = frontEndProblem(c.map, c.start, c.goal, c.seed, cfg);
        const double c0 = clockSeconds(BudgetClock::kThreadCpu);
        Result<Path> r = fe->plan(p, StopCondition::afterSeconds(budget, clock));
        const double used = clockSeconds(BudgetClock::kThreadCpu) - c0;
        ++runs;
        feasible += c.feasible;
        ok_feasible += c.feasible && r.ok();
        if (verbose)
          std::printf("  %s %s seed %llu occ %.3f clear %.2f/%.2f: %s %.1f ms, %g samples, %g vertices %s\n",
                      name.c_str(), type.c_str(), static_cast<unsigned long long>(c.seed),
                      c.occupancy, c.start_clear, c.goal_clear, r.ok() ? "ok" : toString(r.status), r.stats["time"] * 1e3,
                      r.stats["samples"], r.stats["expansions"], r.ok() ? "" : r.message.c_str());
        samples.push_back(r.stats["samples"]);
        vertices.push_back(r.stats["expansions"]);
        if (!r.ok()) {
          failed += " " + std::to_string(c.seed) + (c.feasible ? "" : "(infeasible)");
          continue;
        }
        ++ok;
        time.push_back(r.stats["time"] * 1e3);
        cpu.push_back(used * 1e3);
        if (r.stats.count("first_solution_time")) first.push_back(r.stats["first_solution_time"] * 1e3);
      }
      std::string paper = "-";
      if (kPaper.count(name)) {
        const PaperRow& pr = kPaper.at(name);
        const double s = type == "maze" ? pr.maze : type == "obstacles" ? pr.obstacles : pr.real;
        char buf[64];
        std::snprintf(buf, sizeof buf, "%s%%, %s ms", s < 0 ? "n/a " : std::to_string(s).substr(0, 4).c_str(),
                      pr.ms < 0 ? "n/a" : std::to_string(static_cast<int>(pr.ms)).c_str());
        paper = buf;
      }
      std::printf("%-9s %-10s %3d/%-3d %8.1f %8.1f %9.1f %9.1f %10.0f %10.0f %9.1f | %s\n",
                  name.c_str(), type.c_str(), ok, runs, runs ? 100.0 * ok / runs : 0.0,
                  feasible ? 100.0 * ok_feasible / feasible : 0.0, median(time),
                  median(cpu), median(samples), median(vertices), median(first), paper.c_str());
      if (!failed.empty())
        std::printf("          failed seeds:%s (%d of %d maps JPS-feasible on the planning map)\n",
                    failed.c_str(), feasible, runs);
    }
    }
  }
  return 0;
}
