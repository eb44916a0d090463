#include "quadplan/backend/gcopter/synthetic_corridors.h"

#include <algorithm>
#include <cmath>

namespace quadplan {
namespace gcopter {

namespace {
BackEndInput atRest(const Vec3& start, const Vec3& goal) {
  BackEndInput in;
  in.start.pos = start;
  in.goal.pos = goal;
  return in;
}
}  // namespace

BackEndInput makeBoxCorridor(const std::vector<Box>& boxes, const Vec3& start, const Vec3& goal) {
  BackEndInput in = atRest(start, goal);
  for (const Box& b : boxes) in.corridor.polytopes.push_back(Polytope::fromBox(b));
  in.reference.positions = {start, goal};
  return in;
}

BackEndInput makeMazeCorridor(Rng& rng, const MazeCorridorSpec& s) {
  auto centre = [&](int cx, int cy) {
    return Vec3(s.origin.x() + (cx + 0.5) * s.cell, s.origin.y() + (cy + 0.5) * s.cell, s.flight_z);
  };
  int cx = 0, cy = 0;
  std::vector<Box> boxes;
  std::vector<Vec3> turns{centre(cx, cy)};
  const double hw = 0.5 * s.width;
  for (int r = 0; r < s.polytopes; ++r) {
    const bool along_x = (r % 2) == 0;
    const int pos = along_x ? cx : cy;
    const int extent = along_x ? s.cells_x : s.cells_y;
    const int room_plus = extent - 1 - pos, room_minus = pos;
    int sign;
    if (room_plus == 0) {
      sign = -1;
    } else if (room_minus == 0) {
      sign = 1;
    } else {
      sign = rng.bernoulli(along_x ? 0.75 : 0.5) ? 1 : -1;
    }
    const int room = sign > 0 ? room_plus : room_minus;
    const int len = static_cast<int>(std::min<int64_t>(room, rng.integer(1, s.max_run)));
    const Vec3 a = centre(cx, cy);
    (along_x ? cx : cy) += sign * len;
    const Vec3 b = centre(cx, cy);
    Box box;
    box.lo = a.cwiseMin(b) - Vec3(hw, hw, 0.0);
    box.hi = a.cwiseMax(b) + Vec3(hw, hw, 0.0);
    box.lo.z() = s.z_lo;
    box.hi.z() = s.z_hi;
    boxes.push_back(box);
    turns.push_back(b);
  }
  BackEndInput in = makeBoxCorridor(boxes, turns.front(), turns.back());
  in.reference.positions = turns;
  return in;
}

BackEndInput makeObstacleCorridor(Rng& rng, const ObstacleCorridorSpec& s) {
  const Box inner{s.bounds.lo + Vec3::Constant(0.3), s.bounds.hi - Vec3::Constant(0.3)};
  std::vector<Vec3> pts;
  pts.emplace_back(inner.lo.x(), rng.uniform(inner.lo.y(), inner.hi.y()),
                   rng.uniform(inner.lo.z(), inner.hi.z()));
  for (int i = 0; i < s.polytopes; ++i) {
    // Heading mostly towards +x; re-drawn (any heading) when the map bound would shorten the
    // segment to less than segment_min, so no segment degenerates.
    Vec3 next = pts.back();
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double spread = attempt < 10 ? M_PI / 3.0 : M_PI;
      const double heading = rng.uniform(-spread, spread);
      const double pitch = rng.uniform(-M_PI / 9.0, M_PI / 9.0);
      const double len = rng.uniform(s.segment_min, s.segment_max);
      const Vec3 dir(std::cos(pitch) * std::cos(heading), std::cos(pitch) * std::sin(heading),
                     std::sin(pitch));
      next = (pts.back() + len * dir).cwiseMax(inner.lo).cwiseMin(inner.hi);
      if ((next - pts.back()).norm() >= s.segment_min) break;
    }
    pts.push_back(next);
  }
  BackEndInput in = atRest(pts.front(), pts.back());
  for (int i = 0; i < s.polytopes; ++i) {
    const Vec3 a = pts[i], b = pts[i + 1];
    Polytope p = Polytope::fromBox(s.bounds);
    for (int f = 0; f < s.faces; ++f) {
      Vec3 n(rng.normal(), rng.normal(), rng.normal());
      if (n.norm() < 1e-6) n = Vec3::UnitX();
      n.normalize();
      p.addHalfspace(n,
                     std::max(n.dot(a), n.dot(b)) + rng.uniform(s.clearance_min, s.clearance_max));
    }
    const Vec3 d = (b - a).norm() > 1e-9 ? Vec3((b - a).normalized()) : Vec3::UnitX();
    p.addHalfspace(d, d.dot(b) + s.cap);
    p.addHalfspace(-d, -d.dot(a) + s.cap);
    in.corridor.polytopes.push_back(p);
  }
  in.reference.positions = pts;
  return in;
}

}  // namespace gcopter
}  // namespace quadplan
