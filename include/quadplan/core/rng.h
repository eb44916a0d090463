// Explicitly seeded RNG. Distributions are implemented here (not std::*_distribution, whose
// output is implementation-defined) so the same seed gives the same bytes on every platform.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace quadplan {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  uint64_t next() { return engine_(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // Uniform integer in [lo, hi] (inclusive); rejection sampling avoids modulo bias.
  int64_t integer(int64_t lo, int64_t hi) {
    const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;
    if (span == 0) return static_cast<int64_t>(engine_());
    const uint64_t limit = UINT64_MAX - UINT64_MAX % span;
    uint64_t x;
    do {
      x = engine_();
    } while (x >= limit);
    return lo + static_cast<int64_t>(x % span);
  }
  bool bernoulli(double p) { return uniform01() < p; }
  // Standard normal by Box-Muller (no cached second value: keeps the state simple).
  double normal(double mean = 0.0, double stddev = 1.0) {
    double u1 = uniform01();
    while (u1 <= 0.0) u1 = uniform01();
    const double u2 = uniform01();
    return mean + stddev * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  // Derives an independent child seed (e.g. one per map or per planner run).
  uint64_t childSeed() { return engine_() ^ 0x9E3779B97F4A7C15ULL; }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace quadplan
