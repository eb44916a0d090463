#include "quadplan/map/path_utils.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace quadplan {

bool segmentCollidesConservative(const VoxelGrid& map, const Vec3& a, const Vec3& b,
                                 double tie_eps) {
  if (!map.inBounds(a) || !map.inBounds(b)) return true;
  const double res = map.resolution();
  const Vec3& origin = map.origin();
  Vec3i cur = map.toIndex(a);
  const Vec3i last = map.toIndex(b);
  if (map.occupied(cur)) return true;
  const Vec3 dir = b - a;
  Vec3i step;
  Vec3 t_max, t_delta;
  for (int ax = 0; ax < 3; ++ax) {
    if (dir(ax) > 0) {
      step(ax) = 1;
      t_max(ax) = (origin(ax) + (cur(ax) + 1) * res - a(ax)) / dir(ax);
      t_delta(ax) = res / dir(ax);
    } else if (dir(ax) < 0) {
      step(ax) = -1;
      t_max(ax) = (origin(ax) + cur(ax) * res - a(ax)) / dir(ax);
      t_delta(ax) = -res / dir(ax);
    } else {
      step(ax) = 0;
      t_max(ax) = std::numeric_limits<double>::infinity();
      t_delta(ax) = std::numeric_limits<double>::infinity();
    }
  }
  // Checks cur + (the axes in `axes_mask` stepped); out-of-box voxels collide.
  auto blocked = [&](int axes_mask) {
    Vec3i c = cur;
    for (int ax = 0; ax < 3; ++ax)
      if (axes_mask & (1 << ax)) c(ax) += step(ax);
    return !map.inBounds(c) || map.occupied(c);
  };
  const int max_steps = (last - cur).cwiseAbs().sum() + 3;
  for (int n = 0; n < max_steps && cur != last; ++n) {
    const double t = std::min(t_max(0), std::min(t_max(1), t_max(2)));
    if (t > 1.0 + tie_eps) break;
    int tied = 0;
    for (int ax = 0; ax < 3; ++ax)
      if (t_max(ax) <= t + tie_eps) tied |= 1 << ax;
    // All voxels around the edge/corner: every non-empty subset of the tied axes.
    for (int sub = tied; sub > 0; sub = (sub - 1) & tied)
      if (blocked(sub)) return true;
    for (int ax = 0; ax < 3; ++ax)
      if (tied & (1 << ax)) {
        cur(ax) += step(ax);
        t_max(ax) += t_delta(ax);
      }
  }
  return !map.inBounds(last) || map.occupied(last);
}

Path removeCollinear(const Path& path, double tol) {
  Path out;
  const size_t n = path.positions.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3& p = path.positions[i];
    if (!out.positions.empty() && (p - out.positions.back()).norm() <= tol) {
      // The end points are kept exactly: a duplicate of the last point replaces its twin.
      if (i + 1 == n && out.positions.size() > 1) out.positions.back() = p;
      if (i + 1 == n && out.positions.size() == 1) out.positions.push_back(p);
      continue;
    }
    while (out.positions.size() >= 2) {
      const Vec3& a = out.positions[out.positions.size() - 2];
      const Vec3& m = out.positions.back();
      const Vec3 ab = p - a;
      const double len = ab.norm();
      if (!(len > 0.0)) break;
      const double dist = (m - a).cross(ab).norm() / len;  // distance of m from line a-p
      const double along = (m - a).dot(ab);
      if (dist <= tol && along >= 0.0 && along <= len * len) {
        out.positions.pop_back();  // m lies on segment a-p
      } else {
        break;
      }
    }
    out.positions.push_back(p);
  }
  return out;
}

Path shortcutPath(const Path& path, const VoxelGrid& map, int64_t* checks) {
  Path out;
  const auto& pts = path.positions;
  const size_t n = pts.size();
  if (n <= 2) {
    out.positions = pts;
    return out;
  }
  int64_t count = 0;
  size_t i = 0;
  out.positions.push_back(pts[0]);
  while (i + 1 < n) {
    size_t j = n - 1;
    // Consecutive input points are assumed connected; never skip a visible farther point.
    while (j > i + 1) {
      ++count;
      if (!segmentCollidesConservative(map, pts[i], pts[j])) break;
      --j;
    }
    out.positions.push_back(pts[j]);
    i = j;
  }
  if (checks) *checks += count;
  return out;
}

int64_t firstCollidingSegmentDense(const Path& path, const VoxelGrid& map, double step) {
  const auto& pts = path.positions;
  if (pts.size() == 1) return map.pointCollides(pts[0]) ? 0 : -1;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec3 d = pts[i + 1] - pts[i];
    const int samples = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
    for (int k = 0; k <= samples; ++k) {
      const Vec3 p = pts[i] + d * (static_cast<double>(k) / samples);
      if (map.pointCollides(p)) return static_cast<int64_t>(i);
    }
  }
  return -1;
}

}  // namespace quadplan
