// Helpers of the kinodynamic front-end tests (test_mpl.cpp, test_dispersion.cpp): maps and an
// independent check of a returned timed path that uses neither primitives.h nor the planners.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "quadplan/core/limits.h"
#include "quadplan/frontend/frontend.h"
#include "quadplan/map/path_utils.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {
namespace kino_test {

inline std::shared_ptr<VoxelGrid> emptyMap(const Vec3& size, double res = 0.1) {
  GridSpec s;
  s.origin = Vec3::Zero();
  s.size = size;
  s.resolution = res;
  return std::make_shared<VoxelGrid>(VoxelGrid::create(s).value);
}

// 8 x 4 x 3 m with a wall across x = 4 m (gap y in [1.5, 2.5], full height) and a pillar.
inline std::shared_ptr<VoxelGrid> wallMap() {
  auto m = emptyMap(Vec3(8, 4, 3));
  for (int j = 0; j < m->dims().y(); ++j)
    for (int k = 0; k < m->dims().z(); ++k) {
      const double y = m->center(Vec3i(0, j, 0)).y();
      if (y < 1.5 || y > 2.5)
        for (int i = 39; i < 41; ++i) m->setOccupied(Vec3i(i, j, k));
    }
  for (int i = 18; i < 24; ++i)
    for (int j = 14; j < 26; ++j)
      for (int k = 0; k < m->dims().z(); ++k) m->setOccupied(Vec3i(i, j, k));
  return m;
}

// Independent dynamic feasibility and collision check of a timed path from samples only:
//  * sizes agree, times start at 0 and increase;
//  * recorded speed and acceleration within the limits;
//  * consistency of consecutive samples with a trajectory whose acceleration stays within
//    a_max: |dv| <= a_max dt and |dp - v_k dt| <= a_max dt^2 / 2 (a tolerance of 1e-6);
//  * the polyline collision-free on the inflated map sampled every resolution / 10.
inline void expectFeasible(const Problem& p, const Path& path) {
  ASSERT_TRUE(path.timed());
  ASSERT_EQ(path.velocities.size(), path.size());
  ASSERT_EQ(path.accelerations.size(), path.size());
  EXPECT_EQ(path.times.front(), 0.0);
  EXPECT_EQ(path.positions.front(), p.start.pos);
  EXPECT_LE((path.positions.back() - p.goal.pos).norm(), p.goal_tolerance + 1e-9);
  EXPECT_LE(path.velocities.back().norm(), 1e-6) << "ends at rest";
  const double vm = p.limits.v_max, am = p.limits.a_max;
  for (size_t k = 0; k < path.size(); ++k) {
    EXPECT_LE(path.velocities[k].norm(), vm + 1e-6) << k;
    EXPECT_LE(path.accelerations[k].norm(), am + 1e-6) << k;
    if (k == 0) continue;
    const double dt = path.times[k] - path.times[k - 1];
    ASSERT_GT(dt, 0.0) << k;
    EXPECT_LE((path.velocities[k] - path.velocities[k - 1]).norm(), am * dt + 1e-6) << k;
    EXPECT_LE((path.positions[k] - path.positions[k - 1] - path.velocities[k - 1] * dt).norm(),
              0.5 * am * dt * dt + 1e-6)
        << k;
  }
  EXPECT_EQ(firstCollidingSegmentDense(path, *p.map, p.map->resolution() / 10), -1);
}

// One plan of a fresh `name` front-end configured by `yaml` (which must be accepted).
inline Result<Path> planWith(const std::string& name, const Problem& p, const std::string& yaml,
                             const StopCondition& stop = StopCondition()) {
  auto fe = frontEndRegistry().create(name);
  EXPECT_EQ(fe->configure(yaml), "") << name;
  return fe->plan(p, stop);
}

}  // namespace kino_test
}  // namespace quadplan
