// Small helpers shared by the benchmark programs (medians, not means: robust on noisy CI).
#pragma once

#include <algorithm>
#include <vector>

namespace quadplan {
namespace bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

}  // namespace bench
}  // namespace quadplan
