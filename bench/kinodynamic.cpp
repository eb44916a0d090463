// Kinodynamic front-end benchmark: "mpl", "sst", "dispersion" and "rrt_star" on maps of the
// product's generators (src/mapgen, as `quadplan_cli generate`; mazes spread the wall-deletion
// probability over [0, 0.5] as bench_stages and the sweeps do) and on the real clouds, through
// the pipeline's front-end stage (planning map, budget and goal tolerance from the config:
// 0.2 s on pipeline.budget_clock, 1 m). A run counts as a success only if the stage succeeded
// AND an independent check of the returned path passes (ends within the goal tolerance, every
// sample within v_max / a_max, polyline collision-free on the inflated map at resolution / 10).
// Prints per map type and planner: success, median over maps of the front-end time (each map
// planned --reps times; per-map median first), next to the paper's Table I / II.
//   bench_kinodynamic [--maps N] [--real N] [--realmaps DIR] [--reps R] [--only a,b]
//                     [--types maze,obstacles,real] [--pick i,j] [--timeout S]
//                     [--config YAML] [--seed-base B] [--verbose] [--diagnose]
// --types / --pick: only these map types / map indices (0-based, as printed by --verbose).
// --seed-base B: map i is generated from the seed of map B + i (another range of maps: B = 50
//   with --maps 50 gives maps 50..99; the maze wall-deletion spread still follows i).
// --config: a pipeline YAML (planner sections such as `mpl: {...}` are applied).
// --verbose: one line per failed run (message and the planner's statistics).
// --diagnose: --verbose plus the map's narrowest passage and JPS's view of it (diagnose()).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <climits>
#include <filesystem>
#include <fstream>
#include <map>
#include <queue>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "quadplan/core/log.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/frontend/frontend.h"
#include "quadplan/map/cloud_io.h"
#include "quadplan/map/path_utils.h"
#include "quadplan/mapgen/feasibility.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;
using bench::median;

namespace {
struct Paper {
  double maze_success, obstacle_success, real_success, time_ms;
};
// The paper's figures (Table I front-end success, Table II front-end computation time).
const std::map<std::string, Paper> kPaper = {{"mpl", {18.7, 82.8, 87.4, 184}},
                                             {"sst", {33.8, 73.1, 73.8, 204}},
                                             {"dispersion", {86.0, 76.5, 75.4, 185}},
                                             {"rrt_star", {99.8, 99.8, 98.5, 109}}};
struct Summary {
  int ok = 0, runs = 0;
  int via_route = 0;  // successes whose every run needed the route fallback (mpl, dispersion)
  std::vector<double> time, time_ok;  // per-map medians [s]
  std::vector<double> duration_ok;     // per-map median trajectory duration of successes [s]
  std::map<std::string, int> failures;
};

// Independent check of a front-end path (no planner code): the reason it fails, or "".
std::string checkPath(const Path& p, const Problem& prob) {
  if (!p.timed() || p.velocities.size() != p.size() || p.accelerations.size() != p.size())
    return "untimed";
  if ((p.positions.back() - prob.goal.pos).norm() > prob.goal_tolerance + 1e-9) return "goal";
  for (size_t k = 0; k < p.size(); ++k)
    if (!(p.velocities[k].norm() <= prob.limits.v_max + 1e-6) ||
        !(p.accelerations[k].norm() <= prob.limits.a_max + 1e-6))
      return "limits";
  if (firstCollidingSegmentDense(p, *prob.map, prob.map->resolution() / 10) != -1)
    return "collision";
  return "";
}

// --diagnose: why a failed map is hard, independently of the planner. On the planning map:
// the 6-connected reachability (gridReachable: a face-connected voxel path, whose centre-to-
// centre segments every exact segment check accepts), JPS and whether its segments pass the
// conservative segment check, the widest route start -> goal (max over 6-connected voxel paths
// of the minimum free clearance, i.e. the narrowest passage the map forces) with its location,
// the start / goal clearance, and an x-y slice around the bottleneck.
// f(linear index) for each of the 6 face neighbours of c that is inside the map and free.
template <class F>
void forFreeFaceNeighbours(const VoxelGrid& map, const Vec3i& c, F&& f) {
  for (int a = 0; a < 3; ++a)
    for (int d = -1; d <= 1; d += 2) {
      Vec3i m = c;
      m(a) += d;
      if (map.inBounds(m) && !map.occupied(m)) f(map.linear(m));
    }
}

void diagnose(const Problem& prob, const std::string& tag) {
  const VoxelGrid& map = *prob.map;
  const double res = map.resolution();
  const std::vector<float> dist = map.distanceField();  // [m] to the nearest occupied voxel
  const Vec3i n = map.dims();
  const bool reach6 = gridReachable(map, prob.start.pos, prob.goal.pos, prob.goal_tolerance);
  std::string jps_info = "no jps";
  if (frontEndRegistry().has("jps")) {
    auto jps = frontEndRegistry().create("jps");
    auto r = jps->plan(prob, StopCondition());
    if (!r.ok()) {
      jps_info = std::string("jps ") + toString(r.status);
    } else {
      int bad = 0;
      for (size_t k = 0; k + 1 < r.value.size(); ++k)
        bad += segmentCollidesConservative(map, r.value.positions[k], r.value.positions[k + 1]);
      jps_info = "jps ok (" + std::to_string(r.value.size()) + " points, " + std::to_string(bad) +
                 " segments rejected by the conservative check)";
    }
  }
  // Widest path (bottleneck Dijkstra: maximise the minimum clearance along the route).
  const int64_t s0 = map.linear(map.toIndex(prob.start.pos));
  std::vector<float> width(map.numVoxels(), -1.0f);
  std::vector<int64_t> parent(map.numVoxels(), -1);
  std::priority_queue<std::pair<float, int64_t>> open;
  width[s0] = dist[s0];
  open.push({dist[s0], s0});
  int64_t reached = -1;
  const double tol2 = prob.goal_tolerance * prob.goal_tolerance;
  while (!open.empty()) {
    const auto [w, v] = open.top();
    open.pop();
    if (w < width[v]) continue;
    const Vec3i c = map.unlinear(v);
    if ((map.center(c) - prob.goal.pos).squaredNorm() <= tol2) {
      reached = v;
      break;
    }
    forFreeFaceNeighbours(map, c, [&](int64_t mi) {
      const float wm = std::min(w, dist[mi]);
      if (wm > width[mi]) {
        width[mi] = wm;
        parent[mi] = v;
        open.push({wm, mi});
      }
    });
  }
  const double cs = dist[s0], cg = dist[map.linear(map.toIndex(prob.goal.pos))];
  std::fprintf(stderr, "  [%s] 6-connected reachable: %s; %s; start clearance %.2f m, goal %.2f m\n",
               tag.c_str(), reach6 ? "yes" : "NO", jps_info.c_str(), cs, cg);
  if (reached < 0) return;
  // The narrowest clearance every route must pass (c*), then the route with the fewest voxels
  // of clearance <= c* (0-1 BFS): those voxels are the passage; render the slice through them.
  const float cstar = width[reached];
  std::vector<int> cnt(map.numVoxels(), INT32_MAX);
  std::fill(parent.begin(), parent.end(), -1);
  std::deque<int64_t> dq;
  cnt[s0] = dist[s0] <= cstar + 1e-6f;
  dq.push_back(s0);
  int64_t end_v = -1;
  while (!dq.empty()) {
    const int64_t v = dq.front();
    dq.pop_front();
    const Vec3i c = map.unlinear(v);
    if ((map.center(c) - prob.goal.pos).squaredNorm() <= tol2) {
      if (end_v < 0 || cnt[v] < cnt[end_v]) end_v = v;
      continue;
    }
    forFreeFaceNeighbours(map, c, [&](int64_t mi) {
      const int w = dist[mi] <= cstar + 1e-6f;
      if (cnt[v] + w < cnt[mi]) {
        cnt[mi] = cnt[v] + w;
        parent[mi] = v;
        w ? dq.push_back(mi) : dq.push_front(mi);
      }
    });
  }
  std::vector<int64_t> narrow;
  double route = 0.0;
  std::vector<char> mark(map.numVoxels(), 0);
  for (int64_t v = end_v; v >= 0; v = parent[v]) {
    mark[v] = 1;
    if (dist[v] <= cstar + 1e-6f) narrow.push_back(v);
    if (parent[v] >= 0) route += res;
  }
  std::reverse(narrow.begin(), narrow.end());
  const Vec3i bc = map.unlinear(narrow.empty() ? end_v : narrow[narrow.size() / 2]);
  const Vec3 bp = map.center(bc);
  std::fprintf(stderr,
               "  [%s] every route passes clearance %.2f m (%.2f voxels); fewest such voxels on a "
               "route: %zu (route %.1f m), middle one at (%.2f, %.2f, %.2f), %.1f m from the "
               "start, %.1f m from the goal\n",
               tag.c_str(), cstar, cstar / res, narrow.size(), route, bp.x(), bp.y(), bp.z(),
               (bp - prob.start.pos).norm(), (bp - prob.goal.pos).norm());
  if (!narrow.empty()) {
    const Vec3 a = map.center(map.unlinear(narrow.front())),
               z = map.center(map.unlinear(narrow.back()));
    std::fprintf(stderr, "  [%s] narrow stretch from (%.2f, %.2f, %.2f) to (%.2f, %.2f, %.2f)\n",
                 tag.c_str(), a.x(), a.y(), a.z(), z.x(), z.y(), z.z());
  }
  // x-y and x-z slices through it, 41 x 41 voxels: # occupied, . free, o the route, B centre.
  for (int plane = 0; plane < 2; ++plane) {
    const int ax2 = plane == 0 ? 1 : 2;  // vertical axis of the picture: y or z
    std::fprintf(stderr, "  [%s] %s slice at %s = %.2f (rows: %s descending)\n", tag.c_str(),
                 plane == 0 ? "x-y" : "x-z", plane == 0 ? "z" : "y",
                 plane == 0 ? bp.z() : bp.y(), plane == 0 ? "y" : "z");
    for (int j = std::min(n(ax2) - 1, bc(ax2) + 20); j >= std::max(0, bc(ax2) - 20); --j) {
      std::string row = "    ";
      for (int i = std::max(0, bc.x() - 20); i <= std::min(n.x() - 1, bc.x() + 20); ++i) {
        Vec3i c = bc;
        c.x() = i;
        c(ax2) = j;
        const int64_t li = map.linear(c);
        row += c == bc ? 'B' : map.occupied(c) ? '#' : mark[li] ? 'o' : '.';
      }
      std::fprintf(stderr, "%s\n", row.c_str());
    }
  }
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

[[noreturn]] void usage(const std::string& msg) {
  if (!msg.empty()) std::fprintf(stderr, "quadplan: error: %s\n", msg.c_str());
  std::fprintf(stderr,
               "usage: bench_kinodynamic [--maps N] [--real N] [--realmaps DIR] [--reps R] "
               "[--only a,b] [--types maze,obstacles,real] [--pick i,j] [--timeout S] [--config YAML] "
               "[--seed-base B] [--verbose] [--diagnose]\n");
  std::exit(2);
}
}  // namespace

int main(int argc, char** argv) {
  int maps = 10, real = 0, reps = 1, seed_base = 0;
  std::string only, config_path, realmaps, types = "maze,obstacles,real";
  std::vector<int> pick;  // map indices to run (empty: all)
  double timeout = -1;
  bool verbose = false, diag = false;
  for (int i = 1; i < argc; ++i) {
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(std::string(argv[i]) + " needs a value");
      return argv[++i];
    };
    const std::string a = argv[i];
    if (a == "--maps") maps = std::atoi(value().c_str());
    else if (a == "--real") real = std::atoi(value().c_str());
    else if (a == "--realmaps") realmaps = value();
    else if (a == "--reps") reps = std::max(1, std::atoi(value().c_str()));
    else if (a == "--only") only = value();
    else if (a == "--types") types = value();
    else if (a == "--pick")
      for (const std::string& x : split(value())) pick.push_back(std::atoi(x.c_str()));
    else if (a == "--timeout") timeout = std::atof(value().c_str());
    else if (a == "--config") config_path = value();
    else if (a == "--seed-base") seed_base = std::max(0, std::atoi(value().c_str()));
    else if (a == "--verbose") verbose = true;
    else if (a == "--diagnose") verbose = diag = true;
    else usage("unknown argument '" + a + "'");
  }
  setLogLevel(LogLevel::kWarn);
  std::string yaml;
  if (!config_path.empty()) {
    std::ifstream in(config_path);
    if (!in) usage("cannot read " + config_path);
    std::stringstream ss;
    ss << in.rdbuf();
    yaml = ss.str();
  }
  auto cfg_r = PipelineConfig::fromYaml(yaml);
  if (!cfg_r.ok()) usage(cfg_r.message);
  PipelineConfig cfg = cfg_r.value;
  if (timeout > 0) cfg.pipeline.frontend_timeout = timeout;
  std::vector<std::string> planners;
  for (const std::string& n : only.empty() ? std::vector<std::string>{"mpl", "sst", "dispersion",
                                                                      "rrt_star"}
                                           : split(only)) {
    if (!frontEndRegistry().has(n)) usage("unknown front-end '" + n + "'");
    planners.push_back(n);
  }

  std::vector<std::vector<Vec3>> clouds;
  if (real > 0) {
    if (realmaps.empty()) usage("--real needs --realmaps DIR");
    std::vector<std::string> files;  // one cloud per scene: the plain .pcd files
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(realmaps, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.size() > 4 && name.compare(name.size() - 4, 4, ".pcd") == 0 &&
          name.find(".compressed.") == std::string::npos)
        files.push_back(name);
    }
    if (ec || files.empty()) usage("--realmaps " + realmaps + ": no .pcd cloud");
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) {
      auto c = loadCloud(realmaps + "/" + f);
      if (!c.ok()) usage(c.message);
      clouds.push_back(std::move(c.value));
    }
  }

  const std::vector<double> load0 = [] {
    double l[3] = {0, 0, 0};
    if (getloadavg(l, 3) != 3) return std::vector<double>{NAN, NAN, NAN};
    return std::vector<double>{l[0], l[1], l[2]};
  }();
  MapGenParams gen;
  std::map<std::string, std::map<std::string, Summary>> sum;  // type -> planner -> summary
  for (const std::string& type : split(types)) {
    const int count = type == "real" ? real : maps;
    for (int i = 0; i < count; ++i) {
      if (!pick.empty() && std::find(pick.begin(), pick.end(), i) == pick.end()) continue;
      MapGenParams mp = gen;
      if (type == "maze") mp.maze.p = count > 1 ? 0.5 * i / (count - 1) : 0.1;
      const std::vector<Vec3>* cloud = type == "real" ? &clouds[i % clouds.size()] : nullptr;
      const uint64_t seed = 7919ull * static_cast<uint64_t>(seed_base + i) + 1;
      auto gm = generateMap(type, seed, mp, cloud, productMapGenHooks(mp));
      if (!gm.ok()) {
        std::fprintf(stderr, "%s %d: %s (skipped)\n", type.c_str(), i, gm.message.c_str());
        continue;
      }
      auto pm = buildPlanningMap(gm.value.points, cfg.pipeline, cfg.vehicle.radius);
      if (!pm.ok()) {
        std::fprintf(stderr, "%s %d: %s (skipped)\n", type.c_str(), i, pm.message.c_str());
        continue;
      }
      Problem prob = frontEndProblem(pm.value, gm.value.start, gm.value.goal, 0, cfg);
      for (const std::string& name : planners) {
        auto fe = frontEndRegistry().create(name);
        const std::string err = fe->configure(cfg.plannerYaml(name));
        if (!err.empty()) usage(name + ": " + err);
        std::vector<double> times, durations;
        bool all_ok = true, all_route = true;
        std::string why;
        for (int r = 0; r < reps; ++r) {
          auto res = runFrontEndStage(*fe, pm.value, prob.start, prob.goal, seed + r, cfg);
          times.push_back(cfg.pipeline.budget_clock == "wall" ? res.stats["time"]
                                                              : res.stats["cpu_time"]);
          std::string bad = res.ok() ? checkPath(res.value, prob) : toString(res.status);
          if (!bad.empty() && why.empty()) {
            why = bad;
            if (verbose) {
              std::fprintf(stderr, "%s %d %s: %s: %s |", type.c_str(), i, name.c_str(),
                           bad.c_str(), res.message.c_str());
              for (const auto& [k, v] : res.stats) std::fprintf(stderr, " %s=%g", k.c_str(), v);
              std::fprintf(stderr, "\n");
              if (diag) diagnose(prob, type + " " + std::to_string(i));
            }
          }
          all_ok = all_ok && bad.empty();
          if (bad.empty() && !res.value.times.empty()) durations.push_back(res.value.times.back());
          auto stat = [&](const char* k) { return res.stats.count(k) ? res.stats.at(k) : 0.0; };
          all_route = all_route && (stat("route_stage") > 0 || stat("route_fallback") > 0);
        }
        Summary& s = sum[type][name];
        ++s.runs;
        s.time.push_back(median(times));
        if (all_ok) {
          ++s.ok;
          s.via_route += all_route;
          s.time_ok.push_back(median(times));
          s.duration_ok.push_back(median(durations));
        } else {
          ++s.failures[why];
        }
      }
    }
  }
  double load1[3] = {NAN, NAN, NAN};
  getloadavg(load1, 3);
  std::printf("front-end budget %.3f s (%s clock), goal region %.2f m (pipeline.goal_tolerance "
              "%.2f - goal_margin %.2f), %d maze + %d obstacle "
              "+ %d real maps (seed base %d), %d rep(s); load average before %.2f, after %.2f (1 min)\n",
              cfg.pipeline.frontend_timeout, cfg.pipeline.budget_clock.c_str(),
              cfg.pipeline.frontEndGoalTolerance(), cfg.pipeline.goal_tolerance,
              cfg.pipeline.goal_margin, maps, maps, real, seed_base, reps, load0[0], load1[0]);
  std::printf("%-10s %-10s %5s %8s %10s %10s %8s | %-32s\n", "map", "planner", "maps", "success",
              "med ms", "med ok ms", "traj s", "PAPER Table I success / II ms");
  for (const std::string type : {"maze", "obstacles", "real"}) {
    if (!sum.count(type)) continue;
    for (const std::string& name : planners) {
      const Summary& s = sum[type][name];
      const Paper& pp = kPaper.at(name);
      const double paper = type == "maze" ? pp.maze_success
                           : type == "obstacles" ? pp.obstacle_success
                                                 : pp.real_success;
      std::string fails;
      for (const auto& [st, n] : s.failures) fails += " " + st + ":" + std::to_string(n);
      const std::string route =
          s.via_route > 0 ? "  (" + std::to_string(s.via_route) + " via the route fallback)" : "";
      char paper_s[32];
      if (std::isnan(paper)) std::snprintf(paper_s, sizeof paper_s, "   -  ");
      else std::snprintf(paper_s, sizeof paper_s, "%5.1f%%", paper);
      std::printf("%-10s %-10s %5d %7.1f%% %10.1f %10.1f %8.2f | paper: %s, %3.0f ms%s%s\n",
                  type.c_str(), name.c_str(), s.runs, 100.0 * s.ok / std::max(1, s.runs),
                  1e3 * median(s.time), 1e3 * median(s.time_ok), median(s.duration_ok), paper_s,
                  pp.time_ms, fails.empty() ? "" : ("  (failures:" + fails + ")").c_str(),
                  route.c_str());
    }
  }
  return 0;
}
