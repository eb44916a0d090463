// Safe flight corridor by ellipsoid-based convex decomposition ("ellipsoid"), after Liu et al.,
// "Planning Dynamically Feasible Trajectories for Quadrotors Using Safe Flight Corridors in 3-D
// Complex Environments", RA-L 2017 (the paper's [10]).
//
// For a seed segment [a, b] of the path:
//  1. Local box: the segment's bounding box grown by local_xy_half (x, y), local_z_down and
//     local_z_up, clipped to the map box. Obstacles: centres of the *surface* voxels of the
//     inflated map (occupied, with a free 6-neighbour in the map) whose voxel meets the box.
//  2. Ellipsoid: start from the ball with diameter [a, b]; shrink the second axis (rotated
//     towards it) until the closest obstacle inside lies on the boundary, then the third axis
//     (or the second again, whichever keeps the larger cross-section) for every obstacle
//     still inside. A point seed uses the largest obstacle-free ball.
//  3. Polytope: take obstacles in increasing ellipsoid distance (first in z, y, x order on
//     ties); each one not yet cut off
//     adds the plane tangent to the ellipsoid scaled through it (moved 1e-6 m inwards so the
//     centre is strictly outside). With voxel_margin the plane is moved inwards by the voxel's
//     half-size support (h |n|_1) so the whole voxel stays out, but never past the seed
//     segment. Planes that cut nothing inside the box are dropped, the six box faces added.
//     voxel_margin is off by default: line-of-sight paths graze voxel corners, the clamped
//     planes then pass through path vertices and consecutive overlaps become very thin
//     (measured: inscribed radius down to 4e-5 m on obstacle maps, vs >= 4 cm with centres).
//     Without it a polytope may contain up to half a boundary voxel of the *inflated* map,
//     i.e. it keeps >= inflation - sqrt(3)/2 resolution from real obstacle centres.
//     Interior voxels (all six neighbours occupied) are always kept out whole (planes moved
//     by the half-cube support, up to the seed clamp): they hold every voxel the check's
//     collision grid marks when inflation >= (1 + sqrt(3)) resolution, so a trajectory in
//     the corridor is in voxels the check calls free (test CorridorCollisionGrid.*).
//
// Along the path: greedy seeding (a polytope is grown for the first segment not contained in
// the previous polytope, so each polytope covers a maximal run of the path), then pruning:
// polytope k is removed when its neighbours overlap (Chebyshev radius >= min_overlap_radius)
// and together cover its part of the path. With prune, a segment shorter than the next one
// (a corner piece) that leaves the previous polytope first tries the look-ahead: the next
// segment's polytope is grown, and if it and the previous one pass that same test for the
// corner piece, the corner piece's own polytope is never grown. Guarantees (tested): every path point/segment lies
// in its polytope, consecutive polytopes share an interior ball of radius
// >= min_overlap_radius (else the result is kInfeasible), no polytope contains an occupied
// voxel centre of the inflated map (with voxel_margin no occupied voxel at all meets one's
// interior, up to the seed clamp).
// Seeds are the segments of a simplified polyline: collinear points are dropped first (geometry
// and arclength unchanged), then, with seed_tolerance > 0, every point that lies within
// seed_tolerance of a chord free on the inflated map (greedy, farthest chord from each kept
// point). Kinodynamic front-ends (MPL, SST) return hundreds of closely spaced samples along
// curves; each short seed grew a polytope that the curve soon left (measured on mazes: 225 / 604
// seeds, 18 / 24 polytopes after MPL / SST against 14 / 9 after JPS). The guarantees above hold for
// the seed polyline; the path itself stays within seed_tolerance of it. Time windows come from
// the timed reference: the time where the path passes from one polytope to the next (a point on
// a chord maps to the path by its arclength fraction between the chord's end points).
//
// The local box is classified lazily: the ellipsoid's ball, then obstacles within twice the
// ellipsoid, then only what those planes still admit (same planes as one pass over the box);
// boxes above 2e5 voxels take one pass. The seeds of one path share the classified map rows.
// Rows the planes provably reject are not visited: along a z slice a row's excess over the
// planes is convex in y, so the rows before and after a slice's admitted ones are skipped once
// one misses by more than 1 mm (the same rows are then admitted as by visiting all).
// Stats: "time" [s], "polytopes", "polytopes_unpruned" (before pruning, look-ahead skips
// counted), "seeds" (seed polyline points), "seed_time" [s] (simplifying them), "seeds_grown"
// (polytopes computed), "faces" (total), "obstacles" (surface voxel
// centres the plane step examined, summed over seeds), "min_overlap_radius" [m].
#pragma once

#include <string>

#include "quadplan/core/params.h"
#include "quadplan/corridor/corridor_generator.h"

namespace quadplan {

struct EllipsoidDecompositionParams {
  double local_xy_half = 2.0;        // [m] local box half-size in x and y around each seed segment
  double local_z_up = 1.0;           // [m] local box extent above the seed segment
  double local_z_down = 1.0;         // [m] local box extent below the seed segment
  double map_margin = 0.025;         // [m] keep polytopes this far inside the map box
  bool voxel_margin = false;         // keep whole obstacle voxels out, not only their centres
  bool prune = true;                 // remove polytopes whose neighbours already cover the path
  double min_overlap_radius = 0.01;  // [m] required inscribed ball of consecutive overlaps
  // [m] seeds: a path point is dropped when it lies within this distance of the seed segment
  // that replaces it and that segment is free on the inflated map (0: collinear points only)
  double seed_tolerance = 0.1;

  template <class V>
  void visit(V& v) {
    v("local_xy_half", local_xy_half, "m", "local box half-size in x and y",
      ParamRange::between(0, 100).exclusiveMin());
    v("local_z_up", local_z_up, "m", "local box extent above the seed segment",
      ParamRange::between(0, 100).exclusiveMin());
    v("local_z_down", local_z_down, "m", "local box extent below the seed segment",
      ParamRange::between(0, 100).exclusiveMin());
    v("map_margin", map_margin, "m", "keep polytopes this far inside the map box",
      ParamRange::between(0, 10));
    v("voxel_margin", voxel_margin, "",
      "shift planes by the voxel half-size support so whole voxels stay outside");
    v("prune", prune, "", "remove redundant polytopes");
    v("min_overlap_radius", min_overlap_radius, "m",
      "minimum inscribed-ball radius of consecutive polytope overlaps",
      ParamRange::between(0, 10));
    v("seed_tolerance", seed_tolerance, "m",
      "drop path points within this distance of a collision-free seed segment replacing them "
      "(0: only collinear points)",
      ParamRange::between(0, 1));
  }
  std::string validate() const;
};

class EllipsoidDecomposition : public CorridorGenerator {
 public:
  std::string name() const override { return "ellipsoid"; }
  std::string configure(const std::string& yaml) override;
  std::string paramsYaml() const override;
  std::vector<ParamInfo> paramInfo() const override;
  Result<Corridor> generate(const Path& path, const VoxelGrid& map,
                            const StopCondition& stop) override;

  // One polytope around the seed segment [a, b] (a == b allowed), exposed for tests.
  // *obstacles: the surface voxel centres the plane step examined. in_shells = false gathers
  // the whole local box in one pass and visits every row (the reference the shell-by-shell
  // gathering and the skipping of rows the planes reject must equal).
  Polytope decomposeSegment(const Vec3& a, const Vec3& b, const VoxelGrid& map,
                            int* obstacles = nullptr, bool in_shells = true) const;

  const EllipsoidDecompositionParams& params() const { return params_; }
  void setParams(const EllipsoidDecompositionParams& p) { params_ = p; }
  // The look-ahead of generate() (on by default; off: every greedy seed is grown, then
  // pruned), switchable for the tests that compare the two.
  void setLookAhead(bool on) { look_ahead_ = on; }

 private:
  EllipsoidDecompositionParams params_;
  bool look_ahead_ = true;
};

}  // namespace quadplan
