// The z pass of a maximum-free-distance computation as a branch and bound, shared by the map's
// maxFreeDistance (src/map/truncated_distance.cpp) and the ECS on its bit grid
// (src/ecs/max_free_distance.cpp), which store their 2-D (x-y pass) values differently.
#pragma once

#include <cstdint>

namespace quadplan {
namespace detail {

constexpr int kColumnRun = 64;  // voxels of a plane evaluated together

// max(best, max over the n <= kColumnRun lanes of a run of plane k of
// D = min_dz g2(plane k + dz) + dz^2): the column minima of the whole run at once (contiguous
// loads; one voxel's column alone costs a cache miss per plane), stopping as soon as no lane is
// above best (the run cannot raise the maximum) or dz^2 reaches the largest lane (no farther
// plane lowers any). A plane whose run minimum + dz^2 reaches the largest lane is not read
// (open space above and below: the sky of real windows). Same integers as one column at a
// time, so the same maximum. plane_at(kk): the run's first 2-D value in plane kk; min_at(kk):
// the run's minimum there. Always inlined, so each caller's target clones vectorise it.
template <class PlaneAt, class MinAt>
[[gnu::always_inline]] inline int maxOverRunColumns(PlaneAt plane_at, MinAt min_at, int n,
                                                    int k, int nz, int best) {
  int16_t m[kColumnRun];
  int16_t top = 0;
  const int16_t* own = plane_at(k);
  for (int i = 0; i < n; ++i) {
    m[i] = own[i];
    top = m[i] > top ? m[i] : top;
  }
  for (int dz = 1; dz * dz < top; ++dz) {
    if (k - dz < 0 && k + dz >= nz) break;
    const int16_t dd = static_cast<int16_t>(dz * dz);
    auto lower = [&](const int16_t* o) {
      for (int i = 0; i < n; ++i) {
        const int16_t a = static_cast<int16_t>(o[i] + dd);
        m[i] = a < m[i] ? a : m[i];
      }
    };
    bool lowered = false;
    if (k - dz >= 0 && min_at(k - dz) + dd < top) {
      lower(plane_at(k - dz));
      lowered = true;
    }
    if (k + dz < nz && min_at(k + dz) + dd < top) {
      lower(plane_at(k + dz));
      lowered = true;
    }
    if (!lowered) continue;
    top = 0;
    for (int i = 0; i < n; ++i) top = m[i] > top ? m[i] : top;
    if (top <= best) return best;
  }
  return best > top ? best : top;
}

}  // namespace detail
}  // namespace quadplan
