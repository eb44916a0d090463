// bench_stages: the product's stage times on the product's maps. Generates N maps of each type
// with generateMap() (as `quadplan_cli generate`), prepares each planning map with
// buildPlanningMap() and runs every front-end x back-end combination through runEpisode() (as
// `quadplan_cli plan`), R times per map. Per stage it prints the median of per-map medians,
// the p90 and the max over maps, the map count and the stage's success count, with the machine
// and its load average; --json / --csv write the same for comparisons across commits.
//
//   bench_stages [--maps maze:10,obstacles:10,real:10] [--reps 3] [--seed 1]
//                [--frontends jps,astar,...] [--backends gcopter,...] [--config FILE]
//                [--realmaps DIR] [--json FILE] [--csv FILE]
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_util.h"
#include "quadplan/core/atomic_file.h"
#include "quadplan/core/log.h"
#include "quadplan/ecs/ecs.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/map/cloud_io.h"
#include "quadplan/mapgen/mapgen.h"

namespace qp = quadplan;
using Json = nlohmann::json;
using qp::bench::quantile;

namespace {

struct Options {
  std::vector<std::pair<std::string, int>> maps = {{"maze", 10}, {"obstacles", 10}, {"real", 10}};
  int reps = 3;
  uint64_t seed = 1;
  std::vector<std::string> frontends;  // empty: every registered front-end
  std::vector<std::string> backends;   // empty: every registered back-end
  std::string config;                  // pipeline YAML ("" = defaults)
  std::string realmaps;                // directory of real clouds (.pcd)
  std::string json_out, csv_out;
};

[[noreturn]] void usageError(const std::string& msg) {
  std::fprintf(stderr, "bench_stages: error: %s\n", msg.c_str());
  std::exit(2);
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usageError(a + " needs a value");
      return argv[++i];
    };
    if (a == "--maps") {
      const std::string err = qp::bench::parseMapCounts(value(), &o.maps);
      if (!err.empty()) usageError(err);
    } else if (a == "--reps") {
      o.reps = std::atoi(value().c_str());
      if (o.reps < 1) usageError("--reps must be >= 1");
    } else if (a == "--seed") {
      o.seed = std::strtoull(value().c_str(), nullptr, 10);
    } else if (a == "--frontends") {
      o.frontends = splitList(value());
    } else if (a == "--backends") {
      o.backends = splitList(value());
    } else if (a == "--config") {
      o.config = value();
    } else if (a == "--realmaps") {
      o.realmaps = value();
    } else if (a == "--json") {
      o.json_out = value();
    } else if (a == "--csv") {
      o.csv_out = value();
    } else if (a == "-h" || a == "--help") {
      std::printf(
          "usage: bench_stages [--maps maze:10,obstacles:10,real:10] [--reps 3] [--seed 1]\n"
          "  [--frontends a,b] [--backends a,b] [--config FILE] [--realmaps DIR]\n"
          "  [--json FILE] [--csv FILE]\n");
      std::exit(0);
    } else {
      usageError("unknown argument '" + a + "'");
    }
  }
  return o;
}


Json machine() {
  Json m;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.rfind("model name", 0) == 0) {
      m["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  m["cores"] = sysconf(_SC_NPROCESSORS_ONLN);
  utsname u{};
  if (uname(&u) == 0) m["host"] = u.nodename;
  return m;
}

std::vector<double> loadAverage() {
  double l[3] = {0, 0, 0};
  if (getloadavg(l, 3) != 3) return {};
  return {l[0], l[1], l[2]};
}

// Per (map type, row, stage): one median per map [s], and whether the stage succeeded there.
struct Samples {
  std::vector<double> per_map_median;  // wall time
  std::vector<double> per_map_cpu;     // thread CPU time (where measured)
  int successes = 0;
  int attempts = 0;
  std::map<std::string, std::vector<double>> counts;  // size statistics of the first run, per map
};

// Size statistics printed per stage (where the stage reports them): where the time goes.
const std::map<std::string, std::vector<std::string>> kCountStats = {
    {"frontend", {"points"}},
    {"corridor", {"seeds", "seed_time", "polytopes", "faces"}},
    {"backend", {"pieces", "variables", "iterations", "evaluations", "duration", "attempts", "setup_time",
                 "opt_time", "check_time"}}};
using Key = std::tuple<std::string, std::string, std::string>;  // map type, row, stage

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  qp::setLogLevel(qp::LogLevel::kWarn);

  qp::PipelineConfig cfg;
  if (!opt.config.empty()) {
    auto c = qp::PipelineConfig::fromFile(opt.config);
    if (!c.ok()) usageError(opt.config + ": " + c.message);
    cfg = c.value;
  }
  const std::vector<std::string> frontends =
      opt.frontends.empty() ? qp::frontEndRegistry().names() : opt.frontends;
  const std::vector<std::string> backends =
      opt.backends.empty() ? qp::backEndRegistry().names() : opt.backends;
  for (const auto& f : frontends)
    if (!qp::frontEndRegistry().has(f))
      usageError("unknown front-end '" + f + "' (known: " + qp::frontEndRegistry().namesJoined() +
                 ")");
  for (const auto& b : backends)
    if (b != "none" && !qp::backEndRegistry().has(b))
      usageError("unknown back-end '" + b + "' (known: " + qp::backEndRegistry().namesJoined() +
                 ", none)");

  std::vector<std::vector<qp::Vec3>> real_clouds;
  std::vector<std::string> real_names;
  for (const auto& [type, count] : opt.maps)
    if (type == "real" && count > 0 && real_clouds.empty()) {
      if (opt.realmaps.empty()) usageError("real maps need --realmaps DIR");
      // One cloud per scene, as the sweeps' `clouds: auto`: the plain .pcd files.
      std::vector<std::string> files;
      std::error_code ec;
      for (const auto& entry : std::filesystem::directory_iterator(opt.realmaps, ec)) {
        const std::string name = entry.path().filename().string();
        const bool pcd = name.size() > 4 && name.compare(name.size() - 4, 4, ".pcd") == 0;
        if (pcd && name.find(".compressed.") == std::string::npos) files.push_back(name);
      }
      if (ec) usageError("--realmaps " + opt.realmaps + ": " + ec.message());
      if (files.empty()) usageError("--realmaps " + opt.realmaps + ": no .pcd cloud there");
      std::sort(files.begin(), files.end());
      for (const std::string& name : files) {
        auto c = qp::loadCloud(opt.realmaps + "/" + name);
        if (!c.ok()) usageError(c.message);
        real_clouds.push_back(std::move(c.value));
        real_names.push_back(name);
      }
    }

  const std::vector<double> load_before = loadAverage();
  std::map<Key, Samples> table;
  Json per_map = Json::array();
  qp::MapGenParams gen;
  int map_index = 0;
  for (const auto& [type, count] : opt.maps) {
    for (int k = 0; k < count; ++k, ++map_index) {
      qp::MapGenParams params = gen;
      // Mazes spread the wall-deletion probability over [0, 0.5] as the sweeps do.
      if (type == "maze") params.maze.p = count > 1 ? 0.5 * k / (count - 1) : 0.1;
      const uint64_t seed = opt.seed * 1000003ULL + static_cast<uint64_t>(map_index);
      const std::vector<qp::Vec3>* cloud =
          type == "real" ? &real_clouds[static_cast<size_t>(k) % real_clouds.size()] : nullptr;
      qp::Stopwatch gen_watch;
      auto m = qp::generateMap(type, seed, params, cloud, qp::productMapGenHooks(params));
      const double gen_time = gen_watch.seconds();
      if (!m.ok()) {
        std::fprintf(stderr, "bench_stages: %s seed %llu: %s (map skipped)\n", type.c_str(),
                     static_cast<unsigned long long>(seed), m.message.c_str());
        continue;
      }
      Json jm = {{"type", type}, {"seed", seed}, {"generate", gen_time}};
      if (type == "real") jm["cloud"] = real_names[static_cast<size_t>(k) % real_names.size()];
      table[{type, "map", "generate"}].per_map_median.push_back(gen_time);

      // Map preparation and ECS, R times each; the last planning map is kept for the stages.
      std::map<std::string, std::vector<double>> prep, prep_cpu;
      qp::PlanningMap pm;
      for (int r = 0; r < opt.reps; ++r) {
        qp::Stopwatch build_watch;
        auto built = qp::buildPlanningMap(m.value.points, cfg.pipeline, cfg.vehicle.radius);
        prep_cpu["map_total"].push_back(build_watch.cpuSeconds());
        if (!built.ok()) usageError("planning map: " + built.message);
        const auto& t = built.value.prep_times;
        prep["voxelise"].push_back(t.voxelise);
        prep["distance_field"].push_back(t.distance_field);
        prep["collision_grid"].push_back(t.collision_grid);
        prep["point_index"].push_back(t.point_index);
        prep["map_total"].push_back(t.total());
        qp::EcsParams ep;
        ep.grid = m.value.box;
        ep.robot_radius = cfg.vehicle.radius;
        qp::Stopwatch ecs_watch;
        auto ecs = qp::computeEcs(m.value.points, ep);
        prep["ecs"].push_back(ecs_watch.seconds());
        prep_cpu["ecs"].push_back(ecs_watch.cpuSeconds());
        if (!ecs.ok()) usageError("ecs: " + ecs.message);
        pm = built.value;
      }
      for (const auto& [stage, v] : prep) {
        Samples& s = table[{type, "map", stage}];
        s.per_map_median.push_back(qp::bench::median(v));
        s.attempts += 1;
        s.successes += 1;
        jm[stage] = qp::bench::median(v);
      }
      for (const auto& [stage, v] : prep_cpu) {
        table[{type, "map", stage}].per_map_cpu.push_back(qp::bench::median(v));
        jm[stage + "_cpu"] = qp::bench::median(v);
      }

      Json jcombos = Json::object();
      for (const auto& fe : frontends)
        for (const auto& be : backends) {
          const std::string combo = fe + "+" + be;
          std::map<std::string, std::vector<double>> times, cpu_times;
          std::string status;
          Json jcounts = Json::object();
          for (int r = 0; r < opt.reps; ++r) {
            qp::EpisodeRequest req;
            req.start = m.value.start;
            req.goal = m.value.goal;
            req.frontend = fe;
            req.backend = be;
            req.seed = seed;
            qp::Stopwatch episode_watch;
            const qp::EpisodeResult e = qp::runEpisode(pm, req, cfg);
            times["episode"].push_back(episode_watch.seconds());
            cpu_times["episode"].push_back(episode_watch.cpuSeconds());
            for (const auto& [stage, rec] : e.stages) {
              times[stage].push_back(rec.time);
              auto cpu = rec.stats.find("cpu_time");
              if (cpu != rec.stats.end()) cpu_times[stage].push_back(cpu->second);
            }
            if (r == 0) {
              status = e.status;
              for (const auto& [stage, rec] : e.stages) {
                auto names = kCountStats.find(stage);
                if (names == kCountStats.end()) continue;
                for (const std::string& n : names->second) {
                  auto v = rec.stats.find(n);
                  if (v != rec.stats.end()) jcounts[stage + "_" + n] = v->second;
                }
              }
              for (const auto& [stage, rec] : e.stages) {
                Samples& s = table[{type, combo, stage}];
                s.attempts += 1;
                s.successes += rec.status == qp::Status::kSuccess ? 1 : 0;
                auto names = kCountStats.find(stage);
                if (names == kCountStats.end()) continue;
                for (const std::string& n : names->second) {
                  auto v = rec.stats.find(n);
                  if (v != rec.stats.end()) s.counts[n].push_back(v->second);
                }
              }
              Samples& s = table[{type, combo, "episode"}];
              s.attempts += 1;
              s.successes += e.success() ? 1 : 0;
            }
          }
          Json jc = {{"status", status}};
          for (const auto& [name, v] : jcounts.items()) jc[name] = v;
          for (const auto& [stage, v] : times) {
            const double med = qp::bench::median(v);
            table[{type, combo, stage}].per_map_median.push_back(med);
            jc[stage] = med;
          }
          for (const auto& [stage, v] : cpu_times) {
            const double med = qp::bench::median(v);
            table[{type, combo, stage}].per_map_cpu.push_back(med);
            jc[stage + "_cpu"] = med;
          }
          jcombos[combo] = jc;
        }
      jm["combos"] = jcombos;
      per_map.push_back(jm);
    }
  }
  const std::vector<double> load_after = loadAverage();

  // Stage order as the pipeline runs them.
  const std::vector<std::string> order = {"generate", "voxelise", "distance_field",
                                          "collision_grid", "point_index", "map_total", "ecs",
                                          "frontend", "corridor", "backend", "validation",
                                          "verify", "episode"};
  auto rank = [&](const std::string& s) {
    return std::find(order.begin(), order.end(), s) - order.begin();
  };
  std::vector<Key> keys;
  for (const auto& kv : table) keys.push_back(kv.first);
  std::stable_sort(keys.begin(), keys.end(), [&](const Key& a, const Key& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) < std::get<0>(b);
    if (std::get<1>(a) != std::get<1>(b)) {
      if (std::get<1>(a) == "map") return true;
      if (std::get<1>(b) == "map") return false;
      return std::get<1>(a) < std::get<1>(b);
    }
    return rank(std::get<2>(a)) < rank(std::get<2>(b));
  });

  const Json mach = machine();
  std::printf("bench_stages: %s, %d cores; load average %.2f %.2f %.2f before, %.2f %.2f %.2f after\n",
              mach.value("cpu", std::string("?")).c_str(), mach.value("cores", 0),
              load_before.size() == 3 ? load_before[0] : NAN, load_before.size() == 3 ? load_before[1] : NAN,
              load_before.size() == 3 ? load_before[2] : NAN, load_after.size() == 3 ? load_after[0] : NAN,
              load_after.size() == 3 ? load_after[1] : NAN, load_after.size() == 3 ? load_after[2] : NAN);
  std::printf("per stage: median of per-map medians (%d runs per map), p90 and max over maps; wall "
              "time, and the thread's CPU time (cpu_ms: what load on other cores does not inflate)\n",
              opt.reps);
  std::printf("%-10s %-22s %-15s %5s %8s %10s %10s %10s %10s\n", "maps", "row", "stage", "n",
              "success", "median_ms", "p90_ms", "max_ms", "cpu_ms");
  Json rows = Json::array();
  std::ostringstream csv;
  csv << "map_type,row,stage,maps,successes,attempts,median_ms,p90_ms,max_ms,cpu_median_ms,"
         "cpu_p90_ms\n";
  for (const Key& k : keys) {
    const Samples& s = table[k];
    const double med = qp::bench::median(s.per_map_median) * 1e3;
    const double p90 = quantile(s.per_map_median, 0.9) * 1e3;
    const double mx = s.per_map_median.empty()
                          ? NAN
                          : *std::max_element(s.per_map_median.begin(), s.per_map_median.end()) * 1e3;
    const double cpu = qp::bench::median(s.per_map_cpu) * 1e3;
    const double cpu90 = quantile(s.per_map_cpu, 0.9) * 1e3;
    const auto& [type, row, stage] = k;
    char succ[32] = "-";
    if (s.attempts > 0) std::snprintf(succ, sizeof(succ), "%d/%d", s.successes, s.attempts);
    std::printf("%-10s %-22s %-15s %5zu %8s %10.2f %10.2f %10.2f %10.2f\n", type.c_str(),
                row.c_str(), stage.c_str(), s.per_map_median.size(), succ, med, p90, mx, cpu);
    rows.push_back({{"map_type", type}, {"row", row}, {"stage", stage},
                    {"maps", s.per_map_median.size()}, {"successes", s.successes},
                    {"attempts", s.attempts}, {"median_ms", med}, {"p90_ms", p90},
                    {"max_ms", mx}, {"cpu_median_ms", std::isnan(cpu) ? Json() : Json(cpu)},
                    {"cpu_p90_ms", std::isnan(cpu90) ? Json() : Json(cpu90)}});
    csv << type << ',' << row << ',' << stage << ',' << s.per_map_median.size() << ','
        << s.successes << ',' << s.attempts << ',' << med << ',' << p90 << ',' << mx << ','
        << (std::isnan(cpu) ? std::string() : std::to_string(cpu)) << ','
        << (std::isnan(cpu90) ? std::string() : std::to_string(cpu90)) << '\n';
  }
  // Size statistics (first run per map, median over the maps where the stage reported them).
  std::printf("\nsizes (first run per map): median [max] over maps\n");
  for (const Key& k : keys) {
    const Samples& s = table[k];
    if (s.counts.empty()) continue;
    const auto& [type, row, stage] = k;
    std::printf("%-10s %-22s %-15s", type.c_str(), row.c_str(), stage.c_str());
    Json jc = Json::object();
    for (const auto& [name, v] : s.counts) {
      const double mx = *std::max_element(v.begin(), v.end());
      std::printf(" %s %.4g [%.4g]", name.c_str(), qp::bench::median(v), mx);
      jc[name] = {{"median", qp::bench::median(v)}, {"max", mx}, {"maps", v.size()}};
    }
    std::printf("\n");
    for (auto& jr : rows)
      if (jr["map_type"] == type && jr["row"] == row && jr["stage"] == stage) jr["sizes"] = jc;
  }
  // The paper's Table II (authors' machine, their maps, all map types pooled): context only.
  const Json paper = {{"source", "paper Table II, total computation time of successful runs [ms]"},
                      {"frontend_ms", {{"jps", 77}, {"rrt_star", 109}, {"mpl", 184}, {"sst", 204},
                                       {"dispersion", 185}}},
                      {"total_with_gcopter_ms", {{"jps", 815}, {"rrt_star", 479}, {"mpl", 328},
                                                 {"sst", 538}, {"dispersion", 586}}},
                      {"total_with_altro_ms", {{"jps", 115}, {"rrt_star", 135}, {"mpl", 216},
                                               {"sst", 269}, {"dispersion", 244}}}};
  std::printf("\nfor context, NOT measured here - the paper's Table II (authors' machine, all map "
              "types pooled):\n  front-end ms: JPS 77, RRT* 109, MPL 184, SST 204, dispersion 185;"
              " total with GCOPTER: 815, 479, 328, 538, 586; with ALTRO: 115, 135, 216, 269, 244\n");

  Json out = {{"schema", "quadplan.bench_stages/1"},
              {"machine", mach},
              {"load_before", load_before},
              {"load_after", load_after},
              {"reps", opt.reps},
              {"seed", opt.seed},
              {"frontends", frontends},
              {"backends", backends},
              {"config", opt.config},
              {"rows", rows},
              {"maps", per_map},
              {"paper", paper}};
  if (!opt.json_out.empty()) {
    std::string err = qp::writeFileAtomic(opt.json_out, out.dump(2) + "\n");
    if (!err.empty()) usageError(err);
  }
  if (!opt.csv_out.empty()) {
    std::string err = qp::writeFileAtomic(opt.csv_out, csv.str());
    if (!err.empty()) usageError(err);
  }
  return 0;
}
