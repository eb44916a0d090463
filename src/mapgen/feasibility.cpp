#include "quadplan/mapgen/feasibility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace quadplan {

std::string FeasibilityParams::validate() const {
  std::ostringstream os;
  if (!std::isfinite(robot_radius) || robot_radius < 0.0)
    os << "feasibility.robot_radius must be >= 0 (got " << robot_radius << ")";
  else if (!std::isfinite(inflation_margin) || inflation_margin < 0.0)
    os << "feasibility.inflation_margin must be >= 0 (got " << inflation_margin << ")";
  else if (!std::isfinite(goal_tolerance) || goal_tolerance < 0.0)
    os << "feasibility.goal_tolerance must be >= 0 (got " << goal_tolerance << ")";
  else if (max_attempts < 1)
    os << "feasibility.max_attempts must be >= 1 (got " << max_attempts << ")";
  return os.str();
}

bool gridReachable(const VoxelGrid& inflated, const Vec3& start, const Vec3& goal,
                   double goal_tolerance) {
  if (!start.allFinite() || !goal.allFinite() || !inflated.inBounds(start)) return false;
  const Vec3i s = inflated.toIndex(start);
  if (inflated.occupied(s)) return false;
  // State per voxel of a grid padded by one blocked layer (no bounds checks in the fill):
  // 0 free, 1 blocked or seen, 2 goal region (free voxels whose centre is within
  // goal_tolerance of goal, plus the goal's own voxel).
  const Vec3i& n = inflated.dims();
  const int px = n.x() + 2, py = n.y() + 2, pz = n.z() + 2;
  const int64_t sy = px, sz = static_cast<int64_t>(px) * py;
  std::vector<uint8_t> state(static_cast<size_t>(sz) * pz, 1);
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j) {
      const uint8_t* src = &inflated.data()[inflated.linear(Vec3i(0, j, k))];
      uint8_t* dst = &state[(k + 1) * sz + (j + 1) * sy + 1];
      for (int i = 0; i < n.x(); ++i) dst[i] = src[i] ? 1 : 0;
    }
  auto padded = [&](const Vec3i& c) { return (c.z() + 1) * sz + (c.y() + 1) * sy + c.x() + 1; };
  const Vec3i g = inflated.toIndex(goal);
  bool any_goal = false;
  {
    const double tol = std::max(0.0, goal_tolerance), tol2 = tol * tol;
    Vec3i lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo(a) = std::max(0, inflated.toIndex(goal - Vec3::Constant(tol))(a));
      hi(a) = std::min(n(a) - 1, inflated.toIndex(goal + Vec3::Constant(tol))(a));
    }
    for (int k = lo.z(); k <= hi.z(); ++k)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int i = lo.x(); i <= hi.x(); ++i) {
          const Vec3i c(i, j, k);
          if (inflated.occupied(c)) continue;
          if (c == g || (inflated.center(c) - goal).squaredNorm() <= tol2) {
            state[padded(c)] = 2;
            any_goal = true;
          }
        }
  }
  if (!any_goal) return false;
  const int64_t s_idx = padded(s);
  if (state[s_idx] == 2) return true;
  state[s_idx] = 1;
  std::vector<int64_t> queue;  // FIFO by head index; each voxel enters at most once
  queue.reserve(1 << 16);
  queue.push_back(s_idx);
  const int64_t steps[6] = {1, -1, sy, -sy, sz, -sz};
  for (size_t head = 0; head < queue.size(); ++head) {
    const int64_t idx = queue[head];
    for (int64_t d : steps) {
      const int64_t nb = idx + d;
      const uint8_t st = state[nb];
      if (st == 2) return true;
      if (st != 0) continue;
      state[nb] = 1;
      queue.push_back(nb);
    }
  }
  return false;
}



FeasibilityPredicate makeGridReachability(double goal_tolerance) {
  return [goal_tolerance](const VoxelGrid& inflated, const Vec3& start, const Vec3& goal) {
    return gridReachable(inflated, start, goal, goal_tolerance);
  };
}

}  // namespace quadplan
