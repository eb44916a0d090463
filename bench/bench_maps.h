// Small deterministic map builders for the front-end / corridor benchmarks and tests (the
// product's generators live in mapgen/; these only need to be maze-like and obstacle-like).
#pragma once

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "quadplan/core/rng.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan::benchmaps {

struct MazeSpec {
  GridSpec grid;                // paper box: origin (-10,-5,0), 20 x 10 x 5 m, 0.1 m voxels
  double cell = 2.0;            // [m] maze cell size
  double wall_thickness = 0.1;  // [m]
  double delete_p = 0.1;        // probability of deleting each wall left by Kruskal
  bool border = true;           // walls around the box
};

// Kruskal maze: a random spanning tree over the cells (walls removed between merged cells),
// then every remaining wall deleted with probability delete_p. Walls span the full height.
inline VoxelGrid buildMaze(const MazeSpec& m, uint64_t seed) {
  VoxelGrid g = VoxelGrid::create(m.grid).value;
  Rng rng(seed);
  const int nx = static_cast<int>(std::round(m.grid.size.x() / m.cell));
  const int ny = static_cast<int>(std::round(m.grid.size.y() / m.cell));
  struct Wall {
    int cx, cy;
    bool vertical;  // between (cx,cy) and (cx+1,cy) if vertical, else (cx,cy+1)
  };
  std::vector<Wall> walls;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      if (i + 1 < nx) walls.push_back({i, j, true});
      if (j + 1 < ny) walls.push_back({i, j, false});
    }
  for (size_t i = walls.size(); i > 1; --i)
    std::swap(walls[i - 1], walls[rng.integer(0, static_cast<int64_t>(i) - 1)]);
  std::vector<int> parent(nx * ny);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  std::vector<Wall> kept;
  for (const Wall& w : walls) {
    const int a = find(w.cx * ny + w.cy);
    const int b = w.vertical ? find((w.cx + 1) * ny + w.cy) : find(w.cx * ny + w.cy + 1);
    if (a != b) {
      parent[a] = b;
    } else if (!rng.bernoulli(m.delete_p)) {
      kept.push_back(w);
    }
  }
  const Vec3 o = m.grid.origin;
  const double h = m.wall_thickness / 2;
  std::vector<Vec3> pts;
  const double res = m.grid.resolution;
  auto slab = [&](double x0, double x1, double y0, double y1) {
    for (double x = x0 + res / 2; x < x1; x += res)
      for (double y = y0 + res / 2; y < y1; y += res)
        for (double z = o.z() + res / 2; z < o.z() + m.grid.size.z(); z += res)
          pts.emplace_back(x, y, z);
  };
  for (const Wall& w : kept) {
    if (w.vertical) {
      const double x = o.x() + (w.cx + 1) * m.cell;
      slab(x - h, x + h, o.y() + w.cy * m.cell - h, o.y() + (w.cy + 1) * m.cell + h);
    } else {
      const double y = o.y() + (w.cy + 1) * m.cell;
      slab(o.x() + w.cx * m.cell - h, o.x() + (w.cx + 1) * m.cell + h, y - h, y + h);
    }
  }
  if (m.border) {
    const Vec3 hi = o + m.grid.size;
    slab(o.x(), hi.x(), o.y(), o.y() + h);
    slab(o.x(), hi.x(), hi.y() - h, hi.y());
    slab(o.x(), o.x() + h, o.y(), hi.y());
    slab(hi.x() - h, hi.x(), o.y(), hi.y());
  }
  g.insertPoints(pts);
  return g;
}

// Random vertical cylinders and axis-aligned boxes until about `occupancy` of the voxels are
// occupied (before inflation).
inline VoxelGrid buildObstacles(const GridSpec& spec, double occupancy, uint64_t seed) {
  VoxelGrid g = VoxelGrid::create(spec).value;
  Rng rng(seed);
  const Vec3 lo = spec.origin, hi = spec.origin + spec.size;
  const int64_t target = static_cast<int64_t>(occupancy * static_cast<double>(g.numVoxels()));
  for (int shape = 0; g.countOccupied() < target && shape < 10000; ++shape) {
    const Vec3 c(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()),
                 rng.uniform(lo.z(), hi.z()));
    std::vector<Vec3> pts;
    const double res = spec.resolution;
    if (rng.bernoulli(0.5)) {
      const double r = rng.uniform(0.2, 0.6);
      for (double x = c.x() - r; x <= c.x() + r; x += res)
        for (double y = c.y() - r; y <= c.y() + r; y += res)
          if (std::hypot(x - c.x(), y - c.y()) <= r)
            for (double z = lo.z() + res / 2; z < hi.z(); z += res) pts.emplace_back(x, y, z);
    } else {
      const Vec3 half(rng.uniform(0.2, 1.0), rng.uniform(0.2, 1.0), rng.uniform(0.2, 1.0));
      for (double x = c.x() - half.x(); x <= c.x() + half.x(); x += res)
        for (double y = c.y() - half.y(); y <= c.y() + half.y(); y += res)
          for (double z = c.z() - half.z(); z <= c.z() + half.z(); z += res)
            pts.emplace_back(x, y, z);
    }
    g.insertPoints(pts);
  }
  return g;
}

}  // namespace quadplan::benchmaps
