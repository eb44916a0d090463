// ECS on the product's maps, one core: computeEcs from the map's points as `ecs` and the
// pipeline run it (voxelisation into a bit grid + density/structure counts + the exact maximum
// free distance: coarse bound, then the truncated transform, planes reusing equal rows of the
// plane below, with its pruned last pass). Maps as bench_stages
// makes them (same generators, seeds and maze p spread; real windows from --realmaps). Per map
// type: median of per-map medians of wall and thread CPU time, ms per 10^6 voxels, and the
// split voxelise / max free distance (the rest is the density/structure pass). --dump prints
// every map's ECS values to 17 digits (A/B equality across commits); --edt adds the full exact
// transform alone for comparison. Target: <= 8 ms per 10^6-voxel map (issue #11).
//   bench_ecs [--maps maze:10,obstacles:10,real:6] [--reps 5] [--seed 1] [--realmaps DIR]
//             [--dump] [--edt]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/ecs/ecs.h"
#include "quadplan/ecs/ecs_bits.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/map/cloud_io.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;

namespace {

[[noreturn]] void usageError(const std::string& msg) {
  std::fprintf(stderr, "quadplan: error: bench_ecs: %s\n", msg.c_str());
  std::exit(2);
}

struct Options {
  std::vector<std::pair<std::string, int>> maps = {{"maze", 10}, {"obstacles", 10}};
  int reps = 5;
  uint64_t seed = 1;
  std::string realmaps;
  bool dump = false, edt = false;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usageError(a + " needs a value");
      return argv[++i];
    };
    if (a == "--maps") {
      const std::string err = bench::parseMapCounts(value(), &o.maps);
      if (!err.empty()) usageError(err);
    } else if (a == "--reps") {
      o.reps = std::atoi(value().c_str());
      if (o.reps < 1) usageError("--reps must be >= 1");
    } else if (a == "--seed") {
      o.seed = std::strtoull(value().c_str(), nullptr, 10);
    } else if (a == "--realmaps") {
      o.realmaps = value();
    } else if (a == "--dump") {
      o.dump = true;
    } else if (a == "--edt") {
      o.edt = true;
    } else if (a == "-h" || a == "--help") {
      std::printf(
          "usage: bench_ecs [--maps maze:10,obstacles:10,real:6] [--reps 5] [--seed 1]\n"
          "  [--realmaps DIR] [--dump] [--edt]\n");
      std::exit(0);
    } else {
      usageError("unknown argument '" + a + "'");
    }
  }
  return o;
}

std::vector<std::vector<Vec3>> loadRealClouds(const std::string& dir) {
  if (dir.empty()) usageError("real maps need --realmaps DIR");
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".pcd") == 0 &&
        name.find(".compressed.") == std::string::npos)
      files.push_back(name);
  }
  if (ec) usageError("--realmaps " + dir + ": " + ec.message());
  if (files.empty()) usageError("--realmaps " + dir + ": no .pcd cloud there");
  std::sort(files.begin(), files.end());  // as bench_stages: one cloud per scene, sorted
  std::vector<std::vector<Vec3>> clouds;
  for (const std::string& name : files) {
    auto c = loadCloud(dir + "/" + name);
    if (!c.ok()) usageError(c.message);
    clouds.push_back(std::move(c.value));
  }
  return clouds;
}

struct TypeSamples {
  std::vector<double> wall, cpu, per_mvox, voxelise, mfd, edt, voxels;
};

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  const double target_ms = 8.0;  // per 10^6-voxel map (issue #11)
  std::vector<std::vector<Vec3>> real_clouds;
  for (const auto& [type, count] : opt.maps)
    if (type == "real" && count > 0 && real_clouds.empty())
      real_clouds = loadRealClouds(opt.realmaps);
  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  const VehicleModel vehicle;
  std::map<std::string, TypeSamples> by_type;
  std::vector<std::string> order;
  int map_index = 0;
  for (const auto& [type, count] : opt.maps) {
    order.push_back(type);
    for (int k = 0; k < count; ++k, ++map_index) {
      MapGenParams params;
      if (type == "maze") params.maze.p = count > 1 ? 0.5 * k / (count - 1) : 0.1;
      const uint64_t seed = opt.seed * 1000003ULL + static_cast<uint64_t>(map_index);
      const std::vector<Vec3>* cloud =
          type == "real" ? &real_clouds[static_cast<size_t>(k) % real_clouds.size()] : nullptr;
      auto map = generateMap(type, seed, params, cloud, productMapGenHooks(params));
      if (!map.ok()) {
        std::fprintf(stderr, "bench_ecs: %s seed %llu: %s (skipped)\n", type.c_str(),
                     static_cast<unsigned long long>(seed), map.message.c_str());
        continue;
      }
      EcsParams ep;
      ep.grid = map.value.box;
      ep.robot_radius = vehicle.radius;
      std::vector<double> wall, cpu, vox, mfd, edt;
      ecs_detail::BitGrid bits;
      Ecs e;
      for (int r = 0; r < opt.reps; ++r) {
        const Stopwatch w;
        const double c0 = bench::cpuSeconds();
        auto res = computeEcs(map.value.points, ep);
        cpu.push_back(bench::cpuSeconds() - c0);
        wall.push_back(w.seconds());
        if (!res.ok()) usageError(res.message);
        e = res.value;
        // The phases separately, as computeEcs runs them (bit grid, maximum free distance).
        double t0 = bench::cpuSeconds();
        ecs_detail::voxelise(map.value.points, ep.grid, &bits, nullptr);
        double t1 = bench::cpuSeconds();
        vox.push_back(t1 - t0);
        volatile int64_t sink = ecs_detail::maxFreeSquared(bits);
        (void)sink;
        mfd.push_back(bench::cpuSeconds() - t1);
        if (opt.edt) {
          auto g = VoxelGrid::create(ep.grid);
          g.value.insertPoints(map.value.points);
          t0 = bench::cpuSeconds();
          volatile float s2 = g.value.distanceField()[0];
          (void)s2;
          edt.push_back(bench::cpuSeconds() - t0);
        }
      }
      TypeSamples& s = by_type[type];
      s.wall.push_back(1e3 * bench::median(wall));
      s.cpu.push_back(1e3 * bench::median(cpu));
      s.per_mvox.push_back(1e3 * bench::median(cpu) * 1e6 / static_cast<double>(e.voxels));
      s.voxelise.push_back(1e3 * bench::median(vox));
      s.mfd.push_back(1e3 * bench::median(mfd));
      if (opt.edt) s.edt.push_back(1e3 * bench::median(edt));
      s.voxels.push_back(static_cast<double>(e.voxels));
      if (opt.dump)
        std::printf("dump %s %llu density %.17g clutter %.17g structure %.17g occupied %lld "
                    "voxels %lld max_free_distance %.17g cpu_ms %.2f\n",
                    type.c_str(), static_cast<unsigned long long>(seed), e.density, e.clutter,
                    e.structure, static_cast<long long>(e.occupied),
                    static_cast<long long>(e.voxels), e.max_free_distance,
                    1e3 * bench::median(cpu));
    }
  }
  std::printf("load average before: %.2f %.2f %.2f; %d reps per map; medians of per-map medians\n",
              load[0], load[1], load[2], opt.reps);
  std::printf("%-10s %5s %10s %9s %9s %11s %12s %9s %9s\n", "map", "maps", "voxels", "wall_ms",
              "cpu_ms", "cpu_ms/Mvox", "voxelise_ms", "mfd_ms", "edt_ms");
  bool met = true;
  for (const std::string& type : order) {
    const TypeSamples& s = by_type[type];
    if (s.cpu.empty()) continue;
    const double per = bench::median(s.per_mvox);
    met = met && per <= target_ms;
    std::printf("%-10s %5zu %10.0f %9.2f %9.2f %11.2f %12.2f %9.2f %9.2f\n", type.c_str(),
                s.cpu.size(), bench::median(s.voxels), bench::median(s.wall),
                bench::median(s.cpu), per, bench::median(s.voxelise), bench::median(s.mfd),
                bench::median(s.edt));
  }
  getloadavg(load, 3);
  std::printf("load average after: %.2f %.2f %.2f\n", load[0], load[1], load[2]);
  std::printf("target (thread CPU <= %.0f ms per 10^6 voxels, every type): %s\n", target_ms,
              met ? "met" : "NOT met");
  return 0;
}
