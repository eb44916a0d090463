#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "quadplan/core/rng.h"
#include "quadplan/ecs/ecs.h"
#include "quadplan/ecs/ecs_bits.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;

namespace {
VoxelGrid grid(Vec3 size, double res = 0.1) {
  GridSpec s;
  s.origin = Vec3::Zero();
  s.size = size;
  s.resolution = res;
  return VoxelGrid::create(s).value;
}
}  // namespace

TEST(Ecs, EmptyBox) {
  Ecs e = computeEcs(grid(Vec3(2, 1, 1)), 0.2);
  EXPECT_EQ(e.occupied, 0);
  EXPECT_EQ(e.voxels, 2000);
  EXPECT_DOUBLE_EQ(e.density, 0.0);
  EXPECT_DOUBLE_EQ(e.clutter, 0.0);
  EXPECT_DOUBLE_EQ(e.structure, 0.0);
}

TEST(Ecs, FullBox) {
  VoxelGrid g = grid(Vec3(1, 1, 1));
  for (int64_t i = 0; i < g.numVoxels(); ++i) g.setOccupied(g.unlinear(i));
  Ecs e = computeEcs(g, 0.2);
  EXPECT_DOUBLE_EQ(e.density, 1.0);
  EXPECT_TRUE(std::isinf(e.clutter));
  EXPECT_DOUBLE_EQ(e.structure, 0.0);  // the box border is not free space
}

TEST(Ecs, OneVoxel) {
  VoxelGrid g = grid(Vec3(1, 1, 1));
  g.setOccupied(Vec3i(0, 0, 0));
  Ecs e = computeEcs(g, 0.2);
  EXPECT_EQ(e.occupied, 1);
  EXPECT_NEAR(e.density, 1e-3, 1e-12);
  // Farthest free centre is the opposite corner voxel: 9 voxels away on each axis.
  const double far = std::sqrt(3.0) * 0.9;
  EXPECT_NEAR(e.max_free_distance, far, 1e-5);
  EXPECT_NEAR(e.clutter, 0.2 / far, 1e-5);
  EXPECT_DOUBLE_EQ(e.structure, 1.0);
}

TEST(Ecs, SlabWall) {
  // 2 m x 1 m x 1 m box, wall 3 voxels thick across x in [1.0, 1.3).
  VoxelGrid g = grid(Vec3(2, 1, 1));
  for (int i = 10; i < 13; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 10; ++k) g.setOccupied(Vec3i(i, j, k));
  Ecs e = computeEcs(g, 0.2);
  EXPECT_EQ(e.occupied, 300);
  EXPECT_NEAR(e.density, 300.0 / 2000.0, 1e-12);
  // Free voxel farthest from the wall: x index 0 (centre 0.05) vs wall centre 1.05 -> 1.0 m;
  // on the other side index 19 (1.95) vs 1.25 -> 0.7 m.
  EXPECT_NEAR(e.max_free_distance, 1.0, 1e-5);
  EXPECT_NEAR(e.clutter, 0.2, 1e-5);
  // Only the two faces touch free space; the middle layer does not.
  EXPECT_NEAR(e.structure, 200.0 / 300.0, 1e-12);
}

TEST(Ecs, FromPointsDropsOutside) {
  EcsParams p;
  p.grid.origin = Vec3::Zero();
  p.grid.size = Vec3(1, 1, 1);
  InsertStats st;
  auto r = computeEcs({Vec3(0.05, 0.05, 0.05), Vec3(5, 5, 5), Vec3(INFINITY, 0, 0)}, p, &st);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value.occupied, 1);
  EXPECT_EQ(st.outside, 1);
  EXPECT_EQ(st.non_finite, 1);
  p.robot_radius = 0.0;
  EXPECT_EQ(computeEcs({}, p).status, Status::kInvalidInput);
}

// maxFreeDistance takes its truncation cap from a 4x coarser grid: it must equal the maximum
// of the full transform on every shape, including dimensions that are not multiples of 4,
// single far voxels (cap beyond the truncated transform's limit: the full transform) and
// thin walls (the coarse cell is occupied although most of its voxels are free).
TEST(Ecs, MaxFreeDistanceEqualsTheFullTransform) {
  auto full_max = [](const VoxelGrid& g) {
    const std::vector<float> d = g.distanceField();
    return static_cast<double>(*std::max_element(d.begin(), d.end()));
  };
  VoxelGrid g = grid(Vec3(2, 1, 1));
  for (int j = 0; j < 10; ++j)
    for (int k = 0; k < 10; ++k) g.setOccupied(Vec3i(10, j, k));
  EXPECT_NEAR(maxFreeDistance(g), full_max(g), 1e-6);
  EXPECT_DOUBLE_EQ(computeEcs(g, 0.2).clutter, 0.2 / maxFreeDistance(g));
  VoxelGrid big = grid(Vec3(4, 4, 4), 0.2);
  big.setOccupied(Vec3i(0, 0, 0));
  EXPECT_NEAR(maxFreeDistance(big), std::sqrt(3.0) * 3.8, 1e-5);
  VoxelGrid far = grid(Vec3(23.0, 1.3, 0.7));  // 230 x 13 x 7 voxels: cap beyond 99 voxels
  far.setOccupied(Vec3i(0, 6, 3));
  EXPECT_NEAR(maxFreeDistance(far), full_max(far), 1e-5);
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 size(0.1 * rng.integer(5, 41), 0.1 * rng.integer(5, 31), 0.1 * rng.integer(3, 17));
    VoxelGrid r = grid(size);
    const int n = static_cast<int>(rng.integer(1, 12));
    for (int i = 0; i < n; ++i) r.setOccupied(r.unlinear(rng.integer(0, r.numVoxels() - 1)));
    EXPECT_NEAR(maxFreeDistance(r), full_max(r), 1e-5) << trial;
    EXPECT_NEAR(computeEcs(r, 0.2).max_free_distance, full_max(r), 1e-5) << trial;
  }
  EXPECT_NEAR(computeEcs(far, 0.2).max_free_distance, full_max(far), 1e-5);
  EXPECT_NEAR(computeEcs(big, 0.2).max_free_distance, std::sqrt(3.0) * 3.8, 1e-5);
  VoxelGrid empty = grid(Vec3(1, 1, 1));
  EXPECT_TRUE(std::isinf(maxFreeDistance(empty)));
  VoxelGrid full = grid(Vec3(0.4, 0.4, 0.4));
  for (int64_t i = 0; i < full.numVoxels(); ++i) full.setOccupied(full.unlinear(i));
  EXPECT_EQ(maxFreeDistance(full), 0.0);
}

// Real windows are mostly open space: a ground layer, a few tall columns and trees, sky above
// (max free distance ~40-50 voxels). The pruned passes skip offset rows and planes that cannot
// lower anything there and walk columns a run of 64 voxels at a time (runs that straddle rows,
// planes whose size is not a multiple of 64): the maximum must still equal the full transform.
TEST(Ecs, MaxFreeDistanceOnOpenRealLikeWindows) {
  Rng rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    VoxelGrid g = grid(Vec3(0.1 * rng.integer(90, 130), 0.1 * rng.integer(40, 70), 5.0));
    const Vec3i n = g.dims();
    for (int i = 0; i < n.x(); ++i)
      for (int j = 0; j < n.y(); ++j)
        if (rng.bernoulli(0.6)) g.setOccupied(Vec3i(i, j, 0));  // patchy ground
    const int columns = static_cast<int>(rng.integer(1, 5));
    for (int c = 0; c < columns; ++c) {
      const int ci = static_cast<int>(rng.integer(0, n.x() - 1));
      const int cj = static_cast<int>(rng.integer(0, n.y() - 1));
      const int h = static_cast<int>(rng.integer(3, n.z() - 1));
      for (int k = 0; k < h; ++k) g.setOccupied(Vec3i(ci, cj, k));
    }
    const std::vector<float> d = g.distanceField();
    const double want = *std::max_element(d.begin(), d.end());
    EXPECT_NEAR(maxFreeDistance(g), want, 1e-5) << trial;
    EXPECT_NEAR(computeEcs(g, 0.2).max_free_distance, want, 1e-5) << trial;
    EXPECT_GT(want, 2.0) << trial;  // the open-space regime, not a cluttered map
  }
}

// Issue 11: the ECS fast paths (branch-free structure count, pruned last pass of the truncated
// transform, inlined voxelisation) give the values of the straightforward definitions on the
// product's generated maps and on random dense grids: structure by a per-voxel neighbour test,
// clutter from the maximum of the full exact transform, voxels by toIndex().
TEST(Ecs, FastPathsEqualTheDefinitionsOnGeneratedMaps) {
  auto reference = [](const VoxelGrid& g, int64_t* occupied, int64_t* surface) {
    *occupied = *surface = 0;
    const Vec3i& d = g.dims();
    for (int k = 0; k < d.z(); ++k)
      for (int j = 0; j < d.y(); ++j)
        for (int i = 0; i < d.x(); ++i) {
          if (!g.occupied(Vec3i(i, j, k))) continue;
          ++*occupied;
          bool free_nb = false;
          for (int a = 0; a < 3; ++a)
            for (int s : {-1, 1}) {
              Vec3i q(i, j, k);
              q(a) += s;
              free_nb = free_nb || (g.inBounds(q) && !g.occupied(q));
            }
          *surface += free_nb;
        }
    const std::vector<float> f = g.distanceField();
    return static_cast<double>(*std::max_element(f.begin(), f.end()));
  };
  const MapGenParams mp;
  for (const char* type : {"maze", "obstacles"}) {
    auto m = generateMap(type, 5, mp, nullptr, productMapGenHooks(mp));
    ASSERT_TRUE(m.ok()) << m.message;
    VoxelGrid g = VoxelGrid::create(m.value.box).value;
    VoxelGrid slow = g;
    g.insertPoints(m.value.points);
    for (const Vec3& p : m.value.points)
      if (slow.inBounds(slow.toIndex(p))) slow.setOccupied(slow.toIndex(p));
    ASSERT_EQ(g.data(), slow.data()) << type;
    int64_t occupied = 0, surface = 0;
    const double max_free = reference(g, &occupied, &surface);
    const Ecs e = computeEcs(g, 0.2);
    EXPECT_EQ(e.occupied, occupied) << type;
    EXPECT_DOUBLE_EQ(e.structure, static_cast<double>(surface) / occupied) << type;
    EXPECT_NEAR(e.max_free_distance, max_free, 1e-5) << type;
  }
  // Points on and next to the box faces: inside exactly when toIndex() + inBounds() say so
  // (with the rounding of (p - origin) / resolution: 0.3 / 0.1 < 3).
  VoxelGrid edge = grid(Vec3(1, 0.5, 0.3));
  const std::vector<Vec3> pts = {
      Vec3(0, 0, 0),        Vec3(1, 0.5, 0.3),    Vec3(0.9999, 0.4999, 0.2999),
      Vec3(-1e-12, 0.2, 0.1), Vec3(0.5, 0.5, 0.1), Vec3(0.5, 0.2, 0.3),
      Vec3(0.3, -0.0, 0.0), Vec3(1e300, 0, 0),    Vec3(NAN, 0, 0)};
  const InsertStats st = edge.insertPoints(pts);
  int64_t inside = 0;
  for (const Vec3& p : pts)
    if (p.allFinite() && edge.inBounds(edge.toIndex(p))) {
      ++inside;
      EXPECT_TRUE(edge.occupied(edge.toIndex(p))) << p.transpose();
    }
  EXPECT_EQ(st.inserted, inside);
  EXPECT_EQ(inside, 4);
  EXPECT_EQ(edge.countOccupied(), 4);
  EXPECT_EQ(st.outside, 4);
  EXPECT_EQ(st.non_finite, 1);
  Rng rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec3 size(0.1 * rng.integer(1, 60), 0.1 * rng.integer(1, 40), 0.1 * rng.integer(1, 20));
    VoxelGrid r = grid(size);
    const double fill = rng.uniform(0.0, 0.6);
    for (int64_t i = 0; i < r.numVoxels(); ++i)
      if (rng.uniform(0.0, 1.0) < fill * fill * fill) r.setOccupied(r.unlinear(i));
    int64_t occupied = 0, surface = 0;
    const double max_free = reference(r, &occupied, &surface);
    const Ecs e = computeEcs(r, 0.2);
    EXPECT_EQ(e.occupied, occupied) << trial;
    if (occupied > 0 && occupied < r.numVoxels()) {
      EXPECT_DOUBLE_EQ(e.structure, static_cast<double>(surface) / occupied) << trial;
      EXPECT_NEAR(e.max_free_distance, max_free, 1e-5) << trial;
    }
  }
}

// Issue 10 item 5: a box that is not a whole number of voxels is rounded up to whole voxels,
// and the density refers to that box (a filled 0.15 m cube gave 2.37 against a 0.15 m box).
TEST(Ecs, BoxNotAMultipleOfTheResolutionIsRoundedUp) {
  std::vector<Vec3> cube;
  for (int i = 0; i <= 15; ++i)
    for (int j = 0; j <= 15; ++j)
      for (int k = 0; k <= 15; ++k) cube.emplace_back(0.01 * i, 0.01 * j, 0.01 * k);
  EcsParams p;
  p.grid.origin = Vec3::Zero();
  p.grid.size = Vec3(0.15, 0.15, 0.15);
  const GridSpec used = p.grid.wholeVoxels();
  EXPECT_NEAR(used.size.x(), 0.2, 1e-12);
  EXPECT_NEAR(used.size.z(), 0.2, 1e-12);
  InsertStats st;
  auto r = computeEcs(cube, p, &st);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value.voxels, 8);
  EXPECT_EQ(r.value.occupied, 8);
  EXPECT_EQ(st.outside, 0);  // every point lies in the box used
  EXPECT_NEAR(r.value.density, 1.0, 1e-12);
  EXPECT_LE(r.value.density, 1.0);
  // A size that is a multiple (within float noise) is left as given: 20 m / 0.1 m.
  GridSpec g;
  g.size = Vec3(20.0, 10.0, 0.3);
  EXPECT_EQ(g.wholeVoxels().size, g.size);
}

// Issue 11 (ECS round ecsgc7): computeEcs works on its own bit grid. Its voxelisation marks the
// voxels VoxelGrid::insertPoints marks, with the same counts, on clouds with points on, next to
// and outside the voxel faces and the box faces (non-finite ones too), in boxes that are not a
// whole number of voxels; and the grid's bits are the grid's bytes.
TEST(Ecs, BitGridEqualsTheVoxelGrid) {
  Rng rng(23);
  for (int trial = 0; trial < 12; ++trial) {
    GridSpec spec;
    spec.origin = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 1));
    spec.resolution = trial % 3 == 0 ? 0.1 : rng.uniform(0.05, 0.3);
    spec.size = Vec3(rng.uniform(0.3, 9.0), rng.uniform(0.3, 4.0), rng.uniform(0.2, 2.0));
    VoxelGrid g = VoxelGrid::create(spec).value;
    std::vector<Vec3> pts;
    for (int i = 0; i < 3000; ++i) {
      Vec3 p = spec.origin + Vec3(rng.uniform(-0.1, 1.1) * spec.size.x(),
                                  rng.uniform(-0.1, 1.1) * spec.size.y(),
                                  rng.uniform(-0.1, 1.1) * spec.size.z());
      if (i % 3 == 0)  // on a voxel face (up to rounding) of each axis, box faces included
        for (int a = 0; a < 3; ++a)
          p(a) = spec.origin(a) + spec.resolution * static_cast<double>(rng.integer(0, g.dims()(a)));
      if (i % 7 == 0) p.x() = std::nextafter(p.x(), i % 2 ? 1e9 : -1e9);
      pts.push_back(p);
    }
    pts.push_back(Vec3(NAN, 0, 0));
    pts.push_back(Vec3(0, INFINITY, 0));
    pts.push_back(Vec3(1e300, 0, 0));
    const InsertStats want = g.insertPoints(pts);
    ecs_detail::BitGrid bits;
    InsertStats got;
    ecs_detail::voxelise(pts, spec, &bits, &got);
    ASSERT_EQ(bits.dims, g.dims()) << trial;
    EXPECT_EQ(got.inserted, want.inserted) << trial;
    EXPECT_EQ(got.outside, want.outside) << trial;
    EXPECT_EQ(got.non_finite, want.non_finite) << trial;
    int64_t differ = 0;
    for (int k = 0; k < g.dims().z(); ++k)
      for (int j = 0; j < g.dims().y(); ++j)
        for (int i = 0; i < g.dims().x(); ++i)
          differ += bits.occupied(i, j, k) != g.occupied(Vec3i(i, j, k));
    EXPECT_EQ(differ, 0) << trial;
    ecs_detail::BitGrid packed;
    ecs_detail::fromVoxelGrid(g, &packed);
    EXPECT_EQ(packed.bits, bits.bits) << trial;
    EcsParams ep;
    ep.grid = spec;
    const Ecs from_points = computeEcs(pts, ep).value, from_grid = computeEcs(g, ep.robot_radius);
    EXPECT_EQ(from_points.occupied, from_grid.occupied) << trial;
    EXPECT_EQ(from_points.voxels, from_grid.voxels) << trial;
    EXPECT_EQ(from_points.density, from_grid.density) << trial;
    EXPECT_EQ(from_points.structure, from_grid.structure) << trial;
    EXPECT_EQ(from_points.max_free_distance, from_grid.max_free_distance) << trial;
  }
}

// The maximum free distance reuses plane k - 1 where its rows are equal: a 2-D row is kept when
// no row within floor(sqrt(its largest value)) changed. Extruded random plans with a few
// changed rows (near and far from the open areas, and whole changed planes) must give the
// maximum of the full transform; the map's own maxFreeDistance (no reuse) must agree too.
TEST(Ecs, MaxFreeDistanceReusingEqualPlanesEqualsTheFullTransform) {
  auto full_max_sq = [](const VoxelGrid& g) {
    const std::vector<float> d = g.squaredDistanceField();
    return static_cast<int64_t>(*std::max_element(d.begin(), d.end()));
  };
  Rng rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    VoxelGrid g = grid(Vec3(0.1 * rng.integer(8, 70), 0.1 * rng.integer(8, 50),
                            0.1 * rng.integer(3, 25)));
    const Vec3i n = g.dims();
    std::vector<uint8_t> plan(static_cast<size_t>(n.x()) * n.y());
    const double fill = rng.uniform(0.0, 0.08);
    for (auto& c : plan) c = rng.uniform(0.0, 1.0) < fill;
    plan[static_cast<size_t>(rng.integer(0, static_cast<int64_t>(plan.size()) - 1))] = 1;
    for (int k = 0; k < n.z(); ++k) {
      if (rng.bernoulli(0.3)) {  // change a few rows of the plan from this plane on
        const int rows = static_cast<int>(rng.integer(1, 3));
        for (int r = 0; r < rows; ++r) {
          const int j = static_cast<int>(rng.integer(0, n.y() - 1));
          const int i = static_cast<int>(rng.integer(0, n.x() - 1));
          plan[static_cast<size_t>(j) * n.x() + i] ^= 1;
        }
      }
      const bool odd_plane = rng.bernoulli(0.1);  // a plane of its own, then back to the plan
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i)
          if (odd_plane ? rng.bernoulli(0.02) : plan[static_cast<size_t>(j) * n.x() + i])
            g.setOccupied(Vec3i(i, j, k));
    }
    if (g.countOccupied() == 0) g.setOccupied(Vec3i(0, 0, 0));
    ecs_detail::BitGrid bits;
    ecs_detail::fromVoxelGrid(g, &bits);
    const int64_t want = full_max_sq(g);
    EXPECT_EQ(ecs_detail::maxFreeSquared(bits), want) << trial;
    EXPECT_DOUBLE_EQ(computeEcs(g, 0.2).max_free_distance, maxFreeDistance(g)) << trial;
  }
  // Mazes: walls through the whole height, every plane the same.
  const MapGenParams mp;
  auto m = generateMap("maze", 9, mp, nullptr, productMapGenHooks(mp));
  ASSERT_TRUE(m.ok()) << m.message;
  VoxelGrid g = VoxelGrid::create(m.value.box).value;
  g.insertPoints(m.value.points);
  ecs_detail::BitGrid bits;
  ecs_detail::fromVoxelGrid(g, &bits);
  EXPECT_EQ(ecs_detail::maxFreeSquared(bits), full_max_sq(g));
}
