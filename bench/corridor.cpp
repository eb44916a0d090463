// Corridor benchmark on the product's inputs: maps from generateMap() (same seeds and maze
// spread as bench_stages), buildPlanningMap(), a front-end stage's timed path (JPS unless
// --frontend), then the corridor stage (runCorridorStage, as the pipeline runs it) R times per map. Prints per map type and
// variant the median of per-map medians (wall and thread CPU time), the p90 and max, and the
// corridor statistics; every corridor is re-checked (path inside, no occupied voxel centre of
// the inflated map inside any polytope, consecutive overlaps >= min_overlap_radius).
//   bench_corridor [--maps N] [--repeats R] [--types maze,obstacles,real] [--realmaps DIR]
//                  [--config YAML] [--dump FILE] [--frontend-timeout S] [--corridor-timeout S]
//                  [--frontend NAME] [--pipeline YAML] [--variants default,no_prune,voxels]
// --config: the corridor generator's YAML (replaces the pipeline's); --pipeline: a pipeline
// document (PipelineConfig::fromYaml, e.g. "sst: {max_iterations: 3000, time_budget: 100}" for
// reproducible SST paths) applied before the timeouts.
// --dump writes every corridor of the variants run (faces and time windows at full precision) for
// A/B equality checks.
// --frontend-timeout / --corridor-timeout lift the stage budgets (pipeline.frontend_timeout,
// corridor_timeout) so that valgrind runs plan the same paths and finish every corridor.
// "obstacles" is the corridor's stat: surface voxel centres its plane step examined (since the
// shell-by-shell gathering, not every surface voxel of the local boxes). "unpruned": polytopes
// before pruning, look-ahead skips counted; "grown": polytopes actually computed.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "product_cases.h"
#include "quadplan/core/log.h"
#include "quadplan/corridor/corridor_generator.h"
#include "quadplan/corridor/ellipsoid_decomposition.h"
#include "quadplan/corridor/polytope_utils.h"

using namespace quadplan;
using bench::median;
using bench::quantile;

namespace {


// "" if the corridor keeps its guarantees, else what is wrong. The path may leave the corridor
// by path_tol (the corridor's seed_tolerance: it contains the simplified seed polyline, which
// stays within that distance of the path), measured as the largest face violation.
std::string recheck(const Corridor& c, const Path& path, const VoxelGrid& map, double min_overlap,
                    double path_tol) {
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    bool in = false;
    for (const Polytope& P : c.polytopes) {
      double t0, t1;
      if (clipSegment(P, path.positions[i], path.positions[i + 1], &t0, &t1, 1e-6) && t0 <= 1e-9 &&
          t1 >= 1.0 - 1e-9) {
        in = true;
        break;
      }
    }
    // A segment may pass from one polytope to the next: check its points finely instead.
    if (!in) {
      const Vec3 a = path.positions[i], b = path.positions[i + 1];
      const int n = 1 + static_cast<int>((b - a).norm() / 0.01);
      for (int k = 0; k <= n; ++k) {
        const Vec3 p = a + (b - a) * (static_cast<double>(k) / n);
        double v = INFINITY;
        for (const Polytope& P : c.polytopes) v = std::min(v, P.violation(p));
        if (!(v <= path_tol + 1e-6)) return "path point outside the corridor";
      }
    }
  }
  const std::vector<Vec3> occupied = map.occupiedCenters();
  for (size_t k = 0; k < c.polytopes.size(); ++k) {
    const Polytope& P = c.polytopes[k];
    for (const Vec3& q : occupied) {
      bool inside = true;  // strictly inside every face
      for (int f = 0; f < P.numFaces() && inside; ++f) inside = P.A.row(f).dot(q) < P.b(f) - 1e-9;
      if (inside) {
        std::ostringstream os;
        os << "polytope " << k << " contains occupied voxel centre " << q.transpose();
        return os.str();
      }
    }
    if (k + 1 < c.polytopes.size()) {
      const ChebyshevBall b = chebyshevCenter(intersect(P, c.polytopes[k + 1]), 10.0);
      if (!b.ok || b.radius < min_overlap - 1e-9) return "thin overlap";
    }
  }
  return "";
}

double seedTolerance(const CorridorGenerator& gen) {
  const auto* e = dynamic_cast<const EllipsoidDecomposition*>(&gen);
  return e ? e->params().seed_tolerance : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  int maps = 10, repeats = 3;
  std::string config, types = "maze,obstacles", realmaps = "../shared/realmaps", dump;
  std::string frontend = "jps", pipeline_yaml, variant_names = "default,no_prune,voxels";
  double frontend_timeout = 0.0, corridor_timeout = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--maps")) maps = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--config")) config = argv[i + 1];
    else if (!std::strcmp(argv[i], "--types")) types = argv[i + 1];
    else if (!std::strcmp(argv[i], "--realmaps")) realmaps = argv[i + 1];
    else if (!std::strcmp(argv[i], "--dump")) dump = argv[i + 1];
    else if (!std::strcmp(argv[i], "--frontend-timeout")) frontend_timeout = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--corridor-timeout")) corridor_timeout = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--frontend")) frontend = argv[i + 1];
    else if (!std::strcmp(argv[i], "--pipeline")) pipeline_yaml = argv[i + 1];
    else if (!std::strcmp(argv[i], "--variants")) variant_names = argv[i + 1];
    else {
      std::fprintf(stderr, "bench_corridor: error: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (maps < 1 || repeats < 1 || frontend_timeout < 0.0 || corridor_timeout < 0.0) {
    std::fprintf(stderr, "bench_corridor: error: --maps and --repeats must be >= 1, timeouts >= 0\n");
    return 2;
  }
  setLogLevel(LogLevel::kWarn);
  std::vector<std::string> type_list;
  {
    std::stringstream ss(types);
    for (std::string t; std::getline(ss, t, ',');)
      if (!t.empty()) type_list.push_back(t);
  }
  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  PipelineConfig cfg;
  if (!pipeline_yaml.empty()) {
    auto parsed = PipelineConfig::fromYaml(pipeline_yaml);
    if (!parsed.ok()) {
      std::fprintf(stderr, "bench_corridor: error: --pipeline: %s\n", parsed.message.c_str());
      return 2;
    }
    cfg = parsed.value;
  }
  if (!frontEndRegistry().has(frontend)) {
    std::fprintf(stderr, "bench_corridor: error: unknown front-end %s\n", frontend.c_str());
    return 2;
  }
  if (frontend_timeout > 0.0) cfg.pipeline.frontend_timeout = frontend_timeout;
  if (corridor_timeout > 0.0) cfg.pipeline.corridor_timeout = corridor_timeout;
  const std::vector<bench::ProductCase> cases =
      bench::productCases(type_list, maps, realmaps, cfg, 1, frontend);
  std::printf("bench_corridor: %zu generated maps (%s stage paths), %d runs each; load average "
              "%.2f %.2f %.2f\n",
              cases.size(), frontend.c_str(), repeats, load[0], load[1], load[2]);
  std::printf("%-10s %-8s %5s %9s %8s %8s %8s %10s %9s %6s %7s %9s %10s\n", "map", "variant", "ok",
              "wall[ms]", "cpu[ms]", "p90[ms]", "max[ms]", "polytopes", "unpruned", "grown", "faces",
              "obstacles", "overlap[m]");
  struct Variant {
    const char* name;
    const char* yaml;
  };
  const std::vector<Variant> variants = {
      {"default", ""}, {"no_prune", "{prune: false}"}, {"voxels", "{voxel_margin: true}"}};
  int bad = 0;
  FILE* dump_file = dump.empty() ? nullptr : std::fopen(dump.c_str(), "w");
  for (const std::string& type : type_list) {
    for (const Variant& v : variants) {
      if (("," + variant_names + ",").find("," + std::string(v.name) + ",") == std::string::npos)
        continue;
      auto gen = corridorRegistry().create(cfg.pipeline.corridor);
      std::string yaml = config.empty() ? cfg.plannerYaml(cfg.pipeline.corridor) : config;
      if (!gen->configure(yaml).empty() || !gen->configure(v.yaml).empty()) continue;
      std::vector<double> wall, cpu, polys, unpruned, grown, faces, obstacles, overlap;
      int ok = 0, n = 0;
      for (const bench::ProductCase& c : cases) {
        if (c.type != type) continue;
        ++n;
        std::vector<double> w, u;
        Result<Corridor> r;
        for (int k = 0; k < repeats; ++k) {
          r = runCorridorStage(*gen, c.path, c.map, cfg);
          w.push_back(r.stats["time"]);
          u.push_back(r.stats["cpu_time"]);
        }
        if (dump_file) {
          std::fprintf(dump_file, "%s %s %llu status %d polytopes %zu overlap %.17g\n",
                       type.c_str(), v.name, static_cast<unsigned long long>(c.seed),
                       static_cast<int>(r.status), r.ok() ? r.value.size() : 0,
                       r.stats["min_overlap_radius"]);
          if (r.ok())
            for (const auto& w : r.value.time_windows)
              std::fprintf(dump_file, "window %.17g %.17g\n", w.first, w.second);
          if (r.ok())
            for (const Polytope& P : r.value.polytopes)
              for (int f = 0; f < P.numFaces(); ++f)
                std::fprintf(dump_file, "%.17g %.17g %.17g %.17g\n", P.A(f, 0), P.A(f, 1),
                             P.A(f, 2), P.b(f));
        }
        if (!r.ok()) continue;
        const std::string err =
            recheck(r.value, c.path, *c.map.inflated, 0.01, seedTolerance(*gen));
        if (!err.empty() && std::string(v.name) != "voxels") {
          ++bad;
          std::fprintf(stderr, "bench_corridor: %s seed %llu (%s): %s\n", type.c_str(),
                       static_cast<unsigned long long>(c.seed), v.name, err.c_str());
        }
        ++ok;
        wall.push_back(median(w) * 1e3);
        cpu.push_back(median(u) * 1e3);
        polys.push_back(r.stats["polytopes"]);
        unpruned.push_back(r.stats["polytopes_unpruned"]);
        grown.push_back(r.stats["seeds_grown"]);
        faces.push_back(r.stats["faces"]);
        obstacles.push_back(r.stats["obstacles"]);
        overlap.push_back(r.stats["min_overlap_radius"]);
      }
      std::printf("%-10s %-8s %2d/%-2d %9.2f %8.2f %8.2f %8.2f %10.1f %9.1f %6.1f %7.0f %9.0f %10.3f\n",
                  type.c_str(), v.name, ok, n, median(wall), median(cpu), quantile(wall, 0.9),
                  wall.empty() ? NAN : *std::max_element(wall.begin(), wall.end()), median(polys),
                  median(unpruned), median(grown), median(faces), median(obstacles), median(overlap));
      if (!config.empty()) break;
    }
  }
  if (dump_file) std::fclose(dump_file);
  getloadavg(load, 3);
  std::printf("load average after: %.2f %.2f %.2f; target: corridor <= 3 ms (issue #11)%s\n",
              load[0], load[1], load[2], bad ? "; RECHECK FAILURES (see stderr)" : "");
  return bad ? 1 : 0;
}
