#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <set>

#include "quadplan/core/params.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/mapgen/mapgen.h"
#include "test_util.h"

using namespace quadplan;

namespace {
VoxelGrid makeGrid(const Vec3& origin, const Vec3& size, double res = 0.1) {
  GridSpec s;
  s.origin = origin;
  s.size = size;
  s.resolution = res;
  auto g = VoxelGrid::create(s);
  testing_util::requireOk(g);
  return g.value;
}

bool samePoints(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

// Literal 26-connected BFS: a move with k > 1 nonzero components is allowed only if every
// voxel obtained by zeroing a non-empty proper subset of its components is free.
bool bruteReachable26(const VoxelGrid& g, const Vec3i& s, const Vec3i& goal, bool strict) {
  if (g.occupied(s)) return false;
  std::vector<uint8_t> seen(g.numVoxels(), 0);
  std::deque<Vec3i> q = {s};
  seen[g.linear(s)] = 1;
  while (!q.empty()) {
    const Vec3i c = q.front();
    q.pop_front();
    if (c == goal) return true;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Vec3i d(dx, dy, dz);
          if (d == Vec3i::Zero()) continue;
          const Vec3i nb = c + d;
          if (!g.inBounds(nb) || g.occupied(nb) || seen[g.linear(nb)]) continue;
          bool ok = true;
          for (int mask = 1; strict && mask < 7; ++mask) {
            Vec3i part(mask & 1 ? dx : 0, mask & 2 ? dy : 0, mask & 4 ? dz : 0);
            if (part == Vec3i::Zero() || part == d) continue;
            if (g.occupied(c + part)) ok = false;
          }
          if (!ok) continue;
          seen[g.linear(nb)] = 1;
          q.push_back(nb);
        }
  }
  return false;
}

// Synthetic 60 x 60 m terrain: ground points every 0.2 m on z = 3 + 0.05 x + 0.5 sin(y / 5),
// plus vertical "trees" (0.3 m radius rings of points up to 6 m above the ground).
std::vector<Vec3> terrain(uint64_t seed, double x0 = 0.0, double x1 = 60.0) {
  std::vector<Vec3> pts;
  auto ground = [](double x, double y) { return 3.0 + 0.05 * x + 0.5 * std::sin(y / 5.0); };
  for (int i = 0; x0 + 0.2 * i < x1; ++i)
    for (int j = 0; j < 300; ++j) {
      const double x = x0 + 0.2 * i, y = 0.2 * j;
      pts.emplace_back(x, y, ground(x, y));
    }
  Rng rng(seed);
  for (int t = 0; t < 60; ++t) {
    const double cx = rng.uniform(x0, x1), cy = rng.uniform(0.0, 60.0);
    const double g = ground(cx, cy);
    for (double z = 0.0; z < 6.0; z += 0.1)
      for (int a = 0; a < 12; ++a)
        pts.emplace_back(cx + 0.3 * std::cos(a * M_PI / 6), cy + 0.3 * std::sin(a * M_PI / 6),
                         g + z);
  }
  return pts;
}

void expectStartGoalConstraints(const GeneratedMap& m, const MapGenParams& params) {
  const Vec3 s = m.start.pos, g = m.goal.pos;
  const Box box{params.box.origin, params.box.origin + params.box.size};
  for (const Vec3& p : {s, g}) {
    EXPECT_TRUE(box.contains(p));
    EXPECT_GE(p.z() - box.lo.z(), params.start_goal.z[0] - 1e-9);
    EXPECT_LE(p.z() - box.lo.z(), params.start_goal.z[1] + 1e-9);
    double dmin = INFINITY;  // brute force over the obstacle points
    for (const Vec3& o : m.points) dmin = std::min(dmin, (o - p).norm());
    EXPECT_GE(dmin, params.start_goal.min_clearance - 1e-6);
  }
  EXPECT_GE((s - g).norm(), params.start_goal.min_separation_ratio * params.box.size.x());
  auto grid = VoxelGrid::create(params.box).value;
  grid.insertPoints(m.points);
  const VoxelGrid inflated = grid.inflated(params.feasibility.inflation());
  EXPECT_FALSE(inflated.pointCollides(s));
  EXPECT_FALSE(inflated.pointCollides(g));
  EXPECT_TRUE(gridReachable(inflated, s, g, params.feasibility.goal_tolerance));
}
}  // namespace

TEST(MapGen, TypesAndUnknownName) {
  EXPECT_EQ(mapTypes(), (std::vector<std::string>{"maze", "obstacles", "real"}));
  auto r = generateMap("forest", 1, MapGenParams());
  EXPECT_EQ(r.status, Status::kUnknownName);
  EXPECT_NE(r.message.find("maze, obstacles, real"), std::string::npos) << r.message;
}

TEST(MapGen, DeterministicBySeed) {
  MapGenParams params;
  params.obstacles.total_occupancy = {0.05, 0.12};
  const std::vector<Vec3> cloud = terrain(1);
  for (const std::string type : {"maze", "obstacles", "real"}) {
    const std::vector<Vec3>* c = type == "real" ? &cloud : nullptr;
    auto a = generateMap(type, 42, params, c), b = generateMap(type, 42, params, c);
    auto d = generateMap(type, 43, params, c);
    ASSERT_TRUE(a.ok() && b.ok() && d.ok()) << a.message << b.message << d.message;
    EXPECT_TRUE(samePoints(a.value.points, b.value.points)) << type;
    EXPECT_EQ(a.value.start.pos, b.value.start.pos);
    EXPECT_EQ(a.value.goal.pos, b.value.goal.pos);
    EXPECT_EQ(a.value.attempts, b.value.attempts);
    EXPECT_EQ(a.value.info, b.value.info);
    EXPECT_FALSE(samePoints(a.value.points, d.value.points)) << type;
    EXPECT_EQ(a.value.seed, 42u);
    EXPECT_EQ(a.value.type, type);
    EXPECT_EQ(a.value.params_yaml, toYaml(params));
  }
}

TEST(MapGen, ObstacleStartGoalConstraints) {
  MapGenParams params;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    auto r = generateMap("obstacles", seed, params);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_GE(r.value.attempts, 1);
    EXPECT_EQ(r.stats.at("attempts"), r.value.attempts);
    expectStartGoalConstraints(r.value, params);
  }
}

TEST(Feasibility, FullHeightWallBlocksOpenSpacePasses) {
  VoxelGrid g = makeGrid(Vec3(-10, -5, 0), Vec3(20, 10, 5));
  const Vec3 s(-8, 0, 2), goal(8, 0, 2);
  EXPECT_TRUE(gridReachable(g, s, goal, 1.0));
  EXPECT_FALSE(gridReachable(g, Vec3(-11, 0, 2), goal, 1.0));  // start out of the box
  for (int k = 0; k < 50; ++k)
    for (int j = 0; j < 100; ++j) g.setOccupied(Vec3i(100, j, k));
  EXPECT_FALSE(gridReachable(g, s, goal, 1.0));
  EXPECT_FALSE(gridReachable(g, s, goal, 7.9));  // the goal region stops short of the wall
  EXPECT_TRUE(gridReachable(g, s, goal, 8.2));   // ... and now reaches this side
  g.setOccupied(Vec3i(100, 50, 20), false);      // a one-voxel hole is a passage
  EXPECT_TRUE(gridReachable(g, s, goal, 1.0));
  g.setOccupied(g.toIndex(s));
  EXPECT_FALSE(gridReachable(g, s, goal, 1.0));  // start occupied
}

TEST(Feasibility, NoDiagonalSqueeze) {
  // A wall of voxels touching only at edges (i + j = 4): a naive 26-connected search slips
  // through diagonally, the strict rule (and the 6-connected fill) does not.
  VoxelGrid g = makeGrid(Vec3::Zero(), Vec3(0.5, 0.5, 0.1));
  for (int i = 0; i < 5; ++i) g.setOccupied(Vec3i(i, 4 - i, 0));
  const Vec3i s(0, 0, 0), goal(4, 4, 0);
  EXPECT_TRUE(bruteReachable26(g, s, goal, false));
  EXPECT_FALSE(bruteReachable26(g, s, goal, true));
  EXPECT_FALSE(gridReachable(g, g.center(s), g.center(goal), 0.0));
}

TEST(Feasibility, MatchesLiteral26ConnectedSearch) {
  Rng rng(9);
  int reachable = 0;
  for (int trial = 0; trial < 300; ++trial) {
    VoxelGrid g = makeGrid(Vec3::Zero(), Vec3(0.7, 0.6, 0.5));
    const double density = rng.uniform(0.2, 0.5);
    for (int64_t i = 0; i < g.numVoxels(); ++i)
      if (rng.bernoulli(density)) g.setOccupied(g.unlinear(i));
    const Vec3i s = g.unlinear(rng.integer(0, g.numVoxels() - 1));
    const Vec3i goal = g.unlinear(rng.integer(0, g.numVoxels() - 1));
    if (g.occupied(goal)) continue;
    const bool expected = bruteReachable26(g, s, goal, true);
    EXPECT_EQ(gridReachable(g, g.center(s), g.center(goal), 0.0), expected) << trial;
    reachable += expected;
  }
  EXPECT_GT(reachable, 20);  // both outcomes exercised
  EXPECT_LT(reachable, 280);
}

TEST(Feasibility, TruncatedDistanceFieldIsExactUpToTheCap) {
  VoxelGrid g = makeGrid(Vec3(-1, 0, 0.3), Vec3(3.1, 2.3, 1.7));
  Rng rng(4);
  for (int n = 0; n < 25; ++n) g.setOccupied(g.unlinear(rng.integer(0, g.numVoxels() - 1)));
  const std::vector<float> full = g.distanceField();
  for (double cap : {0.0, 0.25, 0.5, 0.6, 1.37}) {
    const std::vector<float> t = truncatedDistanceField(g, cap);
    ASSERT_EQ(t.size(), full.size());
    int64_t exact = 0;
    for (size_t i = 0; i < t.size(); ++i) {
      if (full[i] <= cap + 1e-6) {
        ASSERT_EQ(t[i], full[i]) << "cap " << cap << " voxel " << i;  // bit-identical
        ++exact;
      } else {
        ASSERT_TRUE(std::isinf(t[i]) || t[i] == full[i]) << "cap " << cap << " voxel " << i;
      }
    }
    EXPECT_GT(exact, 0);
  }
  // Empty grid: all +inf, like the full transform.
  const VoxelGrid empty = makeGrid(Vec3::Zero(), Vec3(1, 1, 1));
  for (float d : truncatedDistanceField(empty, 0.5)) EXPECT_TRUE(std::isinf(d));
  // Caps beyond 100 voxels fall back to the full transform.
  EXPECT_EQ(truncatedDistanceField(g, 20.0), full);
}

TEST(Feasibility, InflationFromDistanceMatchesVoxelGrid) {
  VoxelGrid g = makeGrid(Vec3::Zero(), Vec3(3, 2, 2));
  Rng rng(4);
  for (int n = 0; n < 40; ++n) g.setOccupied(g.unlinear(rng.integer(0, g.numVoxels() - 1)));
  for (double r : {0.0, 0.3, 0.5, 0.55}) {
    const VoxelGrid b = g.inflated(r);
    EXPECT_EQ(g.inflated(r, g.distanceField()).data(), b.data()) << r;
    EXPECT_EQ(g.inflated(r, truncatedDistanceField(g, r)).data(), b.data()) << r;
  }
}

TEST(Feasibility, FilterRejectsWallAcrossAndAcceptsADoor) {
  // A "real" cloud that is a full-height wall across x = 0. Start and goal are >= 14 m apart
  // inside a 19 x 9 x 4 m region, so they always lie on opposite sides: every attempt fails.
  MapGenParams params;
  params.real.min_points = 10;
  params.feasibility.max_attempts = 4;
  std::vector<Vec3> wall;
  for (double y = -4.95; y < 5.0; y += 0.1)
    for (double z = 0.05; z < 5.0; z += 0.1) wall.emplace_back(0.05, y, z);
  // Corners pin the cloud extent to the box so the window is the box itself.
  wall.emplace_back(-10, -5, 0);
  wall.emplace_back(9.99, 4.99, 0);
  auto r = generateMap("real", 1, params, &wall);
  EXPECT_EQ(r.status, Status::kNoSolution);
  EXPECT_NE(r.message.find("not reachable"), std::string::npos) << r.message;
  EXPECT_EQ(r.stats.at("attempts"), 4);
  // Cut a 2 m wide door: now feasible.
  std::vector<Vec3> door;
  for (const Vec3& p : wall)
    if (!(std::abs(p.y()) < 1.0)) door.push_back(p);
  r = generateMap("real", 1, params, &door);
  ASSERT_TRUE(r.ok()) << r.message;
  expectStartGoalConstraints(r.value, params);
}

TEST(Feasibility, PredicateHookAndDerivedSeeds) {
  MapGenParams params;
  params.obstacles.total_occupancy = {0.05, 0.05};
  params.feasibility.max_attempts = 5;
  int calls = 0;
  MapGenHooks hooks;
  hooks.feasible = [&](const VoxelGrid&, const Vec3&, const Vec3&) { return ++calls == 3; };
  auto r = generateMap("obstacles", 5, params, nullptr, hooks);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(r.value.attempts, 3);
  // The accepted attempt's seed is the third child seed of Rng(seed).
  Rng master(5);
  master.childSeed();
  master.childSeed();
  EXPECT_EQ(r.value.attempt_seed, master.childSeed());
  hooks.feasible = [](const VoxelGrid&, const Vec3&, const Vec3&) { return false; };
  r = generateMap("obstacles", 5, params, nullptr, hooks);
  EXPECT_EQ(r.status, Status::kNoSolution);
  EXPECT_EQ(r.stats.at("attempts"), 5);
  params.feasibility.enabled = false;
  EXPECT_TRUE(generateMap("obstacles", 5, params, nullptr, hooks).ok());
}

TEST(RealMap, CropsShiftsAndPutsTheGroundAtTheBottom) {
  const std::vector<Vec3> cloud = terrain(2);
  RealMapParams params;
  params.sample_window = false;
  params.window_xy = {10.0, 20.0};
  const GridSpec box;
  Rng rng(1);
  auto r = cropRealMap(cloud, params, box, 0.1, rng);
  ASSERT_TRUE(r.ok()) << r.message;
  const auto& info = r.value.info;
  EXPECT_EQ(info.at("window_x"), 10.0);
  EXPECT_EQ(info.at("window_y"), 20.0);
  // Ground z over the footprint is 3 + 0.05 x + 0.5 sin(y/5) in [3.0, 4.5]; the 2% quantile
  // sits near its low end.
  EXPECT_GT(info.at("ground_z"), 3.0);
  EXPECT_LT(info.at("ground_z"), 3.6);
  const VoxelGrid g = [&] {
    auto grid = VoxelGrid::create(box).value;
    EXPECT_EQ(grid.insertPoints(r.value.points).outside, 0);
    return grid;
  }();
  EXPECT_EQ(g.countOccupied(), static_cast<int64_t>(r.value.points.size()));  // downsampled
  // The ground point of cloud (12, 22) lands at box origin + (2, 2, ground - window_z): some
  // output voxel centre is within half a voxel diagonal of it.
  const Vec3 expected(-10 + 2.0, -5 + 2.0,
                      3.0 + 0.05 * 12 + 0.5 * std::sin(22.0 / 5.0) - info.at("window_z"));
  double nearest = INFINITY;
  for (const Vec3& p : r.value.points) nearest = std::min(nearest, (p - expected).norm());
  EXPECT_LE(nearest, 0.0866 + 1e-6);
  double zmin = INFINITY;
  for (const Vec3& p : r.value.points) zmin = std::min(zmin, p.z());
  EXPECT_LT(zmin, 0.1);  // ground at the bottom (below the 2% quantile, points are cut)

  params.downsample = false;
  Rng rng2(1);
  auto raw = cropRealMap(cloud, params, box, 0.1, rng2);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(static_cast<double>(raw.value.points.size()), raw.value.info.at("window_points"));
  EXPECT_GT(raw.value.points.size(), r.value.points.size());
}

TEST(RealMap, SampledWindowsSkipEmptyRegionsAndFailWhenAllAreEmpty) {
  // Terrain only on x in [0, 25]; a lone point at x = 400 stretches the extent, so most
  // sampled windows are empty and must be rejected.
  std::vector<Vec3> cloud = terrain(3, 0.0, 25.0);
  cloud.emplace_back(400.0, 30.0, 3.0);
  cloud.emplace_back(NAN, 0.0, 0.0);  // ignored
  RealMapParams params;
  params.max_window_attempts = 200;
  int retried = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Rng rng(seed);
    auto r = cropRealMap(cloud, params, GridSpec(), 0.1, rng);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT(r.value.info.at("window_x"), 25.0);
    EXPECT_GE(r.value.info.at("window_points"), params.min_points);
    retried += r.value.info.at("window_attempts") > 1 ? 1 : 0;
  }
  EXPECT_GT(retried, 5);
  std::vector<Vec3> sparse;
  for (int i = 0; i < 50; ++i) sparse.emplace_back(i * 7.0, i * 3.0, 0.0);
  params.max_window_attempts = 20;
  Rng rng(1);
  EXPECT_EQ(cropRealMap(sparse, params, GridSpec(), 0.1, rng).status, Status::kNoSolution);
  EXPECT_EQ(cropRealMap({}, params, GridSpec(), 0.1, rng).status, Status::kInvalidInput);
}

TEST(RealMap, NarrowCloudIsCentred) {
  std::vector<Vec3> cloud;  // 8 x 6 m room, floor at z = 1
  for (int i = 0; i < 80; ++i)
    for (int j = 0; j < 60; ++j) cloud.emplace_back(0.1 * i, 0.1 * j, 1.0);
  RealMapParams params;
  Rng rng(1);
  auto r = cropRealMap(cloud, params, GridSpec(), 0.1, rng);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.value.info.at("window_x"), -6.05, 1e-9);  // 3.95 - 10: extent 7.9 centred
  EXPECT_NEAR(r.value.info.at("window_y"), -2.05, 1e-9);
  EXPECT_NEAR(r.value.info.at("ground_z"), 1.0, 1e-12);
}

TEST(RealMap, GenerateMapUsesLoaderOrPreloadedCloud) {
  const std::vector<Vec3> cloud = terrain(4);
  MapGenParams params;
  auto direct = generateMap("real", 9, params, &cloud);
  ASSERT_TRUE(direct.ok()) << direct.message;
  expectStartGoalConstraints(direct.value, params);
  EXPECT_EQ(direct.value.type, "real");

  params.real.cloud = "synthetic.pcd";
  EXPECT_EQ(generateMap("real", 9, params).status, Status::kInvalidInput);  // no loader
  MapGenHooks hooks;
  std::string asked;
  hooks.loader = [&](const std::string& path) {
    asked = path;
    return Result<std::vector<Vec3>>::success(cloud);
  };
  auto loaded = generateMap("real", 9, params, nullptr, hooks);
  ASSERT_TRUE(loaded.ok()) << loaded.message;
  EXPECT_EQ(asked, "synthetic.pcd");
  EXPECT_TRUE(samePoints(loaded.value.points, direct.value.points));
  hooks.loader = [](const std::string&) {
    return Result<std::vector<Vec3>>::failure(Status::kIoError, "cannot open");
  };
  EXPECT_EQ(generateMap("real", 9, params, nullptr, hooks).status, Status::kIoError);
  params.real.cloud = "";
  EXPECT_EQ(generateMap("real", 9, params).status, Status::kInvalidInput);
}

TEST(MapGen, BadInputGivesStatusAndMessage) {
  MapGenParams params;
  params.maze.p = 1.5;
  auto r = generateMap("maze", 1, params);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("[0, 1]"), std::string::npos) << r.message;
  params = MapGenParams();
  params.box.size = Vec3(20, -10, 5);
  r = generateMap("obstacles", 1, params);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("size"), std::string::npos) << r.message;
  params = MapGenParams();
  params.point_spacing = 0.0;
  r = generateMap("maze", 1, params);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("point_spacing"), std::string::npos) << r.message;
  params = MapGenParams();
  params.feasibility.max_attempts = 0;
  EXPECT_EQ(generateMap("maze", 1, params).status, Status::kInvalidInput);
  params = MapGenParams();
  params.start_goal.z = {6.0, 7.0};  // above the 5 m box
  EXPECT_EQ(generateMap("obstacles", 1, params).status, Status::kInvalidInput);
  params = MapGenParams();
  params.box.resolution = 0.0;
  EXPECT_EQ(generateMap("maze", 1, params).status, Status::kInvalidInput);
}

TEST(MapGen, ConfigFileMirrorsTheParameters) {
  const std::string path = std::string(QP_SOURCE_DIR) + "/config/mapgen.yaml";
  auto loaded = loadYamlFile<MapGenParams>(path, "");
  ASSERT_TRUE(loaded.ok()) << loaded.message;
  EXPECT_EQ(toYaml(loaded.value), toYaml(MapGenParams()));  // the file states the defaults
  // Every parameter appears in the file (missing keys would silently keep defaults).
  const YAML::Node root = YAML::LoadFile(path);
  for (const ParamInfo& info : describeParams(MapGenParams())) {
    YAML::Node node = YAML::Clone(root);
    std::string rest = info.name;
    bool found = true;
    while (found) {
      const size_t dot = rest.find('.');
      node = node[rest.substr(0, dot)];
      if (!node) found = false;
      if (dot == std::string::npos) break;
      rest = rest.substr(dot + 1);
    }
    EXPECT_TRUE(found) << info.name << " missing from config/mapgen.yaml";
  }
  // Every key of the file has a unit comment.
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const size_t colon = line.find(':');
    if (line.empty() || line[0] == '#' || colon == std::string::npos) continue;
    const std::string value = line.substr(colon + 1, line.find('#') - colon - 1);
    if (value.find_first_not_of(' ') == std::string::npos) continue;  // section header
    EXPECT_NE(line.find("# ["), std::string::npos) << "no unit comment: " << line;
  }
  // params_yaml round-trips.
  MapGenParams back;
  std::string err;
  ASSERT_TRUE(readYaml(YAML::Load(toYaml(MapGenParams())), &back, &err)) << err;
  EXPECT_EQ(toYaml(back), toYaml(MapGenParams()));
}
