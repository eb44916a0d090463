// Small helpers shared by the benchmark programs (medians, not means: robust on noisy CI).
#pragma once

#include <time.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace quadplan {
namespace bench {

// NaN for an empty sample (nothing to report, not zero).
inline double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Thread CPU time [s]: robust against other processes competing for the cores.
inline double cpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace bench
}  // namespace quadplan
