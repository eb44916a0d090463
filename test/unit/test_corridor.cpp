// Safe flight corridor: LP helper, ellipsoid decomposition guarantees, edge cases.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "../../bench/bench_maps.h"
#include "quadplan/core/rng.h"
#include "quadplan/corridor/ellipsoid_decomposition.h"
#include "quadplan/corridor/polytope_utils.h"
#include "quadplan/frontend/frontend.h"
#include "quadplan/frontend/time_parametrization.h"
#include "episode_test_util.h"
#include "test_util.h"

using namespace quadplan;

namespace {
Box box(const Vec3& lo, const Vec3& hi) { return Box{lo, hi}; }

VoxelGrid emptyMap(const Vec3& size, double res = 0.1, const Vec3& origin = Vec3::Zero()) {
  GridSpec s;
  s.origin = origin;
  s.size = size;
  s.resolution = res;
  return VoxelGrid::create(s).value;
}

// Brute force: no occupied voxel centre strictly inside any polytope (centres on a face count
// as inside too: violation must be > 0).
int occupiedCentresInside(const Corridor& c, const VoxelGrid& map) {
  int bad = 0;
  for (int64_t i = 0; i < map.numVoxels(); ++i) {
    if (!map.occupiedLinear(i)) continue;
    const Vec3 q = map.center(map.unlinear(i));
    for (const Polytope& P : c.polytopes) {
      bool inside = true;
      for (int f = 0; f < P.numFaces() && inside; ++f) inside = P.A.row(f).dot(q) - P.b(f) <= 0.0;
      if (inside) ++bad;
    }
  }
  return bad;
}

// Checks every guarantee of ellipsoid_decomposition.h for a timed path.
void checkCorridor(const Corridor& c, const Path& timed, const VoxelGrid& map, double min_overlap) {
  ASSERT_GE(c.size(), 1u);
  ASSERT_EQ(c.time_windows.size(), c.size());
  EXPECT_EQ(c.time_windows.front().first, timed.times.front());
  EXPECT_EQ(c.time_windows.back().second, timed.times.back());
  for (size_t k = 0; k < c.size(); ++k) {
    const auto [t0, t1] = c.time_windows[k];
    EXPECT_LE(t0, t1);
    if (k + 1 < c.size()) {
      EXPECT_EQ(t1, c.time_windows[k + 1].first);
    }
  }
  // Each sample of the reference lies in the polytope of its time window; so do the switch
  // points (interpolated), which therefore lie in both neighbours.
  auto posAt = [&](double t) {
    size_t i = std::upper_bound(timed.times.begin(), timed.times.end(), t) - timed.times.begin();
    if (i == 0) return timed.positions.front();
    if (i >= timed.size()) return timed.positions.back();
    const double a = (t - timed.times[i - 1]) / (timed.times[i] - timed.times[i - 1]);
    return Vec3(timed.positions[i - 1] + a * (timed.positions[i] - timed.positions[i - 1]));
  };
  for (size_t i = 0; i < timed.size(); ++i) {
    const double t = timed.times[i];
    bool in_some = false;
    for (size_t k = 0; k < c.size(); ++k)
      if (t >= c.time_windows[k].first && t <= c.time_windows[k].second) {
        EXPECT_TRUE(c.polytopes[k].contains(timed.positions[i], 1e-7))
            << "sample " << i << " t=" << t << " polytope " << k << " violation "
            << c.polytopes[k].violation(timed.positions[i]);
        in_some = true;
      }
    EXPECT_TRUE(in_some);
  }
  for (size_t k = 0; k + 1 < c.size(); ++k) {
    const Vec3 q = posAt(c.time_windows[k].second);
    EXPECT_TRUE(c.polytopes[k].contains(q, 1e-6));
    EXPECT_TRUE(c.polytopes[k + 1].contains(q, 1e-6));
    const ChebyshevBall ball = chebyshevCenter(intersect(c.polytopes[k], c.polytopes[k + 1]));
    ASSERT_TRUE(ball.ok);
    EXPECT_GE(ball.radius, min_overlap) << "overlap " << k;
  }
  for (const Polytope& P : c.polytopes)
    for (int f = 0; f < P.numFaces(); ++f) EXPECT_NEAR(P.A.row(f).norm(), 1.0, 1e-12);
  EXPECT_EQ(occupiedCentresInside(c, map), 0);
}

Path plannedPath(std::shared_ptr<const VoxelGrid> map, const Vec3& s, const Vec3& g) {
  auto fe = frontEndRegistry().create("jps");
  Problem p;
  p.map = map;
  p.start.pos = s;
  p.goal.pos = g;
  p.goal_tolerance = 1.0;
  auto r = fe->plan(p, StopCondition());
  testing_util::requireOk(r);
  return r.value;
}

Path timed(const Path& geometric) {
  auto r = timeParametrize(geometric, DynamicLimits());
  testing_util::requireOk(r);
  return r.value;
}
}  // namespace

TEST(PolytopeUtils, ChebyshevCenterOfBoxes) {
  auto b = chebyshevCenter(Polytope::fromBox(box(Vec3(0, 0, 0), Vec3(4, 2, 1))));
  ASSERT_TRUE(b.ok);
  EXPECT_NEAR(b.radius, 0.5, 1e-12);
  EXPECT_NEAR(b.center.z(), 0.5, 1e-12);
  EXPECT_TRUE(Polytope::fromBox(box(Vec3(0.5, 0.5, 0.5), Vec3(3.5, 1.5, 0.5))).contains(b.center));
  // Overlapping boxes: the intersection [2,3] x [0,2] x [0,1].
  const Polytope a = Polytope::fromBox(box(Vec3(0, 0, 0), Vec3(3, 2, 1)));
  const Polytope c = Polytope::fromBox(box(Vec3(2, -1, -1), Vec3(6, 3, 2)));
  b = chebyshevCenter(intersect(a, c), 10.0, Vec3(5, 5, 5));  // infeasible hint is fine
  EXPECT_NEAR(b.radius, 0.5, 1e-12);
  EXPECT_NEAR(b.center.x(), 2.5, 1e-12);
  // Touching (shared face) and disjoint: no interior.
  const Polytope d = Polytope::fromBox(box(Vec3(3, 0, 0), Vec3(4, 2, 1)));
  EXPECT_LE(chebyshevCenter(intersect(a, d)).radius, 1e-12);
  const Polytope e = Polytope::fromBox(box(Vec3(3.5, 0, 0), Vec3(4, 2, 1)));
  EXPECT_LT(chebyshevCenter(intersect(a, e)).radius, -0.1);
  // Unbounded (one half-space): the cap.
  Polytope h;
  h.addHalfspace(Vec3(0, 0, 1), 0.0);
  EXPECT_NEAR(chebyshevCenter(h, 7.0).radius, 7.0, 1e-12);
}

TEST(PolytopeUtils, ChebyshevCenterBeatsSampling) {
  Rng rng(2);
  for (int it = 0; it < 50; ++it) {
    Polytope P = Polytope::fromBox(box(Vec3(-1, -1, -1), Vec3(1, 1, 1)));
    for (int f = 0; f < 8; ++f) {
      Vec3 n(rng.normal(), rng.normal(), rng.normal());
      P.addHalfspace(n, rng.uniform(0.1, 1.0) * n.norm());
    }
    const ChebyshevBall b = chebyshevCenter(P);
    ASSERT_TRUE(b.ok);
    EXPECT_NEAR(b.radius, -P.violation(b.center), 1e-12);
    double best = -1e9;
    for (int s = 0; s < 2000; ++s) {
      const Vec3 q(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      best = std::max(best, -P.violation(q));
    }
    EXPECT_GE(b.radius, best - 1e-9);
  }
}

TEST(PolytopeUtils, ClipSegment) {
  const Polytope P = Polytope::fromBox(box(Vec3(0, 0, 0), Vec3(1, 1, 1)));
  double t0, t1;
  ASSERT_TRUE(clipSegment(P, Vec3(-1, 0.5, 0.5), Vec3(3, 0.5, 0.5), &t0, &t1, 0.0));
  EXPECT_NEAR(t0, 0.25, 1e-12);
  EXPECT_NEAR(t1, 0.5, 1e-12);
  EXPECT_FALSE(clipSegment(P, Vec3(-1, 2, 0.5), Vec3(3, 2, 0.5), &t0, &t1));
}

TEST(Corridor, RegisteredAndConfigurable) {
  auto g = corridorRegistry().create("ellipsoid");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->name(), "ellipsoid");
  EXPECT_EQ(g->configure("{local_xy_half: 1.5, prune: false}"), "");
  EXPECT_NE(g->configure("{local_xy_half: -1}"), "");
  EXPECT_NE(g->configure("{local_xy: 1}"), "");
}

TEST(Corridor, EmptyMapIsTheLocalBox) {
  const VoxelGrid map = emptyMap(Vec3(10, 6, 4));
  EllipsoidDecomposition gen;
  Path path;
  path.positions = {Vec3(1, 1, 1), Vec3(4, 2, 1.5)};
  auto r = gen.generate(path, map, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.value.size(), 1u);
  EXPECT_TRUE(r.value.time_windows.empty());  // untimed input
  const Polytope& P = r.value.polytopes[0];
  EXPECT_EQ(P.numFaces(), 6);
  // Local box: [1-2, 4+2] x [1-2, 2+2] x [1-1, 1.5+1] clipped to the map [0,10]x[0,6]x[0,4]
  // shrunk by map_margin.
  const double m = EllipsoidDecompositionParams().map_margin;
  EXPECT_TRUE(P.contains(Vec3(m, m, m)));
  EXPECT_FALSE(P.contains(Vec3(0.5 * m, m, m)));
  EXPECT_TRUE(P.contains(Vec3(6, 4, 2.5)));
  EXPECT_FALSE(P.contains(Vec3(6.01, 3, 1)));
  EXPECT_FALSE(P.contains(Vec3(3, 3, 2.51)));
  EXPECT_EQ(r.stats["obstacles"], 0.0);
}

TEST(Corridor, SinglePointPath) {
  VoxelGrid map = emptyMap(Vec3(4, 4, 2));
  for (int j = 0; j < 40; ++j)
    for (int k = 0; k < 20; ++k) map.setOccupied(Vec3i(25, j, k));  // wall at x = 2.5
  EllipsoidDecomposition gen;
  Path path;
  path.positions = {Vec3(2.0, 2.0, 1.0)};
  path.times = {3.0};
  path.velocities = {Vec3::Zero()};
  path.accelerations = {Vec3::Zero()};
  auto r = gen.generate(path, map, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.value.size(), 1u);
  EXPECT_TRUE(r.value.polytopes[0].contains(path.positions[0]));
  EXPECT_GT(-r.value.polytopes[0].violation(path.positions[0]), 0.2);  // not degenerate
  EXPECT_EQ(r.value.time_windows[0], std::make_pair(3.0, 3.0));
  EXPECT_EQ(occupiedCentresInside(r.value, map), 0);
}

TEST(Corridor, PathTouchingTheMapBorder) {
  VoxelGrid map = emptyMap(Vec3(8, 4, 2));
  for (int i = 30; i < 50; ++i)
    for (int k = 0; k < 20; ++k)
      for (int j = 8; j < 40; ++j) map.setOccupied(Vec3i(i, j, k));  // block, gap along y = 0
  EllipsoidDecomposition gen;
  Path path;
  // Along the lower y face (y = 0 is inside the box) and the lowest voxel layer.
  path.positions = {Vec3(0.5, 0.0, 0.0), Vec3(2.0, 0.05, 0.05), Vec3(6.0, 0.05, 0.05),
                    Vec3(7.5, 1.0, 1.0)};
  const Path t = timed(path);
  auto r = gen.generate(t, map, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  checkCorridor(r.value, t, map, gen.params().min_overlap_radius);
}

TEST(Corridor, RejectsBadPaths) {
  VoxelGrid map = emptyMap(Vec3(4, 4, 2));
  map.setOccupied(Vec3i(20, 20, 10));
  EllipsoidDecomposition gen;
  EXPECT_EQ(gen.generate(Path(), map, StopCondition()).status, Status::kInvalidInput);
  Path out;
  out.positions = {Vec3(1, 1, 1), Vec3(5, 1, 1)};
  EXPECT_EQ(gen.generate(out, map, StopCondition()).status, Status::kOutOfBounds);
  Path hit;
  hit.positions = {Vec3(1, 2.05, 1.05), Vec3(3, 2.05, 1.05)};
  EXPECT_EQ(gen.generate(hit, map, StopCondition()).status, Status::kInvalidInput);
  Path nan;
  nan.positions = {Vec3(1, 1, 1), Vec3(NAN, 1, 1)};
  EXPECT_EQ(gen.generate(nan, map, StopCondition()).status, Status::kInvalidInput);
}

// Random free seed segments a -> a + d (d uniform in [-spread, spread] per axis) on a 6 x 6 x 3 m
// map with occupancy `density`: each polytope contains its seed and no occupied voxel centre.
// Returns how many seeds were tested (at most `wanted` of `attempts`).
static int checkRandomSeeds(uint64_t seed, double density, const Vec3& spread, int attempts,
                            int wanted) {
  Rng rng(seed);
  VoxelGrid map = emptyMap(Vec3(6, 6, 3));
  for (int64_t i = 0; i < map.numVoxels(); ++i)
    if (rng.bernoulli(density)) map.setOccupied(map.unlinear(i));
  const VoxelGrid infl = map.inflated(0.2);
  EllipsoidDecomposition gen;
  int tested = 0;
  for (int it = 0; it < attempts && tested < wanted; ++it) {
    const Vec3 a(rng.uniform(0.5, 5.5), rng.uniform(0.5, 5.5), rng.uniform(0.5, 2.5));
    const Vec3 b = a + Vec3(rng.uniform(-spread.x(), spread.x()),
                            rng.uniform(-spread.y(), spread.y()),
                            rng.uniform(-spread.z(), spread.z()));
    if (!infl.inBounds(b) || infl.pointCollides(a) || infl.segmentCollides(a, b)) continue;
    ++tested;
    Corridor c;
    c.polytopes.push_back(gen.decomposeSegment(a, b, infl));
    EXPECT_TRUE(c.polytopes[0].contains(a, 1e-9));
    EXPECT_TRUE(c.polytopes[0].contains(b, 1e-9));
    EXPECT_EQ(occupiedCentresInside(c, infl), 0);
  }
  return tested;
}

TEST(Corridor, SegmentPolytopeContainsSeedAndNoObstacle) {
  EXPECT_GE(checkRandomSeeds(4, 0.002, Vec3(1.5, 1.5, 0.5), 200, 30), 20);
}

// Seeds almost parallel to the y-z plane (x differs by ~1e-12): plane normals with a tiny x
// component give a row's admitted x-interval bounds far outside int. The guarantees must
// hold. (The crash this guards against, found on MPL paths, is reproduced by
// `bench_stages --frontends mpl` on the generated maps, not by this synthetic case.)
TEST(Corridor, SegmentsAlmostNormalToXKeepTheGuarantees) {
  EXPECT_GE(checkRandomSeeds(11, 0.01, Vec3(1e-12, 1.5, 0.5), 4000, 200), 100);
}

TEST(Corridor, GuaranteesOnMazeMaps) {
  EllipsoidDecomposition gen;
  for (uint64_t seed : {1u, 2u, 3u}) {
    benchmaps::MazeSpec ms;
    auto map = std::make_shared<VoxelGrid>(benchmaps::buildMaze(ms, seed).inflated(0.5));
    const Path t = timed(plannedPath(map, Vec3(-9, -4, 1), Vec3(9, 4, 1)));
    auto r = gen.generate(t, *map, StopCondition());
    ASSERT_TRUE(r.ok()) << r.message;
    checkCorridor(r.value, t, *map, gen.params().min_overlap_radius);
    EXPECT_LT(r.stats["polytopes"], r.stats["polytopes_unpruned"]);
    // Unpruned corridor (no look-ahead either): same guarantees, more polytopes.
    EllipsoidDecomposition raw;
    EllipsoidDecompositionParams p;
    p.prune = false;
    raw.setParams(p);
    auto u = raw.generate(t, *map, StopCondition());
    ASSERT_TRUE(u.ok()) << u.message;
    checkCorridor(u.value, t, *map, gen.params().min_overlap_radius);
    EXPECT_GT(u.value.size(), r.value.size());
    EXPECT_EQ(u.stats["seeds_grown"], static_cast<double>(u.value.size()));
  }
}

// The look-ahead (a corner segment's polytope is not grown when its neighbours' polytopes
// already cover it and overlap) grows fewer polytopes than greedy seeding + pruning and, on
// these maze paths (as on bench_corridor's 26 product maps), ends with the same corridor.
TEST(Corridor, LookAheadGrowsFewerPolytopesForTheSameCorridor) {
  int fewer = 0;
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    benchmaps::MazeSpec ms;
    auto map = std::make_shared<VoxelGrid>(benchmaps::buildMaze(ms, seed).inflated(0.5));
    const Path t = timed(plannedPath(map, Vec3(-9, -4, 1), Vec3(9, 4, 1)));
    EllipsoidDecomposition ahead, greedy;
    greedy.setLookAhead(false);
    auto a = ahead.generate(t, *map, StopCondition());
    auto g = greedy.generate(t, *map, StopCondition());
    ASSERT_TRUE(a.ok()) << a.message;
    ASSERT_TRUE(g.ok()) << g.message;
    checkCorridor(a.value, t, *map, ahead.params().min_overlap_radius);
    EXPECT_EQ(g.stats["seeds_grown"], g.stats["polytopes_unpruned"]);
    EXPECT_LE(a.stats["seeds_grown"], g.stats["seeds_grown"]);
    fewer += a.stats["seeds_grown"] < g.stats["seeds_grown"];
    ASSERT_EQ(a.value.size(), g.value.size()) << "maze " << seed;
    for (size_t k = 0; k < a.value.size(); ++k) {
      EXPECT_TRUE(a.value.polytopes[k].A == g.value.polytopes[k].A &&
                  a.value.polytopes[k].b == g.value.polytopes[k].b)
          << "maze " << seed << " polytope " << k;
    }
    EXPECT_EQ(a.value.time_windows, g.value.time_windows) << "maze " << seed;
  }
  EXPECT_GE(fewer, 3);
}

TEST(Corridor, GuaranteesOnObstacleMaps) {
  EllipsoidDecomposition gen;
  int checked = 0;
  for (uint64_t seed = 10; seed < 40 && checked < 4; ++seed) {
    GridSpec spec;
    auto map =
        std::make_shared<VoxelGrid>(benchmaps::buildObstacles(spec, 0.08, seed).inflated(0.5));
    const Vec3 s(-9, -4, 1.5), g(9, 4, 2.5);
    if (map->pointCollides(s) || map->pointCollides(g)) continue;
    const Path t = timed(plannedPath(map, s, g));
    auto r = gen.generate(t, *map, StopCondition());
    ASSERT_TRUE(r.ok()) << r.message;
    checkCorridor(r.value, t, *map, gen.params().min_overlap_radius);
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

// The shell-by-shell gathering of decomposeSegment (ball, obstacles within twice the
// ellipsoid, then what the planes admit) must give exactly the planes of one pass over the
// whole local box: random seeds (points, short and long segments, almost axis-parallel ones)
// on random maps of several densities and on a maze, with and without voxel_margin. The
// reference also visits every row, so the skipping of rows the planes reject (before and
// after a slice's admitted rows) is held to it too: starting a slice at the previous slice's
// first admitted row, or stopping at the first rejected row before any was admitted, fails.
TEST(Corridor, ShellGatheringGivesTheSinglePassPlanes) {
  int compared = 0, segments = 0, fewer = 0;
  auto compare = [&](const EllipsoidDecomposition& gen, const Vec3& a, const Vec3& b,
                     const VoxelGrid& map) {
    int n_shells = 0, n_single = 0;
    const Polytope s = gen.decomposeSegment(a, b, map, &n_shells, true);
    const Polytope r = gen.decomposeSegment(a, b, map, &n_single, false);
    ASSERT_EQ(s.numFaces(), r.numFaces()) << a.transpose() << " -> " << b.transpose();
    EXPECT_TRUE(s.A == r.A && s.b == r.b) << a.transpose() << " -> " << b.transpose();
    EXPECT_LE(n_shells, n_single);
    // Point seeds take one pass (their ball is the largest free one, found from all points).
    if ((b - a).norm() > 1e-9) {
      ++segments;
      fewer += n_shells < n_single;
    }
    ++compared;
  };
  for (bool voxel_margin : {false, true}) {
    EllipsoidDecomposition gen;
    EllipsoidDecompositionParams p;
    p.voxel_margin = voxel_margin;
    gen.setParams(p);
    Rng rng(voxel_margin ? 21 : 20);
    for (double density : {0.002, 0.02, 0.1}) {
      VoxelGrid map = emptyMap(Vec3(6, 6, 3));
      for (int64_t i = 0; i < map.numVoxels(); ++i)
        if (rng.bernoulli(density)) map.setOccupied(map.unlinear(i));
      const VoxelGrid infl = map.inflated(density > 0.05 ? 0.0 : 0.2);
      for (int it = 0, tested = 0; it < 600 && tested < 25; ++it) {
        const Vec3 a(rng.uniform(0.2, 5.8), rng.uniform(0.2, 5.8), rng.uniform(0.2, 2.8));
        const int kind = it % 4;
        const Vec3 d = kind == 0   ? Vec3::Zero()
                       : kind == 1 ? Vec3(1e-12, rng.uniform(-1.5, 1.5), rng.uniform(-0.5, 0.5))
                                   : Vec3(rng.uniform(-4, 4), rng.uniform(-4, 4),
                                          rng.uniform(-1, 1)) * (kind == 2 ? 0.2 : 1.0);
        const Vec3 b = a + d;
        if (!infl.inBounds(b) || infl.pointCollides(a) || infl.segmentCollides(a, b)) continue;
        ++tested;
        compare(gen, a, b, infl);
      }
    }
    benchmaps::MazeSpec ms;
    const VoxelGrid maze = benchmaps::buildMaze(ms, 2).inflated(0.5);
    const Path path = plannedPath(std::make_shared<VoxelGrid>(maze), Vec3(-9, -4, 1),
                                  Vec3(9, 4, 1));
    for (size_t i = 0; i + 1 < path.size(); ++i)
      compare(gen, path.positions[i], path.positions[i + 1], maze);
  }
  EXPECT_GE(compared, 150);
  EXPECT_GE(fewer, segments / 2);  // the shells do skip part of the box
}

// Kinodynamic references (MPL, SST) are hundreds of closely spaced samples along curves. The
// corridor seeds from the polyline of chords within seed_tolerance of them (free on the
// inflated map), so it grows far fewer, longer polytopes than from every sample, and the
// reference stays within seed_tolerance of the corridor. On main every non-collinear sample
// was a seed (maze maps: 225 / 604 seeds after MPL / SST, 18 / 24 polytopes).
TEST(Corridor, KinodynamicReferencesSeedFromChords) {
  PipelineConfig simplified, every_sample;
  every_sample.planner_yaml["ellipsoid"] = "{seed_tolerance: 0}";
  const double tol = EllipsoidDecompositionParams().seed_tolerance;
  ASSERT_GT(tol, 0.0);
  double polys_simplified = 0, polys_every = 0;
  int compared = 0;
  for (const char* fe : {"mpl", "sst"})
    for (uint64_t seed : {1u, 2u}) {
      const EpisodeResult a =
          testing_util::episodeOnGeneratedMap("maze", seed, fe, "gcopter", simplified);
      const EpisodeResult b =
          testing_util::episodeOnGeneratedMap("maze", seed, fe, "gcopter", every_sample);
      if (a.stages.count("backend") == 0 || b.stages.count("backend") == 0) continue;
      ++compared;
      const Path& ref = a.path;
      ASSERT_EQ(b.path.positions, ref.positions) << fe << " " << seed;  // same reference
      auto& cs = a.stages.at("corridor").stats;
      EXPECT_GT(cs.at("seeds"), 1.0);
      EXPECT_LE(4.0 * cs.at("seeds"), static_cast<double>(ref.size())) << fe << " " << seed;
      polys_simplified += static_cast<double>(a.corridor.size());
      polys_every += static_cast<double>(b.corridor.size());
      // Windows still partition the reference's time span.
      const Corridor& c = a.corridor;
      ASSERT_EQ(c.time_windows.size(), c.size());
      EXPECT_EQ(c.time_windows.front().first, ref.times.front());
      EXPECT_EQ(c.time_windows.back().second, ref.times.back());
      for (size_t k = 0; k + 1 < c.size(); ++k) {
        EXPECT_LE(c.time_windows[k].first, c.time_windows[k].second);
        EXPECT_EQ(c.time_windows[k].second, c.time_windows[k + 1].first);
      }
      // Every reference sample is within seed_tolerance of some polytope (of the chord point
      // it was replaced by), and the corridor's start / goal are in the end polytopes.
      for (size_t i = 0; i < ref.size(); ++i) {
        double v = INFINITY;
        for (const Polytope& P : c.polytopes) v = std::min(v, P.violation(ref.positions[i]));
        EXPECT_LE(v, tol + 1e-9) << fe << " " << seed << " sample " << i;
      }
      EXPECT_TRUE(c.polytopes.front().contains(ref.positions.front(), 1e-9));
      EXPECT_TRUE(c.polytopes.back().contains(ref.positions.back(), 1e-9));
      EXPECT_TRUE(a.success()) << fe << " " << seed << ": " << a.status;
      if (a.success()) {
        EXPECT_TRUE(a.check && a.check->ok);
        EXPECT_TRUE(a.verify && a.verify->ok);
      }
    }
  ASSERT_GE(compared, 2);
  EXPECT_LT(polys_simplified, 0.85 * polys_every);
}
