#include "quadplan/mapgen/maze.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "quadplan/mapgen/raster.h"

namespace quadplan {

std::string MazeParams::validate() const {
  std::ostringstream os;
  if (cells_x < 1 || cells_y < 1) {
    os << "maze cells must be >= 1 (got " << cells_x << " x " << cells_y << ")";
  } else if (!(p >= 0.0 && p <= 1.0)) {
    os << "maze wall deletion probability p must be in [0, 1] (got " << p << ")";
  } else if (!std::isfinite(wall_thickness) || wall_thickness <= 0.0) {
    os << "maze wall_thickness must be positive (got " << wall_thickness << ")";
  } else if (!std::isfinite(wall_height) || wall_height < 0.0) {
    os << "maze wall_height must be >= 0 (0 = full height; got " << wall_height << ")";
  } else if (!start.allFinite() || !goal.allFinite()) {
    os << "maze start/goal must be finite";
  }
  return os.str();
}

int MazeLayout::numInteriorWalls() const {
  return static_cast<int>(std::count(wall_x.begin(), wall_x.end(), 1) +
                          std::count(wall_y.begin(), wall_y.end(), 1));
}

int MazeLayout::reachableCells() const {
  if (numCells() == 0) return 0;
  std::vector<uint8_t> seen(numCells(), 0);
  std::vector<int> stack = {0};
  seen[0] = 1;
  int count = 0;
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    ++count;
    const int i = c % cells_x, j = c / cells_x;
    auto visit = [&](int ni, int nj) {
      const int n = nj * cells_x + ni;
      if (!seen[n]) {
        seen[n] = 1;
        stack.push_back(n);
      }
    };
    if (i + 1 < cells_x && !wallX(i, j)) visit(i + 1, j);
    if (i > 0 && !wallX(i - 1, j)) visit(i - 1, j);
    if (j + 1 < cells_y && !wallY(i, j)) visit(i, j + 1);
    if (j > 0 && !wallY(i, j - 1)) visit(i, j - 1);
  }
  return count;
}

namespace {
// Disjoint sets with path halving and union by size.
class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  // false if already joined.
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    return true;
  }

 private:
  std::vector<int> parent_, size_;
};

struct WallSlot {
  bool is_x;   // x-wall (between (i,j) and (i+1,j)) or y-wall
  int index;   // into wall_x / wall_y
  int a, b;    // the two cells
};
}  // namespace

Result<MazeLayout> buildMazeLayout(const MazeParams& params, Rng& rng) {
  const std::string err = params.validate();
  if (!err.empty()) return Result<MazeLayout>::failure(Status::kInvalidInput, err);
  MazeLayout m;
  m.cells_x = params.cells_x;
  m.cells_y = params.cells_y;
  const int W = m.cells_x, H = m.cells_y;
  m.wall_x.assign(static_cast<size_t>(W - 1) * H, 1);
  m.wall_y.assign(static_cast<size_t>(W) * (H - 1), 1);

  std::vector<WallSlot> slots;
  slots.reserve(m.numInteriorWallSlots());
  for (int j = 0; j < H; ++j)
    for (int i = 0; i + 1 < W; ++i) slots.push_back({true, j * (W - 1) + i, j * W + i, j * W + i + 1});
  for (int j = 0; j + 1 < H; ++j)
    for (int i = 0; i < W; ++i) slots.push_back({false, j * W + i, j * W + i, (j + 1) * W + i});

  // Randomized Kruskal: all edges have equal weight, so a uniformly random order (Fisher-Yates)
  // stands in for sorting by random weights.
  for (int n = static_cast<int>(slots.size()) - 1; n > 0; --n)
    std::swap(slots[n], slots[static_cast<size_t>(rng.integer(0, n))]);
  UnionFind uf(m.numCells());
  for (const WallSlot& s : slots) {
    if (!uf.unite(s.a, s.b)) continue;
    (s.is_x ? m.wall_x : m.wall_y)[s.index] = 0;
    ++m.tree_passages;
  }

  // Extra deletions: one draw per standing wall, in index order (x-walls, then y-walls). The
  // number of draws does not depend on p, so one seed gives nested wall sets across p.
  for (auto* walls : {&m.wall_x, &m.wall_y})
    for (uint8_t& w : *walls) {
      if (!w) continue;
      if (rng.bernoulli(params.p)) {
        w = 0;
        ++m.deleted_randomly;
      }
    }
  return Result<MazeLayout>::success(std::move(m));
}

std::vector<Box> mazeWallBoxes(const MazeLayout& layout, const MazeParams& params,
                               const GridSpec& box) {
  const Vec3 o = box.origin, hi = box.origin + box.size;
  const double cx = box.size.x() / layout.cells_x, cy = box.size.y() / layout.cells_y;
  const double t = params.wall_thickness, ht = 0.5 * params.wall_thickness;
  const double ztop =
      params.wall_height > 0.0 ? std::min(hi.z(), o.z() + params.wall_height) : hi.z();
  auto wall = [&](double x0, double y0, double x1, double y1) {
    // Clip to the box (walls reaching the border overlap the border walls).
    return Box{Vec3(std::max(x0, o.x()), std::max(y0, o.y()), o.z()),
               Vec3(std::min(x1, hi.x()), std::min(y1, hi.y()), ztop)};
  };
  std::vector<Box> out;
  out.push_back(wall(o.x(), o.y(), o.x() + t, hi.y()));    // x = min side
  out.push_back(wall(hi.x() - t, o.y(), hi.x(), hi.y()));  // x = max side
  out.push_back(wall(o.x(), o.y(), hi.x(), o.y() + t));    // y = min side
  out.push_back(wall(o.x(), hi.y() - t, hi.x(), hi.y()));  // y = max side
  // Interior walls run the full cell edge plus half a thickness at both ends, so junction
  // posts stand whenever any wall meeting there stands.
  for (int j = 0; j < layout.cells_y; ++j)
    for (int i = 0; i + 1 < layout.cells_x; ++i) {
      if (!layout.wallX(i, j)) continue;
      const double xb = o.x() + (i + 1) * cx;
      out.push_back(wall(xb - ht, o.y() + j * cy - ht, xb + ht, o.y() + (j + 1) * cy + ht));
    }
  for (int j = 0; j + 1 < layout.cells_y; ++j)
    for (int i = 0; i < layout.cells_x; ++i) {
      if (!layout.wallY(i, j)) continue;
      const double yb = o.y() + (j + 1) * cy;
      out.push_back(wall(o.x() + i * cx - ht, yb - ht, o.x() + (i + 1) * cx + ht, yb + ht));
    }
  return out;
}

Result<GeneratedMap> generateMaze(const MazeParams& params, const GridSpec& box, double spacing,
                                  Rng& rng) {
  auto grid = makeLatticeGrid(box, spacing);
  if (!grid.ok()) return Result<GeneratedMap>::failureFrom(grid);
  if (params.wall_thickness < spacing * (1.0 - 1e-9)) {
    std::ostringstream os;
    os << "maze wall_thickness " << params.wall_thickness << " m is thinner than the point "
       << "spacing " << spacing << " m (walls would have gaps)";
    return Result<GeneratedMap>::failure(Status::kInvalidInput, os.str());
  }
  auto layout = buildMazeLayout(params, rng);
  if (!layout.ok()) return Result<GeneratedMap>::failureFrom(layout);
  const MazeLayout& m = layout.value;
  const Box b{box.origin, box.origin + box.size};
  if (!b.contains(params.start) || !b.contains(params.goal))
    return Result<GeneratedMap>::failure(Status::kOutOfBounds,
                                         "maze start/goal must lie inside the map box");

  for (const Box& w : mazeWallBoxes(m, params, box)) fillBox(&grid.value, w);

  GeneratedMap out;
  out.type = "maze";
  out.box = box;
  out.points = grid.value.occupiedCenters();
  out.start.pos = params.start;
  out.goal.pos = params.goal;
  out.info["cells_x"] = m.cells_x;
  out.info["cells_y"] = m.cells_y;
  out.info["cell_size_x"] = box.size.x() / m.cells_x;
  out.info["cell_size_y"] = box.size.y() / m.cells_y;
  out.info["interior_walls"] = m.numInteriorWallSlots();
  out.info["interior_walls_kept"] = m.numInteriorWalls();
  out.info["tree_passages"] = m.tree_passages;
  out.info["deleted_randomly"] = m.deleted_randomly;
  return Result<GeneratedMap>::success(std::move(out));
}

}  // namespace quadplan
