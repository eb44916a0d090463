// Test references for the ALTRO-style back-end.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "quadplan/backend/altro/model.h"
#include "quadplan/backend/altro/problem.h"

namespace quadplan {
namespace testing_util {

// Minimum-jerk rest-to-rest reference from a to b over T, knots every params.dt, hovering
// attitude; `bulge` bends the positions sideways (4 s (1 - s) bulge) without changing the
// velocities.
inline std::vector<altro::StateVec> minimumJerkReference(const altro::QuadModel& model,
                                                         const altro::AltroParams& params,
                                                         const Vec3& a, const Vec3& b, double T,
                                                         const Vec3& bulge = Vec3::Zero()) {
  using altro::kV;
  const int N = static_cast<int>(std::ceil(T / params.dt));
  std::vector<altro::StateVec> ref(N + 1);
  for (int k = 0; k <= N; ++k) {
    const double s = std::min(1.0, k * params.dt / T);
    const double h = s * s * s * (10 - 15 * s + 6 * s * s);
    const double hd = 30 * s * s * (1 - s) * (1 - s) / T;
    ref[k] = model.hoverState(a + h * (b - a) + 4 * s * (1 - s) * bulge);
    ref[k].segment<3>(kV) = hd * (b - a);
  }
  return ref;
}

}  // namespace testing_util
}  // namespace quadplan
