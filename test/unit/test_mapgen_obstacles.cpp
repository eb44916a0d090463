#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "quadplan/mapgen/obstacles.h"
#include "test_util.h"

using namespace quadplan;

namespace {
// Stated tolerance of the occupancy target: the achieved occupancy never exceeds the target
// and falls short by at most 0.0005 of the box voxels (500 voxels = 0.5 m^3 of the 1000 m^3
// map): the top-up phase fills the remainder with small shapes (observed shortfall over 30
// default maps <= 0.0001).
constexpr double kOccupancyTolerance = 0.0005;

ObstacleParams onlyType(int type) {
  ObstacleParams p;
  double* w[] = {&p.ground_cylinders.weight, &p.floating_cylinders.weight, &p.ellipsoids.weight,
                 &p.polytopes.weight,        &p.rings.weight,              &p.gates.weight};
  for (int t = 0; t < 6; ++t) *w[t] = t == type ? 1.0 : 0.0;
  return p;
}

VoxelGrid gridOf(const std::vector<Vec3>& points, const GridSpec& box = GridSpec()) {
  auto g = VoxelGrid::create(box);
  testing_util::requireOk(g);
  const InsertStats s = g.value.insertPoints(points);
  EXPECT_EQ(s.outside, 0);
  return g.value;
}
}  // namespace

TEST(ObstacleMap, OccupancyWithinToleranceOfTarget) {
  ObstacleParams params;
  double max_err = 0.0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    Rng rng(seed);
    auto r = generateObstacles(params, GridSpec(), 0.1, rng);
    ASSERT_TRUE(r.ok()) << r.message;
    const auto& info = r.value.info;
    const double target = info.at("occupancy_target"), got = info.at("occupancy");
    EXPECT_GE(target, 0.0);
    EXPECT_LE(target, 0.25);
    EXPECT_LE(got, target) << "seed " << seed;
    EXPECT_GE(got, target - kOccupancyTolerance) << "seed " << seed;
    max_err = std::max(max_err, std::abs(got - target));
    // info agrees with the points: one point per voxel, per-type shares sum to the total.
    const VoxelGrid g = gridOf(r.value.points);
    EXPECT_EQ(g.countOccupied(), static_cast<int64_t>(r.value.points.size()));
    EXPECT_NEAR(static_cast<double>(g.countOccupied()) / g.numVoxels(), got, 1e-12);
    double sum = 0.0;
    for (const auto& name : obstacleTypeNames()) sum += info.at("occupancy_" + name);
    EXPECT_NEAR(sum, got, 1e-12);
  }
  RecordProperty("max_occupancy_error", std::to_string(max_err));
}

TEST(ObstacleMap, FixedTotalIsSplitOverAllTypes) {
  ObstacleParams params;
  params.total_occupancy = {0.15, 0.15};
  params.random_split = false;  // equal shares of 0.025
  Rng rng(11);
  auto r = generateObstacles(params, GridSpec(), 0.1, rng);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.value.info.at("occupancy"), 0.15, kOccupancyTolerance);
  for (const auto& name : obstacleTypeNames()) {
    EXPECT_NEAR(r.value.info.at("target_" + name), 0.025, 1e-6);
    EXPECT_GT(r.value.info.at("shapes_" + name), 0.0) << name;
    EXPECT_GT(r.value.info.at("occupancy_" + name), 0.0) << name;
  }
}

TEST(ObstacleMap, EachTypeAloneReachesItsTarget) {
  for (int t = 0; t < 6; ++t) {
    ObstacleParams params = onlyType(t);
    params.total_occupancy = {0.04, 0.04};
    Rng rng(100 + t);
    auto r = generateObstacles(params, GridSpec(), 0.1, rng);
    ASSERT_TRUE(r.ok()) << r.message;
    const std::string& name = obstacleTypeNames()[t];
    EXPECT_LE(r.value.info.at("occupancy"), 0.04 + 1e-12) << name;
    EXPECT_GE(r.value.info.at("occupancy"), 0.04 - kOccupancyTolerance) << name;
    EXPECT_NEAR(r.value.info.at("occupancy_" + name), r.value.info.at("occupancy"), 1e-12);
  }
}

TEST(ObstacleMap, GroundCylindersStandOnTheFloor) {
  ObstacleParams params = onlyType(0);
  params.total_occupancy = {0.1, 0.1};
  Rng rng(5);
  auto r = generateObstacles(params, GridSpec(), 0.1, rng);
  ASSERT_TRUE(r.ok());
  const VoxelGrid g = gridOf(r.value.points);
  // Vertical cylinders from the floor: every occupied voxel has an occupied voxel below it.
  for (const Vec3& p : r.value.points) {
    const Vec3i c = g.toIndex(p);
    if (c.z() > 0) {
      ASSERT_TRUE(g.occupied(Vec3i(c.x(), c.y(), c.z() - 1)));
    }
  }
}

// Single unclipped ring / gate: the centroid lies in the opening and the ring points sit at
// the sampled tube distance from the circle.
TEST(ObstacleMap, RingsAndGatesHaveAnOpening) {
  GridSpec box;
  box.origin = Vec3(0, 0, 0);
  box.size = Vec3(8, 8, 8);
  for (int t : {4, 5}) {
    ObstacleParams params = onlyType(t);
    params.total_occupancy = {0.5, 0.5};  // any one shape is accepted
    params.max_shapes = 1;
    params.rings.radius = {1.0, 1.0};
    params.rings.tube = {0.15, 0.15};
    params.rings.z = {4.0, 4.0};
    params.rings.tilt = {-0.5, 0.5};
    params.gates.z = {4.0, 4.0};
    params.gates.tilt = {-0.5, 0.5};
    int checked = 0;
    for (uint64_t seed = 1; seed <= 40 && checked < 5; ++seed) {
      Rng rng(seed);
      auto r = generateObstacles(params, box, 0.1, rng);
      ASSERT_TRUE(r.ok()) << r.message;
      ASSERT_FALSE(r.value.points.empty());
      Vec3 lo = Vec3::Constant(1e9), hi = -lo, mean = Vec3::Zero();
      for (const Vec3& p : r.value.points) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        mean += p;
      }
      if ((lo.array() < 0.2).any() || (hi.array() > 7.8).any()) continue;  // clipped by the box
      mean /= static_cast<double>(r.value.points.size());
      const VoxelGrid g = gridOf(r.value.points, box);
      EXPECT_FALSE(g.pointCollides(mean)) << "type " << t << " seed " << seed;
      if (t == 4) {
        for (const Vec3& p : r.value.points) {
          const double d = (p - mean).norm();
          // The lattice centroid is within a few mm of the true centre.
          EXPECT_GE(d, 1.0 - 0.15 - 0.02);
          EXPECT_LE(d, 1.0 + 0.15 + 0.02);
        }
      }
      ++checked;
    }
    EXPECT_GE(checked, 3) << "type " << t;
  }
}

TEST(ObstacleMap, DeterministicBySeed) {
  ObstacleParams params;
  params.total_occupancy = {0.1, 0.1};
  auto gen = [&](uint64_t seed) {
    Rng rng(seed);
    return generateObstacles(params, GridSpec(), 0.1, rng).value.points;
  };
  const auto a = gen(7), b = gen(7), c = gen(8);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0);
  EXPECT_TRUE(a.size() != c.size() ||
              std::memcmp(a.data(), c.data(), a.size() * sizeof(Vec3)) != 0);
}

TEST(ObstacleMap, BadInput) {
  Rng rng(1);
  ObstacleParams p;
  p.total_occupancy = {0.3, 0.2};
  EXPECT_EQ(generateObstacles(p, GridSpec(), 0.1, rng).status, Status::kInvalidInput);
  p = ObstacleParams();
  p.ellipsoids.semi_axis = {-1.0, 1.0};
  auto r = generateObstacles(p, GridSpec(), 0.1, rng);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("semi_axis"), std::string::npos) << r.message;
  p = ObstacleParams();
  p.rings.tube = {0.1};
  EXPECT_EQ(generateObstacles(p, GridSpec(), 0.1, rng).status, Status::kInvalidInput);
  p = ObstacleParams();
  p.gates.bar = {0.1, 0.7};  // no opening left in a 1.2 m gate
  EXPECT_EQ(generateObstacles(p, GridSpec(), 0.1, rng).status, Status::kInvalidInput);
  p = onlyType(-1);  // all weights 0
  EXPECT_EQ(generateObstacles(p, GridSpec(), 0.1, rng).status, Status::kInvalidInput);
  GridSpec box;
  box.size = Vec3(-1, 10, 5);
  r = generateObstacles(ObstacleParams(), box, 0.1, rng);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("size"), std::string::npos) << r.message;
  EXPECT_EQ(generateObstacles(ObstacleParams(), GridSpec(), 0.0, rng).status,
            Status::kInvalidInput);
}
