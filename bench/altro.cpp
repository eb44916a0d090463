// Benchmark of the ALTRO-style back-end (AL-iLQR on the full quadrotor model).
//
//   bench_altro [--maps N] [--seed S] [--frontends jps,rrt_star] [--ipopt N] [--config YAML]
//               [--types maze,obstacles] [--episodes 1] [--like-stages 1] [--log debug]
//
// Part 1: for generated maze and obstacle maps (seeds S .. S+N-1, the product generator with
// its feasibility filter) and each front-end: front-end -> corridor -> altro, every back-end
// success then judged by the pipeline's validation and verify stages. Prints the success
// rate (of episodes that reached the back-end, and of all episodes) and the median back-end
// time (thread CPU, i.e. without contention from other processes; and wall), next to the
// paper's figures (Table I ALTRO success, Table II ALTRO back-end time), labelled as such.
// Target: median back-end CPU time at most half the paper's.
// Part 2: Ipopt optimality gap on N small rest-to-rest problems (box corridor, 2-3 s):
// (J_altro - J_ipopt) / J_ipopt, both violations, and the Ipopt/altro time ratio.
// --config: a YAML mapping of AltroParams keys applied first. --episodes 1: one line per
// episode (seed, knots, iterations, outer iterations, line-search rollouts, polish steps, CPU
// time, status). --like-stages 1: the maps of `bench_stages --maps maze:N,obstacles:N --seed S`
// (its seeds and maze wall-deletion spread, default budgets). Per front-end it prints the profile of the successes: medians of the knots N,
// iLQR iterations, AL outer iterations, line-search rollouts, polish steps and the CPU time per
// knot and iLQR iteration.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "quadplan/backend/altro/altro.h"
#include "quadplan/backend/altro/ipopt_reference.h"
#include "quadplan/backend/altro/solver.h"
#include "quadplan/core/log.h"
#include "quadplan/core/rng.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;
using bench::cpuSeconds;
using bench::median;
using altro::InputVec;
using altro::StateVec;

namespace {

struct Paper {
  double success;     // Table I ALTRO column [%]
  double backend_ms;  // Table II ALTRO minus front-end [ms]
};
// The paper's figures (GUIDE §5); the obstacle set's time is not broken down per map type.
// A* is not in the paper (NaN: printed as nan, never "MET").
Paper paperFigures(const std::string& type, const std::string& fe) {
  const bool maze = type == "maze";
  if (fe == "jps") return {maze ? 75.2 : 89.5, 38.0};
  if (fe == "rrt_star") return {maze ? 81.2 : 96.0, 26.0};
  if (fe == "mpl") return {maze ? 18.7 : 74.8, 32.0};
  if (fe == "sst") return {maze ? 16.9 : 47.2, 65.0};
  if (fe == "dispersion") return {maze ? 50.4 : 55.1, 59.0};
  return {NAN, NAN};
}

struct SetResult {
  int episodes = 0, reached_backend = 0, successes = 0;
  std::vector<double> cpu, wall, iterations, knots, outer, rollouts, polish, per_knot_iter;
  std::map<std::string, int> failures;
  std::map<std::string, std::vector<double>> phases;  // cpu_* stats of the successes [s]
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) out.push_back(t);
  return out;
}

double statOr(const std::map<std::string, double>& stats, const char* key) {
  const auto it = stats.find(key);
  return it == stats.end() ? NAN : it->second;
}

void runEpisodes(const std::string& type, int maps, uint64_t seed,
                 const std::vector<std::string>& frontends, const std::string& config,
                 bool per_episode, bool like_stages, std::map<std::string, SetResult>* out) {
  PipelineConfig cfg;
  // Generous front-end/corridor budgets: on a loaded machine the wall-clock budgets would
  // drop episodes before the back-end, which is what is measured here. --like-stages keeps
  // the defaults, as bench_stages does.
  if (!like_stages) {
    cfg.pipeline.frontend_timeout = 30.0;
    cfg.pipeline.corridor_timeout = 30.0;
  }
  for (int i = 0; i < maps; ++i) {
    uint64_t s = seed + i;
    MapGenParams gen;
    if (like_stages) {  // bench_stages' maps: mazes first, then obstacle maps, same seeds
      s = seed * 1000003ULL + static_cast<uint64_t>(type == "maze" ? i : maps + i);
      if (type == "maze") gen.maze.p = maps > 1 ? 0.5 * i / (maps - 1) : 0.1;
    }
    auto gm = generateMap(type, s, gen, nullptr, productMapGenHooks(gen));
    if (!gm.ok()) continue;
    PipelineParams pp = cfg.pipeline;
    pp.grid = gm.value.box;
    auto pm = buildPlanningMap(gm.value.points, pp, cfg.vehicle.radius);
    if (!pm.ok()) continue;
    for (const auto& fe_name : frontends) {
      SetResult& r = (*out)[fe_name];
      ++r.episodes;
      auto fe = frontEndRegistry().create(fe_name);
      auto cg = corridorRegistry().create(cfg.pipeline.corridor);
      if (!fe || !cg || !fe->configure(cfg.plannerYaml(fe_name)).empty() ||
          !cg->configure(cfg.plannerYaml(cfg.pipeline.corridor)).empty())
        std::abort();
      State start, goal;
      start.pos = gm.value.start.pos;
      goal.pos = gm.value.goal.pos;
      auto path = runFrontEndStage(*fe, pm.value, start, goal, s, cfg);
      if (!path.ok()) {
        ++r.failures[std::string("frontend:") + toString(path.status)];
        continue;
      }
      auto corridor = runCorridorStage(*cg, path.value, pm.value, cfg);
      if (!corridor.ok()) {
        ++r.failures[std::string("corridor:") + toString(corridor.status)];
        continue;
      }
      ++r.reached_backend;
      altro::AltroBackEnd be;
      if (!be.configure(cfg.plannerYaml("altro")).empty() ||
          (!config.empty() && !be.configure(config).empty()))
        std::abort();
      const double c0 = cpuSeconds();
      auto traj = runBackEndStage(&be, path.value, corridor.value, pm.value, cfg);
      const double cpu = cpuSeconds() - c0;
      if (per_episode)
        std::printf("  %-9s %-10s seed %3llu knots %4.0f it %3.0f outer %2.0f rollouts %3.0f "
                    "polish %2.0f cpu %6.1f ms  %s\n",
                    type.c_str(), fe_name.c_str(), static_cast<unsigned long long>(s),
                    statOr(traj.stats, "knots"), statOr(traj.stats, "iterations"),
                    statOr(traj.stats, "outer_iterations"), statOr(traj.stats, "rollouts"),
                    statOr(traj.stats, "polish_iterations"), 1e3 * cpu,
                    traj.ok() ? "ok" : traj.message.substr(0, 120).c_str());
      if (!traj.ok()) {
        ++r.failures[std::string("backend:") + toString(traj.status) + " (" +
                     traj.message.substr(0, 200) + ")"];
        continue;
      }
      const auto check = runValidationStage(traj.value, path.value, pm.value, cfg);
      const auto verify = runVerifyStage(traj.value, pm.value, cfg);
      if (!check.ok || !verify.ok) {
        ++r.failures[std::string(check.ok ? "verify: " : "validation: ") +
                     (check.ok ? verify.message : check.message).substr(0, 60)];
        continue;
      }
      ++r.successes;
      r.cpu.push_back(cpu);
      r.wall.push_back(traj.stats.at("time"));
      r.iterations.push_back(traj.stats.at("iterations"));
      r.knots.push_back(traj.stats.at("knots"));
      r.outer.push_back(traj.stats.at("outer_iterations"));
      r.rollouts.push_back(statOr(traj.stats, "rollouts"));
      r.polish.push_back(traj.stats.at("polish_iterations"));
      r.per_knot_iter.push_back(cpu / (traj.stats.at("knots") * traj.stats.at("iterations")));
      for (const auto& [key, value] : traj.stats)
        if (key.rfind("cpu_", 0) == 0 && key != "cpu_time") r.phases[key].push_back(value);
    }
  }
}

// Small rest-to-rest problem: straight flight of `length` m along a random horizontal
// direction in a box corridor, reference a quintic rest-to-rest profile over T.
altro::AltroProblem smallProblem(Rng& rng, const altro::AltroParams& params) {
  const double length = rng.uniform(2.0, 4.0), T = rng.uniform(2.0, 3.0);
  const double ang = rng.uniform(0.0, 2 * M_PI);
  const Vec3 a(0, 0, 1), dir(std::cos(ang), std::sin(ang), 0.0), b = a + length * dir;
  const int N = static_cast<int>(std::ceil(T / params.dt));
  VehicleModel vehicle;
  altro::QuadModel model(vehicle);
  std::vector<StateVec> ref(N + 1);
  for (int k = 0; k <= N; ++k) {
    const double s = std::min(1.0, k * params.dt / T);
    const double h = s * s * s * (10 - 15 * s + 6 * s * s);
    const double hd = 30 * s * s * (1 - s) * (1 - s) / T;
    ref[k] = model.hoverState(a + h * length * dir);
    ref[k].segment<3>(altro::kV) = hd * length * dir;
  }
  Box box;
  box.lo = a.cwiseMin(b) - Vec3(0.5, 0.5, 0.5);
  box.hi = a.cwiseMax(b) + Vec3(0.5, 0.5, 0.5);
  altro::AltroProblem p;
  p.setupDirect(vehicle, params, model.hoverState(a), b, ref,
                std::vector<Polytope>(N + 1, Polytope::fromBox(box)), 3.0);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  int maps = 10, ipopt_runs = 5;
  uint64_t seed = 1;
  std::string frontends = "jps,rrt_star", config;
  bool log_debug = false;  // --log debug: the solver's per-outer-iteration trace on stderr
  bool per_episode = false;
  bool like_stages = false;  // --like-stages 1: bench_stages' maps (--maze/obstacles counts = --maps)
  std::vector<std::string> types = {"maze", "obstacles"};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--maps") maps = std::atoi(v.c_str());
    else if (k == "--seed") seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--frontends") frontends = v;
    else if (k == "--ipopt") ipopt_runs = std::atoi(v.c_str());
    else if (k == "--config") config = v;
    else if (k == "--log") log_debug = v == "debug";
    else if (k == "--types") types = split(v);
    else if (k == "--episodes") per_episode = v == "1";
    else if (k == "--like-stages") like_stages = v == "1";
    else {
      std::fprintf(stderr, "quadplan: error: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  setLogLevel(log_debug ? LogLevel::kDebug : LogLevel::kWarn);
  const auto fes = split(frontends);
  for (const std::string& type : types) {
    if (type != "maze" && type != "obstacles") {
      std::fprintf(stderr, "quadplan: error: --types takes maze and obstacles\n");
      return 2;
    }
    std::map<std::string, SetResult> res;
    runEpisodes(type, maps, seed, fes, config, per_episode, like_stages, &res);
    for (const auto& fe : fes) {
      const SetResult& r = res[fe];
      const Paper paper = paperFigures(type, fe);
      const double rate = 100.0 * r.successes / std::max(1, r.reached_backend);
      const double cpu_ms = 1e3 * median(r.cpu);
      std::printf(
          "%-9s %-8s back-end success %3d/%3d (%.1f%%; of all episodes %d/%d)  paper Table I "
          "ALTRO %.1f%%: %s\n",
          type.c_str(), fe.c_str(), r.successes, r.reached_backend, rate, r.successes,
          r.episodes, paper.success, rate >= paper.success ? "MET" : "NOT MET");
      std::printf(
          "%-18s median back-end time cpu %.1f ms (wall %.1f ms), knots %.0f, iterations %.0f  "
          "paper Table II ALTRO back-end %.0f ms: target <= %.0f ms %s\n",
          "", cpu_ms, 1e3 * median(r.wall), median(r.knots), median(r.iterations),
          paper.backend_ms, paper.backend_ms / 2, cpu_ms <= paper.backend_ms / 2 ? "MET" : "NOT MET");
      if (!r.cpu.empty())
        std::printf("%-18s profile (medians): knots %.0f, iLQR iterations %.0f, outer %.0f, "
                    "line-search rollouts %.0f, polish steps %.0f, %.2f us per knot-iteration\n",
                    "", median(r.knots), median(r.iterations), median(r.outer),
                    median(r.rollouts), median(r.polish), 1e6 * median(r.per_knot_iter));
      if (!r.phases.empty()) {
        // Sum over the episodes of each phase's thread CPU time, as a share of the back-end's.
        double all = 0.0;
        for (double c : r.cpu) all += c;
        std::string split;
        for (const auto& [key, v] : r.phases) {
          double sum = 0.0;
          for (double x : v) sum += x;
          char buf[96];
          std::snprintf(buf, sizeof buf, " %s %.1f ms (%.0f%%)", key.c_str() + 4,
                        1e3 * median(v), 100.0 * sum / std::max(all, 1e-12));
          split += buf;
        }
        std::printf("%-18s phases (median, share of the summed CPU time):%s\n", "", split.c_str());
      }
      for (const auto& kv : r.failures)
        std::printf("%18s failure x%d: %s\n", "", kv.second, kv.first.c_str());
    }
  }
  if (ipopt_runs > 0) {
    altro::AltroParams params;
    if (!config.empty()) {
      altro::AltroBackEnd be;
      if (!be.configure(config).empty()) return 2;
      params = be.params();
    }
    Rng rng(seed);
    std::vector<double> gaps, ratios, v_altro, v_ipopt;
    int ipopt_ok = 0, altro_ok = 0;
    for (int i = 0; i < ipopt_runs; ++i) {
      const altro::AltroProblem p = smallProblem(rng, params);
      altro::AlIlqrSolver solver(p);
      const double c0 = cpuSeconds();
      const auto rep = solver.solve(std::vector<InputVec>(p.N(), p.hoverInput()), StopCondition());
      const double t_altro = cpuSeconds() - c0;
      const double c1 = cpuSeconds();
      const auto ip = altro::solveWithIpopt(p);
      const double t_ipopt = cpuSeconds() - c1;
      altro_ok += rep.converged;
      ipopt_ok += ip.solved;
      if (!rep.converged || !ip.solved) continue;
      gaps.push_back((rep.cost - ip.cost) / ip.cost);
      ratios.push_back(t_ipopt / t_altro);
      v_altro.push_back(rep.violation);
      v_ipopt.push_back(ip.violation);
    }
    std::printf(
        "ipopt reference on %d small rest-to-rest problems (N 20-30): altro converged %d, ipopt "
        "solved %d; median optimality gap (J_altro - J_ipopt)/J_ipopt %.3f%% (max %.3f%%); "
        "median violation altro %.1e vs ipopt %.1e; median time ratio ipopt/altro %.1f\n",
        ipopt_runs, altro_ok, ipopt_ok, 100 * median(gaps),
        gaps.empty() ? NAN : 100 * *std::max_element(gaps.begin(), gaps.end()), median(v_altro),
        median(v_ipopt), median(ratios));
  }
  return 0;
}
