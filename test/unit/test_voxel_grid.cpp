#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/core/rng.h"
#include "quadplan/map/voxel_grid.h"
#include "test_util.h"

using namespace quadplan;

namespace {
VoxelGrid makeGrid(Vec3 size, double res, Vec3 origin = Vec3::Zero()) {
  GridSpec s;
  s.origin = origin;
  s.size = size;
  s.resolution = res;
  auto g = VoxelGrid::create(s);
  testing_util::requireOk(g);
  return g.value;
}
}  // namespace

TEST(VoxelGrid, DimensionsFromPaperBox) {
  GridSpec s;  // paper defaults: 20 x 10 x 5 m at 0.1 m
  auto g = VoxelGrid::create(s);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g.value.dims(), Vec3i(200, 100, 50));
  EXPECT_EQ(g.value.numVoxels(), 1000000);
}

TEST(VoxelGrid, RejectsBadSpecs) {
  GridSpec s;
  s.resolution = 0.0;
  EXPECT_EQ(VoxelGrid::create(s).status, Status::kInvalidInput);
  s.resolution = -0.1;
  EXPECT_EQ(VoxelGrid::create(s).status, Status::kInvalidInput);
  s.resolution = 0.1;
  s.size = Vec3(0, 1, 1);
  EXPECT_EQ(VoxelGrid::create(s).status, Status::kInvalidInput);
  s.size = Vec3(1e4, 1e4, 1e3);  // 1e14 voxels
  auto r = VoxelGrid::create(s);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("too large"), std::string::npos);
  s.size = Vec3(1, 1, 1);
  s.origin = Vec3(NAN, 0, 0);
  EXPECT_EQ(VoxelGrid::create(s).status, Status::kInvalidInput);
}

TEST(VoxelGrid, IndexIsFloorAndPointsOutsideAreDropped) {
  VoxelGrid g = makeGrid(Vec3(1, 1, 1), 0.1, Vec3(-0.5, -0.5, 0));
  EXPECT_EQ(g.toIndex(Vec3(-0.5, -0.5, 0)), Vec3i(0, 0, 0));
  EXPECT_EQ(g.toIndex(Vec3(-0.41, -0.5, 0.99)), Vec3i(0, 0, 9));
  auto st = g.insertPoints({Vec3(0, 0, 0.5), Vec3(2, 0, 0), Vec3(NAN, 0, 0), Vec3(0, 0, -0.01),
                            Vec3(0.5, 0, 0.5)});  // x = 0.5 is the open upper face: outside
  EXPECT_EQ(st.inserted, 1);
  EXPECT_EQ(st.outside, 3);
  EXPECT_EQ(st.non_finite, 1);
  EXPECT_EQ(g.countOccupied(), 1);
}

TEST(VoxelGrid, DistanceFieldMatchesBruteForce) {
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3i n(static_cast<int>(rng.integer(1, 9)), static_cast<int>(rng.integer(1, 9)),
                  static_cast<int>(rng.integer(1, 9)));
    VoxelGrid g = makeGrid(n.cast<double>() * 0.25, 0.25);
    ASSERT_EQ(g.dims(), n);
    const double fill = rng.uniform(0.0, 0.3);
    for (int64_t i = 0; i < g.numVoxels(); ++i)
      if (rng.bernoulli(fill)) g.setOccupied(g.unlinear(i));
    const auto occ = g.occupiedCenters();
    const auto d = g.distanceField();
    for (int64_t i = 0; i < g.numVoxels(); ++i) {
      double best = INFINITY;
      const Vec3 c = g.center(g.unlinear(i));
      for (const Vec3& o : occ) best = std::min(best, (c - o).norm());
      if (std::isinf(best)) {
        EXPECT_TRUE(std::isinf(d[i]));
      } else {
        EXPECT_NEAR(d[i], best, 1e-5) << "trial " << trial << " voxel " << i;
      }
    }
  }
}

TEST(VoxelGrid, SphericalInflation) {
  VoxelGrid g = makeGrid(Vec3(2.1, 2.1, 2.1), 0.1);
  const Vec3i c(10, 10, 10);
  g.setOccupied(c);
  VoxelGrid inf = g.inflated(0.3);
  // Sphere of radius 3 voxels: (3,0,0) in, (2,2,1) = 3.0 in, (2,2,2) = 3.46 out (a cube
  // inflation would include it).
  EXPECT_TRUE(inf.occupied(c + Vec3i(3, 0, 0)));
  EXPECT_TRUE(inf.occupied(c + Vec3i(2, 2, 1)));
  EXPECT_FALSE(inf.occupied(c + Vec3i(2, 2, 2)));
  EXPECT_FALSE(inf.occupied(c + Vec3i(4, 0, 0)));
  int count = 0;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      for (int k = -3; k <= 3; ++k) count += (i * i + j * j + k * k <= 9);
  EXPECT_EQ(inf.countOccupied(), count);
}

TEST(VoxelGrid, SegmentCollision) {
  VoxelGrid g = makeGrid(Vec3(2, 2, 2), 0.1);
  for (int j = 0; j < 20; ++j)
    for (int k = 0; k < 20; ++k) g.setOccupied(Vec3i(10, j, k));  // wall at x in [1.0, 1.1)
  EXPECT_TRUE(g.segmentCollides(Vec3(0.5, 1, 1), Vec3(1.5, 1, 1)));
  EXPECT_FALSE(g.segmentCollides(Vec3(0.2, 0.2, 0.2), Vec3(0.95, 1.8, 1.7)));
  EXPECT_TRUE(g.segmentCollides(Vec3(0.5, 1, 1), Vec3(2.5, 1, 1)));  // leaves the box
  EXPECT_TRUE(g.pointCollides(Vec3(1.05, 0.5, 0.5)));
  EXPECT_FALSE(g.pointCollides(Vec3(0.95, 0.5, 0.5)));
  EXPECT_TRUE(g.pointCollides(Vec3(-0.01, 0.5, 0.5)));
  // Brute-force check of the traversal against dense sampling on random segments.
  Rng rng(3);
  VoxelGrid r = makeGrid(Vec3(2, 2, 2), 0.1);
  for (int64_t i = 0; i < r.numVoxels(); ++i)
    if (rng.bernoulli(0.02)) r.setOccupied(r.unlinear(i));
  for (int t = 0; t < 300; ++t) {
    Vec3 a(rng.uniform(0, 2), rng.uniform(0, 2), rng.uniform(0, 2));
    Vec3 b(rng.uniform(0, 2), rng.uniform(0, 2), rng.uniform(0, 2));
    bool sampled = false;
    for (int s = 0; s <= 20000 && !sampled; ++s) sampled = r.pointCollides(a + (b - a) * s / 20000.0);
    EXPECT_EQ(r.segmentCollides(a, b), sampled) << a.transpose() << " -> " << b.transpose();
  }
}
