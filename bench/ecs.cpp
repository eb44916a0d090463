// ECS of a 20 x 10 x 5 m map at 0.1 m (1e6 voxels) on one core: median wall time of
// computeEcs from the points (voxelisation + density/structure pass + the exact maximum free
// distance: coarse bound, then the truncated transform with its pruned last pass), on a maze
// and an obstacle map; edt_ms is the full exact transform alone, for comparison. Target:
// median <= 8 ms (issue #11; the paper authors' kd-tree version takes seconds).
//   build/devel/lib/quadplan/bench_ecs [repetitions=15]
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_util.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/ecs/ecs.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 15;
  const double target_ms = 8.0;  // per 10^6-voxel map (issue #11)
  const MapGenParams params;
  bool met = true;
  std::printf("%-10s %6s %12s %12s %12s %10s\n", "map", "reps", "median_ms", "edt_ms",
              "voxels", "target_ms");
  for (const std::string type : {"maze", "obstacles"}) {
    auto map = generateMap(type, 1, params, nullptr, productMapGenHooks(params));
    if (!map.ok()) {
      std::fprintf(stderr, "bench_ecs: %s\n", map.message.c_str());
      return 1;
    }
    EcsParams ep;
    ep.grid = map.value.box;
    std::vector<double> total, edt;
    int64_t voxels = 0;
    for (int r = 0; r < reps; ++r) {
      const Stopwatch w;
      auto e = computeEcs(map.value.points, ep);
      total.push_back(1e3 * w.seconds());
      voxels = e.value.voxels;
      // The distance transform alone, on the same grid.
      auto g = VoxelGrid::create(ep.grid);
      g.value.insertPoints(map.value.points);
      const Stopwatch w2;
      volatile float sink = g.value.distanceField()[0];
      (void)sink;
      edt.push_back(1e3 * w2.seconds());
    }
    const double med = bench::median(total);
    met = met && med <= target_ms;
    std::printf("%-10s %6d %12.1f %12.1f %12lld %10.0f\n", type.c_str(), reps, med,
                bench::median(edt), static_cast<long long>(voxels), target_ms);
  }
  std::printf("target (median <= %.0f ms): %s\n", target_ms, met ? "met" : "NOT met");
  return 0;
}
