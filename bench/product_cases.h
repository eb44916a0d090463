// Product inputs for the corridor and GCOPTER benchmarks: maps made by generateMap() with the
// product's hooks and the same seeds and maze spread as bench_stages, prepared by
// buildPlanningMap(), and the JPS stage's timed path (runFrontEndStage) on each.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/frontend/frontend.h"
#include "quadplan/map/cloud_io.h"
#include "quadplan/mapgen/mapgen.h"

namespace quadplan {
namespace bench {

struct ProductCase {
  std::string type;
  uint64_t seed = 0;
  PlanningMap map;
  State start, goal;
  Path path;  // the JPS stage's timed reference
};

// `maps` of each type in `types` (order as given); real clouds from `realmaps` (one per
// scene, the .pcd files, as bench_stages). Cases whose JPS stage fails are skipped.
inline std::vector<ProductCase> productCases(const std::vector<std::string>& types, int maps,
                                             const std::string& realmaps,
                                             const PipelineConfig& cfg, uint64_t seed = 1,
                                             const std::string& frontend = "jps") {
  std::vector<ProductCase> out;
  std::vector<std::vector<Vec3>> clouds;
  for (const std::string& t : types)
    if (t == "real" && clouds.empty() && !realmaps.empty()) {
      std::vector<std::string> files;
      std::error_code ec;
      for (const auto& e : std::filesystem::directory_iterator(realmaps, ec)) {
        const std::string n = e.path().filename().string();
        if (n.size() > 4 && n.compare(n.size() - 4, 4, ".pcd") == 0 &&
            n.find(".compressed.") == std::string::npos)
          files.push_back(n);
      }
      std::sort(files.begin(), files.end());
      for (const std::string& n : files) {
        auto c = loadCloud(realmaps + "/" + n);
        if (c.ok()) clouds.push_back(std::move(c.value));
      }
    }
  MapGenParams gen;
  int map_index = 0;
  for (const std::string& type : types) {
    const int count = type == "real" ? std::min<int>(maps, static_cast<int>(clouds.size())) : maps;
    for (int k = 0; k < count; ++k, ++map_index) {
      MapGenParams params = gen;
      if (type == "maze") params.maze.p = count > 1 ? 0.5 * k / (count - 1) : 0.1;
      const uint64_t s = seed * 1000003ULL + static_cast<uint64_t>(map_index);
      const std::vector<Vec3>* cloud = type == "real" ? &clouds[k] : nullptr;
      auto m = generateMap(type, s, params, cloud, productMapGenHooks(params));
      if (!m.ok()) continue;
      auto pm = buildPlanningMap(m.value.points, cfg.pipeline, cfg.vehicle.radius);
      if (!pm.ok()) continue;
      auto fe = frontEndRegistry().create(frontend);
      fe->configure(cfg.plannerYaml(frontend));
      ProductCase c;
      c.type = type;
      c.seed = s;
      c.map = pm.value;
      c.start = m.value.start;
      c.goal = m.value.goal;
      auto path = runFrontEndStage(*fe, c.map, c.start, c.goal, s, cfg);
      if (!path.ok()) {
        std::fprintf(stderr, "%s seed %llu: %s failed (%s), skipped\n", type.c_str(),
                     static_cast<unsigned long long>(s), frontend.c_str(), path.message.c_str());
        continue;
      }
      c.path = path.value;
      out.push_back(std::move(c));
    }
  }
  return out;
}

}  // namespace bench
}  // namespace quadplan
