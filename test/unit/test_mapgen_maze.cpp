#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/mapgen/mapgen.h"
#include "quadplan/mapgen/maze.h"
#include "quadplan/mapgen/raster.h"
#include "test_util.h"

using namespace quadplan;

namespace {
MazeLayout layoutFor(double p, uint64_t seed, MazeParams params = MazeParams()) {
  params.p = p;
  Rng rng(seed);
  auto r = buildMazeLayout(params, rng);
  testing_util::requireOk(r);
  return r.value;
}

VoxelGrid gridOf(const std::vector<Vec3>& points, const GridSpec& box = GridSpec()) {
  auto g = VoxelGrid::create(box);
  testing_util::requireOk(g);
  const InsertStats s = g.value.insertPoints(points);
  EXPECT_EQ(s.outside, 0);
  EXPECT_EQ(s.non_finite, 0);
  return g.value;
}
}  // namespace

TEST(MazeLayout, PZeroIsASpanningTree) {
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    const MazeLayout m = layoutFor(0.0, seed);
    ASSERT_EQ(m.numCells(), 50);
    EXPECT_EQ(m.numInteriorWallSlots(), 9 * 5 + 10 * 4);
    // A tree on n vertices: n - 1 edges and connected (so exactly one route between two cells).
    EXPECT_EQ(m.numOpenPassages(), m.numCells() - 1);
    EXPECT_EQ(m.tree_passages, m.numCells() - 1);
    EXPECT_EQ(m.deleted_randomly, 0);
    EXPECT_EQ(m.reachableCells(), m.numCells());
  }
}

TEST(MazeLayout, POneLeavesNoInteriorWalls) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const MazeLayout m = layoutFor(1.0, seed);
    EXPECT_EQ(m.numInteriorWalls(), 0);
    EXPECT_EQ(m.deleted_randomly, 85 - 49);
  }
}

TEST(MazeLayout, WallCountDecreasesWithP) {
  // One seed: the walls kept at a larger p are a subset of those at a smaller p.
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    MazeLayout prev = layoutFor(0.0, seed);
    EXPECT_EQ(prev.numInteriorWalls(), 36);
    for (double p = 0.1; p <= 1.0 + 1e-9; p += 0.1) {
      const MazeLayout m = layoutFor(std::min(p, 1.0), seed);
      for (size_t i = 0; i < m.wall_x.size(); ++i) EXPECT_LE(m.wall_x[i], prev.wall_x[i]);
      for (size_t i = 0; i < m.wall_y.size(); ++i) EXPECT_LE(m.wall_y[i], prev.wall_y[i]);
      prev = m;
    }
  }
  // Mean over seeds follows 36 (1 - p): Binomial(36, 0.5) over 60 seeds has sd ~0.4.
  double sum = 0.0;
  for (uint64_t seed = 1; seed <= 60; ++seed) sum += layoutFor(0.5, seed).numInteriorWalls();
  EXPECT_NEAR(sum / 60.0, 18.0, 1.6);
}

TEST(MazeMap, POneHasOnlyTheBorderWalls) {
  MazeParams params;
  params.p = 1.0;
  Rng rng(3);
  auto r = generateMaze(params, GridSpec(), 0.1, rng);
  ASSERT_TRUE(r.ok()) << r.message;
  // Border: 0.2 m = 2 voxels thick, full height (50): x sides 2*2*100*50, y sides 2*200*2*50,
  // minus the four 2x2x50 corner overlaps.
  EXPECT_EQ(r.value.points.size(), 2u * 2 * 100 * 50 + 2u * 200 * 2 * 50 - 4u * 2 * 2 * 50);
  EXPECT_EQ(r.value.info.at("interior_walls_kept"), 0.0);
}

TEST(MazeMap, BorderWallsAndRasterMatchTheLayout) {
  MazeParams params;
  params.p = 0.3;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    Rng rng(seed), rng2(seed);
    auto r = generateMaze(params, GridSpec(), 0.1, rng);
    ASSERT_TRUE(r.ok()) << r.message;
    const MazeLayout m = buildMazeLayout(params, rng2).value;
    EXPECT_EQ(r.value.info.at("interior_walls_kept"), m.numInteriorWalls());
    const VoxelGrid g = gridOf(r.value.points);
    // Every point in its own voxel.
    EXPECT_EQ(g.countOccupied(), static_cast<int64_t>(r.value.points.size()));
    for (int k = 0; k < 50; ++k) {
      for (int j = 0; j < 100; ++j)
        for (int i : {0, 1, 198, 199}) ASSERT_TRUE(g.occupied(Vec3i(i, j, k)));
      for (int i = 0; i < 200; ++i)
        for (int j : {0, 1, 98, 99}) ASSERT_TRUE(g.occupied(Vec3i(i, j, k)));
    }
    // Mid-edge voxel of every interior wall slot: occupied iff the wall stands (at all heights).
    for (double z : {0.05, 2.5, 4.95}) {
      for (int j = 0; j < 5; ++j)
        for (int i = 0; i < 9; ++i)
          EXPECT_EQ(g.pointCollides(Vec3(-10 + 2 * (i + 1), -5 + 2 * j + 1, z)), m.wallX(i, j));
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 10; ++i)
          EXPECT_EQ(g.pointCollides(Vec3(-10 + 2 * i + 1, -5 + 2 * (j + 1), z)), m.wallY(i, j));
    }
    // Cell interiors are free, and there is no floor or ceiling.
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 10; ++i)
        for (double z : {0.05, 4.95}) EXPECT_FALSE(g.pointCollides(Vec3(-9 + 2 * i, -4 + 2 * j, z)));
  }
}

TEST(MazeMap, WallThicknessAndHeight) {
  MazeParams params;
  params.p = 1.0;
  params.wall_thickness = 0.3;
  params.wall_height = 2.0;
  Rng rng(1);
  auto r = generateMaze(params, GridSpec(), 0.1, rng);
  ASSERT_TRUE(r.ok()) << r.message;
  const VoxelGrid g = gridOf(r.value.points);
  for (const Vec3& p : r.value.points) EXPECT_LT(p.z(), 2.0);
  EXPECT_TRUE(g.occupied(Vec3i(2, 50, 19)));
  EXPECT_FALSE(g.occupied(Vec3i(3, 50, 19)));
  EXPECT_FALSE(g.occupied(Vec3i(2, 50, 20)));
}

TEST(MazeMap, FixedStartGoalFreeOnInflatedMap) {
  MapGenParams params;
  for (double p : {0.0, 0.5}) {
    params.maze.p = p;
    for (uint64_t seed = 1; seed <= 2; ++seed) {
      auto r = generateMap("maze", seed, params);
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_EQ(r.value.type, "maze");
      EXPECT_EQ(r.value.start.pos, Vec3(-9, -4, 1));
      EXPECT_EQ(r.value.goal.pos, Vec3(9, 4, 1));
      EXPECT_EQ(r.value.attempts, 1);  // a Kruskal maze is always connected
      VoxelGrid inflated = gridOf(r.value.points).inflated(0.5);
      EXPECT_FALSE(inflated.pointCollides(r.value.start.pos));
      EXPECT_FALSE(inflated.pointCollides(r.value.goal.pos));
      EXPECT_TRUE(gridReachable(inflated, r.value.start.pos, r.value.goal.pos, 1.0));
    }
  }
}

TEST(MazeMap, BadInput) {
  MazeParams params;
  Rng rng(1);
  for (double p : {1.5, -0.1, std::nan("")}) {
    params.p = p;
    auto r = generateMaze(params, GridSpec(), 0.1, rng);
    EXPECT_EQ(r.status, Status::kInvalidInput);
    EXPECT_NE(r.message.find("probability p"), std::string::npos) << r.message;
  }
  params = MazeParams();
  params.wall_thickness = 0.05;
  EXPECT_EQ(generateMaze(params, GridSpec(), 0.1, rng).status, Status::kInvalidInput);
  params = MazeParams();
  params.cells_x = 0;
  EXPECT_EQ(generateMaze(params, GridSpec(), 0.1, rng).status, Status::kInvalidInput);
  params = MazeParams();
  params.start = Vec3(-11, 0, 1);
  EXPECT_EQ(generateMaze(params, GridSpec(), 0.1, rng).status, Status::kOutOfBounds);
  EXPECT_EQ(generateMaze(MazeParams(), GridSpec(), 0.0, rng).status, Status::kInvalidInput);
}
