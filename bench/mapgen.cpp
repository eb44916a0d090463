// Median generation time per map (generator + start/goal + feasibility filter, all attempts)
// for maze and obstacle maps over seeds 1..N. Target: <= 100 ms per map.
//   build/devel/lib/quadplan/bench_mapgen [num_seeds=20]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_util.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;

using bench::median;

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  const double target_ms = 100.0;
  const MapGenParams params;
  bool all_met = true;
  std::printf("%-10s %6s %10s %10s %10s %10s %10s %9s\n", "type", "maps", "median_ms",
              "max_ms", "gen_ms", "check_ms", "attempts", "failed");
  for (const std::string type : {"maze", "obstacles"}) {
    std::vector<double> total, gen, check, attempts;
    int failed = 0;
    for (int s = 1; s <= seeds; ++s) {
      const Stopwatch w;
      auto r = generateMap(type, static_cast<uint64_t>(s), params, nullptr, productMapGenHooks(params));
      total.push_back(1e3 * w.seconds());
      if (!r.ok()) {
        ++failed;
        continue;
      }
      gen.push_back(1e3 * r.stats.at("generate_seconds"));
      check.push_back(1e3 * r.stats.at("check_seconds"));
      attempts.push_back(r.value.attempts);
    }
    const double med = median(total);
    all_met = all_met && med <= target_ms;
    std::printf("%-10s %6d %10.1f %10.1f %10.1f %10.1f %10.1f %9d\n", type.c_str(), seeds, med,
                *std::max_element(total.begin(), total.end()), median(gen), median(check),
                median(attempts), failed);
  }
  std::printf("target: median <= %.0f ms per map (incl. feasibility filter): %s\n", target_ms,
              all_met ? "met" : "NOT met");
  return 0;
}
