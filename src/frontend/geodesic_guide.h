// Coarse geodesic distance to the goal for the kinodynamic front-ends ("mpl", "dispersion",
// "sst"): Dijkstra from the goal over a coarse grid (cells of `factor` voxels per axis,
// 26-connected, Euclidean steps) where a cell is free if ANY of its voxels is free on the
// planning map. Optimistic on purpose: a free passage of the fine map never closes in the
// coarse one, so "unreachable" (infinite distance) is exact and the distance is a near lower
// bound of the free path length (the 26-connected metric overestimates straight lines by at
// most ~8 %, which lowerBound() divides out, and positions are snapped to cell centres, which
// it subtracts). A Euclidean heuristic sends a search into every dead end of a maze; this
// one follows the corridors. Hand-written: a few dozen lines of Dijkstra on a grid that no
// packaged library offers in this form (the map's own distance field measures clearance, not
// distance to the goal).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "quadplan/core/stop_condition.h"
#include "quadplan/core/types.h"
#include "quadplan/map/path_utils.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan::detail {

class GeodesicGuide {
 public:
  // False if stopped; `factor` >= 1 voxels per coarse cell.
  bool build(const VoxelGrid& map, const Vec3& goal, int factor, const StopCondition& stop);
  bool built() const { return !dist_.empty(); }
  // Near lower bound [m] of the free path length from p to the goal (0 at the goal cell),
  // +inf where the goal cannot be reached (or p is outside the map).
  double lowerBound(const Vec3& p) const;
  // Coarse cell centres from p's cell down the distance gradient to the goal cell (empty if
  // unreachable); used to steer sampling along the corridors.
  std::vector<Vec3> pathFrom(const Vec3& p) const;
  double cellSize() const { return cell_; }

 private:
  int64_t cellOf(const Vec3& p) const;
  Vec3 centre(int64_t c) const;
  Vec3 origin_ = Vec3::Zero();
  Vec3i dims_ = Vec3i::Zero();
  double cell_ = 0.0;
  std::vector<float> dist_;
};

// Exact counterpart on the planning map itself: breadth-first search over the free voxels
// (6-connected, so a step between voxel centres crosses a shared face and every exact segment
// check accepts it) from the goal region (free voxels whose centre is within the goal
// tolerance, plus the goal's voxel). hops() is the number of face steps to the goal region:
// "unreachable" is exact, and the route follows the real passages, however narrow (a gap the
// coarse guide's optimistic cells open can be closed here). One pass over the map (~1 M voxels:
// a few ms), no distances beyond hop counts. Hand-written for the same reason as above.
class VoxelRoute {
 public:
  // False if stopped, or after max_seconds on stop's clock (the search is one pass over the
  // map: ~15 ms at 10^6 voxels, ~10x that at 5 cm voxels, where it would take a planner's whole
  // budget), or if the goal region is empty (then every hop count is unreachable).
  bool build(const VoxelGrid& map, const Vec3& goal, double tolerance, const StopCondition& stop,
             double max_seconds = std::numeric_limits<double>::infinity());
  bool built() const { return !hops_.empty(); }
  // Face steps from p's voxel to the goal region; -1 if unreachable or p outside the map.
  int32_t hops(const Vec3& p) const;
  // Linear voxel indices from p's voxel down the hop count to the goal region (empty if
  // unreachable): a 6-connected chain of free voxels; at most max_len voxels (p's first).
  std::vector<int64_t> routeFrom(const Vec3& p, size_t max_len = SIZE_MAX) const;
  // The route voxels ahead of p, at most `hops` steps down the route, farthest first: visit(q)
  // for the centre q of each one that a straight segment from p reaches on the map (free under
  // segmentCollidesConservative) until visit returns true. Returns the number of segment tests;
  // *next (if given) is the route's next voxel after p's, -1 if none. The shortcut every
  // route-following planner takes (sst steering, mpl route stage, dispersion route nodes).
  template <class Visit>
  int64_t visitVisibleAhead(const Vec3& p, size_t hops, Visit&& visit,
                            int64_t* next = nullptr) const {
    const std::vector<int64_t> ahead = routeFrom(p, hops + 1);
    if (next) *next = ahead.size() > 1 ? ahead[1] : -1;
    int64_t tests = 0;
    for (size_t k = ahead.size(); k-- > 1;) {
      const Vec3 q = map_->center(map_->unlinear(ahead[k]));
      ++tests;
      if (!segmentCollidesConservative(*map_, p, q) && visit(q)) break;
    }
    return tests;
  }

 private:
  static constexpr int32_t kBlocked = -2, kUnseen = -1;
  int64_t padded(const Vec3i& c) const;  // voxel -> index in the padded hops_
  const VoxelGrid* map_ = nullptr;
  Vec3 goal_ = Vec3::Zero();
  int64_t sy_ = 0, sz_ = 0;    // strides of the padded grid
  std::vector<int32_t> hops_;  // padded; kBlocked / kUnseen (unreachable) or the hop count
};

// Lower bound [m] of the length of a free path from p to the goal ball implied by the route's
// hop count (a path of length L crosses at most sqrt 3 L / res + 3 voxel faces, plus a voxel of
// slack at the ball's edge); +inf where the route marks p unreachable.
double routeLowerBound(const VoxelRoute& route, const Vec3& p, const VoxelGrid& map);

}  // namespace quadplan::detail
