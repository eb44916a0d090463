// Maze maps (paper §III-A): a randomized Kruskal spanning tree over a cells_x x cells_y grid of
// square-ish cells covering the box, then every interior wall left standing is deleted
// independently with probability p. Border walls always stay. Walls are filled volumes of
// lattice points (voxel centres at point_spacing); there is no floor or ceiling.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "quadplan/core/result.h"
#include "quadplan/core/rng.h"
#include "quadplan/mapgen/generated_map.h"

namespace quadplan {

struct MazeParams {
  int cells_x = 10;  // [-] cells along x (cell size = box x-size / cells_x, 2 m by default)
  int cells_y = 5;   // [-] cells along y
  double p = 0.1;    // [-] probability that a wall left by the spanning tree is deleted
  // [m] wall thickness: interior walls are centred on the cell boundary, border walls lie
  // inside the box along its sides. 0.2 m = two 0.1 m voxels: solid on the 0.1 m grid.
  // Must be >= point_spacing so every wall has at least one layer of points.
  double wall_thickness = 0.2;
  double wall_height = 0.0;  // [m] wall height above the box floor; 0 = full box height
  Vec3 start = Vec3(-9.0, -4.0, 1.0);  // [m] fixed start (centre of the first cell)
  Vec3 goal = Vec3(9.0, 4.0, 1.0);     // [m] fixed goal (centre of the last cell)

  template <class V>
  void visit(V& v) {
    v("cells_x", cells_x, "-", "maze cells along x");
    v("cells_y", cells_y, "-", "maze cells along y");
    v("p", p, "-", "deletion probability of each interior wall kept by the spanning tree");
    v("wall_thickness", wall_thickness, "m", "wall thickness centred on cell boundaries");
    v("wall_height", wall_height, "m", "wall height above the box floor (0 = full height)");
    v("start", start, "m", "fixed start position");
    v("goal", goal, "m", "fixed goal position");
  }
  std::string validate() const;
};

// Which walls stand. Interior walls are of two kinds:
//   x-walls separate cell (i, j) from (i + 1, j)  (a plane x = const), (cells_x-1)*cells_y;
//   y-walls separate cell (i, j) from (i, j + 1)  (a plane y = const), cells_x*(cells_y-1).
// Border walls are not listed: they always stand.
struct MazeLayout {
  int cells_x = 0, cells_y = 0;
  std::vector<uint8_t> wall_x;  // index j * (cells_x - 1) + i; 1 = wall stands
  std::vector<uint8_t> wall_y;  // index j * cells_x + i;       1 = wall stands
  int tree_passages = 0;        // walls opened by the spanning tree (cells - 1)
  int deleted_randomly = 0;     // walls removed afterwards with probability p

  bool wallX(int i, int j) const { return wall_x[j * (cells_x - 1) + i] != 0; }
  bool wallY(int i, int j) const { return wall_y[j * cells_x + i] != 0; }
  int numCells() const { return cells_x * cells_y; }
  int numInteriorWallSlots() const {
    return (cells_x - 1) * cells_y + cells_x * (cells_y - 1);
  }
  int numInteriorWalls() const;  // walls standing
  int numOpenPassages() const { return numInteriorWallSlots() - numInteriorWalls(); }
  // Number of cells reachable from cell (0, 0) through open passages.
  int reachableCells() const;
};

// The wall graph only: Kruskal over the interior walls in random order, then deletion with
// probability p. Consumes the Rng in a fixed order (shuffle, then one draw per standing wall in
// index order), so for one seed the walls kept at a larger p are a subset of those at a smaller
// p.
Result<MazeLayout> buildMazeLayout(const MazeParams& params, Rng& rng);

// Axis-aligned wall boxes (border + standing interior walls) of a layout over `box`.
std::vector<Box> mazeWallBoxes(const MazeLayout& layout, const MazeParams& params,
                               const GridSpec& box);

// Full maze map: layout + walls rasterised at `spacing` (voxel-centre lattice from the box
// origin) + fixed start/goal. info: cells, interior_walls, interior_walls_kept,
// tree_passages, deleted_randomly, cell_size_x/y.
Result<GeneratedMap> generateMaze(const MazeParams& params, const GridSpec& box, double spacing,
                                  Rng& rng);

}  // namespace quadplan
