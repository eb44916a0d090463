// Small helpers shared by the benchmark programs (medians, not means: robust on noisy CI).
#pragma once

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "quadplan/mapgen/mapgen.h"

namespace quadplan {
namespace bench {

// --maps TYPE:COUNT,...: the registered map types with their counts; "" or the error.
inline std::string parseMapCounts(const std::string& list,
                                  std::vector<std::pair<std::string, int>>* out) {
  out->clear();
  const auto types = mapTypes();
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) continue;
    const size_t colon = item.find(':');
    if (colon == std::string::npos) return "--maps wants TYPE:COUNT, got '" + item + "'";
    const std::string count = item.substr(colon + 1);
    char* end = nullptr;
    const long n = std::strtol(count.c_str(), &end, 10);
    if (count.empty() || *end != '\0' || n < 0) return "bad map count in '" + item + "'";
    const std::string type = item.substr(0, colon);
    if (std::find(types.begin(), types.end(), type) == types.end())
      return "unknown map type '" + type + "' (known: maze, obstacles, real)";
    out->emplace_back(type, static_cast<int>(n));
  }
  return "";
}

// NaN for an empty sample (nothing to report, not zero).
inline double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Linear-interpolation quantile (q in [0, 1]); NaN for an empty sample.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// Thread CPU time [s]: robust against other processes competing for the cores.
inline double cpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace bench
}  // namespace quadplan
