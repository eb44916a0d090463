// JPS: pruning rules direction by direction, filters, and equality with A* on random maps.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "../../bench/bench_maps.h"
#include "quadplan/core/rng.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/frontend/astar.h"
#include "quadplan/frontend/jps.h"
#include "quadplan/map/path_utils.h"
#include "quadplan/mapgen/mapgen.h"
#include "test_util.h"

using namespace quadplan;
using jps::cellBit;

namespace {

// Signed axis permutation: out(perm[i]) = sign[i] * in(i).
struct Sym {
  std::array<int, 3> perm;
  std::array<int, 3> sign;
  Vec3i apply(const Vec3i& v) const {
    Vec3i o;
    for (int i = 0; i < 3; ++i) o(perm[i]) = sign[i] * v(i);
    return o;
  }
  uint32_t applyMask(uint32_t m) const {
    uint32_t o = 0;
    for (int b = 0; b < 27; ++b)
      if (m & (1u << b)) o |= 1u << cellBit(apply(jps::bitOffset(b)));
    return o;
  }
};

std::vector<Sym> allSymmetries() {
  std::vector<Sym> out;
  std::array<int, 3> p = {0, 1, 2};
  do {
    for (int s = 0; s < 8; ++s)
      out.push_back({p, {s & 1 ? -1 : 1, s & 2 ? -1 : 1, s & 4 ? -1 : 1}});
  } while (std::next_permutation(p.begin(), p.end()));
  return out;
}

uint32_t maskOf(std::initializer_list<Vec3i> cells) {
  uint32_t m = 0;
  for (const Vec3i& c : cells) m |= 1u << cellBit(c);
  return m;
}

// Voxels that are free whenever the centre was reached by d: the parent and its move's needs.
uint32_t knownFree(const Vec3i& d) {
  uint32_t m = 1u << cellBit(-d);
  const uint32_t req = jps::moveRequirement(d);  // relative to the parent
  for (int b = 0; b < 27; ++b)
    if (req & (1u << b)) m |= 1u << cellBit(jps::bitOffset(b) - d);
  return m & ~(1u << 13);
}

std::vector<Vec3i> allDirections() {
  std::vector<Vec3i> out;
  for (int b = 0; b < 27; ++b)
    if (b != 13) out.push_back(jps::bitOffset(b));
  return out;
}

// Checks a hand-derived case (canonical direction d) in all 48 symmetric images, which covers
// every direction of the same class.
void expectForcedEverywhere(const Vec3i& d, std::initializer_list<Vec3i> blocked,
                            std::initializer_list<Vec3i> forced) {
  const uint32_t bm = maskOf(blocked), fm = maskOf(forced);
  for (const Sym& s : allSymmetries()) {
    const Vec3i sd = s.apply(d);
    EXPECT_EQ(jps::forcedSuccessors(sd, s.applyMask(bm)), s.applyMask(fm))
        << "d=" << sd.transpose() << " (canonical " << d.transpose() << ")";
  }
}

VoxelGrid makeGrid(const Vec3& size, double res, const Vec3& origin = Vec3::Zero()) {
  GridSpec s;
  s.origin = origin;
  s.size = size;
  s.resolution = res;
  auto g = VoxelGrid::create(s);
  testing_util::requireOk(g);
  return g.value;
}

Problem makeProblem(const VoxelGrid& g, const Vec3& start, const Vec3& goal, double tol) {
  Problem p;
  p.map = std::make_shared<VoxelGrid>(g);
  p.start.pos = start;
  p.goal.pos = goal;
  p.goal_tolerance = tol;
  return p;
}

// Centres of the free voxels of g (start and goal candidates of the random-map tests).
std::vector<Vec3> freeCentres(const VoxelGrid& g) {
  std::vector<Vec3> free;
  for (int64_t i = 0; i < g.numVoxels(); ++i)
    if (!g.occupiedLinear(i)) free.push_back(g.center(g.unlinear(i)));
  return free;
}

// A wall across axis `ax` at voxel index `pos`, each voxel left open with probability
// `hole` (long straight jumps and forced neighbours far along a row).
void wallWithHoles(VoxelGrid* g, int ax, int pos, double hole, Rng* rng) {
  for (int64_t i = 0; i < g->numVoxels(); ++i) {
    const Vec3i q = g->unlinear(i);
    if (q(ax) == pos && !rng->bernoulli(hole)) g->setOccupied(q);
  }
}

}  // namespace

TEST(JpsRules, MoveRequirementIsTheNoSqueezeRule) {
  for (const Vec3i& e : allDirections()) {
    const uint32_t req = jps::moveRequirement(e);
    const int rank = (e.array() != 0).count();
    EXPECT_EQ(__builtin_popcount(req), (1 << rank) - 1) << e.transpose();
    EXPECT_TRUE(req & (1u << cellBit(e)));
    EXPECT_FALSE(req & (1u << 13));
  }
  EXPECT_EQ(jps::moveRequirement(Vec3i(1, 1, 0)),
            maskOf({Vec3i(1, 0, 0), Vec3i(0, 1, 0), Vec3i(1, 1, 0)}));
  EXPECT_EQ(jps::moveRequirement(Vec3i(-1, 1, -1)),
            maskOf({Vec3i(-1, 0, 0), Vec3i(0, 1, 0), Vec3i(0, 0, -1), Vec3i(-1, 1, 0),
                    Vec3i(-1, 0, -1), Vec3i(0, 1, -1), Vec3i(-1, 1, -1)}));
}

TEST(JpsRules, NaturalSuccessorsAreTheSubDirections) {
  for (const Vec3i& d : allDirections()) {
    const uint32_t nat = jps::naturalSuccessors(d);
    const int rank = (d.array() != 0).count();
    EXPECT_EQ(__builtin_popcount(nat), (1 << rank) - 1) << d.transpose();
    EXPECT_EQ(nat, jps::moveRequirement(d));  // same set: sub-vectors of d
  }
}

TEST(JpsRules, NoObstacleNoForcedNeighbour) {
  for (const Vec3i& d : allDirections()) EXPECT_EQ(jps::forcedSuccessors(d, 0u), 0u);
}

// Axis move +x, parent p = (-1,0,0). Hand derivation for the listed cases:
//  * p+(0,1,0) blocked: (0,1,0) can only be reached at cost 2 through x (p's diagonal and the
//    detour over p+(0,1,0) are gone); the same holds for the forward diagonals (1,1,*).
//  * only p+(0,1,1) blocked: everything but (1,1,1) still has an as-good route avoiding x;
//    (1,1,1) would need p's 3-D diagonal to (0,1,1), whose cube contains the blocked voxel.
//  * p+(0,1,0) and the voxel in front of it blocked: (0,1,0) is not free, (1,1,*) not legal.
TEST(JpsRules, AxisMoveForcedNeighbours) {
  const Vec3i d(1, 0, 0);
  expectForcedEverywhere(d, {Vec3i(-1, 1, 0)},
                         {Vec3i(0, 1, 0), Vec3i(1, 1, -1), Vec3i(1, 1, 0), Vec3i(1, 1, 1)});
  expectForcedEverywhere(d, {Vec3i(-1, 1, 1)}, {Vec3i(1, 1, 1)});
  expectForcedEverywhere(d, {Vec3i(-1, 1, 0), Vec3i(0, 1, 0)}, {});
  expectForcedEverywhere(d, {Vec3i(-1, 1, 0), Vec3i(-1, 0, 1)},
                         {Vec3i(0, 0, 1), Vec3i(0, 1, 0), Vec3i(0, 1, 1), Vec3i(1, -1, 1),
                          Vec3i(1, 0, 1), Vec3i(1, 1, -1), Vec3i(1, 1, 0), Vec3i(1, 1, 1)});
  // A wall alongside the whole move (same voxels blocked beside p and x): nothing forced.
  expectForcedEverywhere(
      d,
      {Vec3i(-1, 1, -1), Vec3i(-1, 1, 0), Vec3i(-1, 1, 1), Vec3i(0, 1, -1), Vec3i(0, 1, 0),
       Vec3i(0, 1, 1), Vec3i(1, 1, -1), Vec3i(1, 1, 0), Vec3i(1, 1, 1)},
      {});
}

// Planar diagonal (1,1,0), parent (-1,-1,0). In-plane obstacles never force anything (the
// 2-D result without corner cutting: any blocked in-plane voxel that would force a neighbour
// also makes the diagonal move illegal). Off-plane: with p+(0,1,1) = (-1,0,1) blocked, the
// up-move (0,0,1) loses its only strictly shorter alternative (p's 3-D diagonal), and the
// equally long ones (up first, or planar first via (0,-1,1)) are not canonically better.
TEST(JpsRules, PlanarDiagonalForcedNeighbours) {
  const Vec3i d(1, 1, 0);
  expectForcedEverywhere(d, {Vec3i(-1, 1, 0)}, {});
  expectForcedEverywhere(d, {Vec3i(1, -1, 0), Vec3i(-1, 1, 0)}, {});
  expectForcedEverywhere(d, {Vec3i(-1, 0, 1)}, {Vec3i(0, 0, 1), Vec3i(0, 1, 1), Vec3i(1, 1, 1)});
  expectForcedEverywhere(d, {Vec3i(-1, -1, 1)}, {Vec3i(0, 0, 1), Vec3i(1, 1, 1)});
  expectForcedEverywhere(d, {Vec3i(0, -1, 1)}, {Vec3i(0, 0, 1), Vec3i(1, 0, 1), Vec3i(1, 1, 1)});
  expectForcedEverywhere(d, {Vec3i(-1, 0, 1), Vec3i(-1, 0, -1)},
                         {Vec3i(0, 0, -1), Vec3i(0, 0, 1), Vec3i(0, 1, -1), Vec3i(0, 1, 1),
                          Vec3i(1, 1, -1), Vec3i(1, 1, 1)});
  // Floor below (the whole lower layer blocked): nothing forced.
  uint32_t floor = 0;
  for (int b = 0; b < 9; ++b) floor |= 1u << b;
  EXPECT_EQ(jps::forcedSuccessors(d, floor), 0u);
}

TEST(JpsRules, SpatialDiagonalNeverHasForcedNeighbours) {
  Rng rng(3);
  for (const Vec3i& d : allDirections()) {
    if ((d.array() != 0).count() != 3) continue;
    for (int i = 0; i < 20000; ++i) {
      const uint32_t m = static_cast<uint32_t>(rng.next()) & ((1u << 27) - 1) & ~knownFree(d);
      ASSERT_EQ(jps::forcedSuccessors(d, m & ~(1u << 13)), 0u) << d.transpose();
    }
  }
}

TEST(JpsRules, RulesAreSymmetric) {
  Rng rng(5);
  const auto syms = allSymmetries();
  for (int i = 0; i < 20000; ++i) {
    const Vec3i d = allDirections()[rng.integer(0, 25)];
    const Sym& s = syms[rng.integer(0, static_cast<int64_t>(syms.size()) - 1)];
    uint32_t m = static_cast<uint32_t>(rng.next());
    m &= ((1u << 27) - 1) & ~knownFree(d) & ~(1u << 13);
    ASSERT_EQ(s.applyMask(jps::forcedSuccessors(d, m)),
              jps::forcedSuccessors(s.apply(d), s.applyMask(m)));
  }
}

TEST(JpsRules, QuickFilterIsSound) {
  Rng rng(7);
  for (const Vec3i& d : allDirections()) {
    int passed = 0;
    for (int i = 0; i < 20000; ++i) {
      uint32_t m = 0;
      const double density = (i % 4 + 1) * 0.2;
      for (int b = 0; b < 27; ++b)
        if (rng.bernoulli(density)) m |= 1u << b;
      // Structured cases: uniform layers / rings, where the filter is meant to pass.
      if (i % 3 == 0) {
        const int ax = static_cast<int>(rng.integer(0, 2));
        const int side = rng.bernoulli(0.5) ? 1 : -1;
        for (int b = 0; b < 27; ++b)
          if (jps::bitOffset(b)(ax) == side) m |= 1u << b;
      }
      m &= ~knownFree(d) & ~(1u << 13);
      if (jps::quickNoForced(d, m)) {
        ++passed;
        ASSERT_EQ(jps::forcedSuccessors(d, m), 0u) << d.transpose() << " mask " << m;
      }
    }
    EXPECT_GT(passed, 100) << "filter never passes for " << d.transpose();
  }
}

TEST(Jps, OpenSpaceStraightLine) {
  VoxelGrid g = makeGrid(Vec3(4, 3, 2), 0.1);
  JpsFrontEnd jps;
  auto r = jps.plan(makeProblem(g, Vec3(0.55, 0.55, 0.55), Vec3(3.05, 2.05, 0.55), 0.0),
                    StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.value.size(), 2u);  // shortcut to a single segment
  EXPECT_NEAR(r.stats["cost"], std::hypot(2.5, 1.5), 1e-9);
  // Grid: 15 planar diagonals + 10 axis moves.
  EXPECT_NEAR(r.stats["grid_cost"], (15 * std::sqrt(2.0) + 10) * 0.1, 1e-9);
  EXPECT_EQ(r.value.positions.back(), Vec3(3.05, 2.05, 0.55));
}

TEST(Jps, WallForcesDetour) {
  // Wall at x in [2.0, 2.1) with a gap only at the top (z > 1.5).
  VoxelGrid g = makeGrid(Vec3(4, 2, 2), 0.1);
  for (int j = 0; j < g.dims().y(); ++j)
    for (int k = 0; k < 15; ++k) g.setOccupied(Vec3i(20, j, k));
  for (bool use_jps : {true, false}) {
    std::unique_ptr<FrontEnd> fe;
    if (use_jps)
      fe = std::make_unique<JpsFrontEnd>();
    else
      fe = std::make_unique<AStarFrontEnd>();
    auto r = fe->plan(makeProblem(g, Vec3(0.55, 1.05, 0.25), Vec3(3.55, 1.05, 0.25), 0.0),
                      StopCondition());
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(firstCollidingSegmentDense(r.value, g, 0.01), -1);
    // Must climb over the wall: some point at z >= 1.5.
    double zmax = 0;
    for (const Vec3& p : r.value.positions) zmax = std::max(zmax, p.z());
    EXPECT_GE(zmax, 1.5);
  }
}

TEST(Jps, NoSqueezeThroughDiagonalGap) {
  // Two voxels touching only along an edge: the diagonal between them is forbidden.
  VoxelGrid g = makeGrid(Vec3(0.3, 0.3, 0.1), 0.1);
  g.setOccupied(Vec3i(1, 0, 0));
  g.setOccupied(Vec3i(0, 1, 0));
  g.setOccupied(Vec3i(2, 1, 0));
  g.setOccupied(Vec3i(1, 2, 0));
  for (const char* name : {"jps", "astar"}) {
    auto fe = frontEndRegistry().create(name);
    ASSERT_TRUE(fe);
    auto r = fe->plan(makeProblem(g, Vec3(0.05, 0.05, 0.05), Vec3(0.15, 0.15, 0.05), 0.0),
                      StopCondition());
    EXPECT_EQ(r.status, Status::kNoSolution) << name;
  }
}

TEST(Jps, GoalToleranceFallback) {
  // Goal voxel inside a closed 3x3x3 shell; free space within 0.3 m outside.
  VoxelGrid g = makeGrid(Vec3(2, 2, 2), 0.1);
  const Vec3i c(10, 10, 10);
  for (int dz = -2; dz <= 2; ++dz)
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx)
        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) == 2)
          g.setOccupied(c + Vec3i(dx, dy, dz));
  const Vec3 goal = g.center(c);
  for (const char* name : {"jps", "astar"}) {
    auto fe = frontEndRegistry().create(name);
    auto r = fe->plan(makeProblem(g, Vec3(0.15, 0.15, 0.15), goal, 0.35), StopCondition());
    ASSERT_TRUE(r.ok()) << name << ": " << r.message;
    EXPECT_LE((r.value.positions.back() - goal).norm(), 0.35 + 1e-12);
    EXPECT_EQ(r.stats["searches"], 2.0);
    EXPECT_EQ(firstCollidingSegmentDense(r.value, g, 0.01), -1);
    EXPECT_EQ(fe->configure("{tolerance_fallback: false}"), "");
    r = fe->plan(makeProblem(g, Vec3(0.15, 0.15, 0.15), goal, 0.35), StopCondition());
    EXPECT_EQ(r.status, Status::kNoSolution);
    r = fe->plan(makeProblem(g, Vec3(0.15, 0.15, 0.15), goal, 0.25), StopCondition());
    EXPECT_EQ(r.status, Status::kNoSolution);
  }
}

TEST(Jps, ConfigureRejectsBadKeys) {
  JpsFrontEnd jps;
  EXPECT_NE(jps.configure("{heuristc: euclidean}").find("unknown parameter"), std::string::npos);
  EXPECT_NE(jps.configure("{heuristic: manhattan}"), "");
  EXPECT_NE(jps.configure("{max_expansions: -1}"), "");
  EXPECT_NE(jps.configure("[1, 2"), "");
  EXPECT_EQ(jps.params().heuristic, "octile");  // the default, unchanged by the failures
  EXPECT_EQ(jps.configure("{heuristic: euclidean, max_expansions: 10}"), "");
  EXPECT_EQ(jps.params().heuristic, "euclidean");
}

TEST(Jps, ExpansionLimit) {
  VoxelGrid g = makeGrid(Vec3(3, 3, 1), 0.1);
  for (int j = 0; j < 29; ++j)
    for (int k = 0; k < 10; ++k) g.setOccupied(Vec3i(15, j, k));
  AStarFrontEnd astar;
  ASSERT_EQ(astar.configure("{max_expansions: 50}"), "");
  auto r = astar.plan(makeProblem(g, Vec3(0.15, 0.15, 0.5), Vec3(2.85, 0.15, 0.5), 0.0),
                      StopCondition());
  EXPECT_EQ(r.status, Status::kNoSolution);
  EXPECT_LE(r.stats["expansions"], 51.0);
}

// The central guarantee: same reachability and same optimal grid length as plain A* on many
// random maps (random sizes, densities, start and goal; some goals are unreachable, some only
// within the tolerance).
TEST(Jps, MatchesAStarOnRandomMaps) {
  Rng rng(20240611);
  JpsFrontEnd jps;
  AStarFrontEnd astar;
  int solved = 0, unsolved = 0, fallback = 0;
  double jps_expansions = 0, astar_expansions = 0;
  for (int it = 0; it < 600; ++it) {
    const Vec3 size(rng.integer(3, 24), rng.integer(3, 24), rng.integer(1, 12));
    VoxelGrid g = makeGrid(size, 1.0);
    const double density = rng.uniform(0.0, 0.45);
    for (int64_t i = 0; i < g.numVoxels(); ++i)
      if (rng.bernoulli(density)) g.setOccupied(g.unlinear(i));
    // Occasionally add walls with holes (long straight jumps and forced neighbours).
    if (it % 3 == 0) {
      const int ax = static_cast<int>(rng.integer(0, 2));
      if (g.dims()(ax) > 2) {
        wallWithHoles(&g, ax, static_cast<int>(rng.integer(1, g.dims()(ax) - 2)), 0.05, &rng);
      }
    }
    const std::vector<Vec3> free = freeCentres(g);
    if (free.size() < 2) continue;
    const Vec3 s = free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)] +
                   Vec3(rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4));
    const Vec3 t = free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)];
    const double tol = rng.bernoulli(0.5) ? 0.0 : rng.uniform(0.5, 3.0);
    const Problem p = makeProblem(g, s, t, tol);
    GridSearchParams params;
    params.heuristic = rng.bernoulli(0.5) ? "euclidean" : "octile";
    params.shortcut = rng.bernoulli(0.5);
    jps.setParams(params);
    astar.setParams(params);
    auto rj = jps.plan(p, StopCondition());
    auto ra = astar.plan(p, StopCondition());
    ASSERT_EQ(rj.status, ra.status) << "map " << it << ": " << rj.message << " | " << ra.message;
    if (!ra.ok()) {
      ++unsolved;
      continue;
    }
    ++solved;
    if (ra.stats["searches"] == 2.0) ++fallback;
    const double ca = ra.stats["grid_cost"], cj = rj.stats["grid_cost"];
    ASSERT_NEAR(cj, ca, 1e-9 * std::max(1.0, ca)) << "map " << it;
    jps_expansions += rj.stats["expansions"];
    astar_expansions += ra.stats["expansions"];
    ASSERT_EQ(firstCollidingSegmentDense(rj.value, g, 0.1), -1) << "map " << it;
    EXPECT_EQ(rj.value.positions.front(), s);
    EXPECT_LE((rj.value.positions.back() - t).norm(), std::max(tol, 1e-12) + 1e-9);
  }
  EXPECT_GT(solved, 300);
  EXPECT_GT(unsolved, 20);
  EXPECT_GT(fallback, 0);
  EXPECT_LT(jps_expansions, astar_expansions);
}

// Rows longer than 64 voxels (multi-word bit rows, transposed layouts) and maze structure.
TEST(Jps, MatchesAStarOnLargeAndMazeMaps) {
  Rng rng(77);
  JpsFrontEnd jps;
  AStarFrontEnd astar;
  for (int it = 0; it < 16; ++it) {
    const Vec3 size(rng.integer(60, 140), rng.integer(60, 140), rng.integer(2, 70));
    VoxelGrid g = makeGrid(size, 1.0);
    const double density = rng.uniform(0.0, 0.3);
    for (int64_t i = 0; i < g.numVoxels(); ++i)
      if (rng.bernoulli(density)) g.setOccupied(g.unlinear(i));
    const std::vector<Vec3> free = freeCentres(g);
    const Problem p = makeProblem(g, free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)],
                                  free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)],
                                  rng.bernoulli(0.5) ? 0.0 : 2.0);
    GridSearchParams params;
    params.heuristic = it % 2 ? "octile" : "euclidean";
    jps.setParams(params);
    astar.setParams(params);
    auto rj = jps.plan(p, StopCondition());
    auto ra = astar.plan(p, StopCondition());
    ASSERT_EQ(rj.status, ra.status) << "map " << it;
    if (ra.ok()) {
      ASSERT_NEAR(rj.stats["grid_cost"], ra.stats["grid_cost"], 1e-9 * ra.stats["grid_cost"]);
    }
  }
  for (uint64_t seed : {1u, 2u}) {
    benchmaps::MazeSpec ms;
    auto map = std::make_shared<VoxelGrid>(benchmaps::buildMaze(ms, seed).inflated(0.5));
    Problem p;
    p.map = map;
    p.start.pos = Vec3(-9, -4, 1);
    p.goal.pos = Vec3(9, 4, 1);
    p.goal_tolerance = 1.0;
    auto rj = jps.plan(p, StopCondition());
    auto ra = astar.plan(p, StopCondition());
    ASSERT_TRUE(rj.ok()) << rj.message;
    ASSERT_TRUE(ra.ok()) << ra.message;
    EXPECT_NEAR(rj.stats["grid_cost"], ra.stats["grid_cost"], 1e-9 * ra.stats["grid_cost"]);
    EXPECT_LT(rj.stats["expansions"], 0.1 * ra.stats["expansions"]);
    EXPECT_EQ(firstCollidingSegmentDense(rj.value, *map, 0.01), -1);
  }
}

// The per-instance map cache is keyed by content, not by address.
TEST(Jps, CacheNoticesMapChanges) {
  auto g = std::make_shared<VoxelGrid>(makeGrid(Vec3(4, 2, 1), 0.1));
  Problem p;
  p.map = g;
  p.start.pos = Vec3(0.55, 1.05, 0.55);
  p.goal.pos = Vec3(3.55, 1.05, 0.55);
  p.goal_tolerance = 0.0;
  JpsFrontEnd jps;
  auto r1 = jps.plan(p, StopCondition());
  ASSERT_TRUE(r1.ok());
  EXPECT_NEAR(r1.stats["grid_cost"], 3.0, 1e-9);
  for (int j = 0; j < 19; ++j)
    for (int k = 0; k < 10; ++k) g->setOccupied(Vec3i(20, j, k));  // wall, gap at the top y
  auto r2 = jps.plan(p, StopCondition());
  ASSERT_TRUE(r2.ok());
  EXPECT_GT(r2.stats["grid_cost"], 3.0 + 1e-3);
  EXPECT_EQ(firstCollidingSegmentDense(r2.value, *g, 0.01), -1);
  for (int k = 0; k < 10; ++k) g->setOccupied(Vec3i(20, 19, k));  // closed
  EXPECT_EQ(jps.plan(p, StopCondition()).status, Status::kNoSolution);
}

// Issue 11: the product's maps as the pipeline plans them (a fresh front-end per episode: JPS
// instances take over the bit rows of destroyed ones, which must not leak a previous map), with
// instances alive at the same time and destroyed out of order; JPS's grid cost equals A*'s.
TEST(Jps, FreshInstancesOnGeneratedMapsMatchAStar) {
  const MapGenParams mp;
  const PipelineConfig cfg;
  std::vector<std::unique_ptr<JpsFrontEnd>> alive;
  for (const char* type : {"maze", "obstacles"}) {
    for (uint64_t seed : {3u, 4u}) {
      auto m = generateMap(type, seed, mp, nullptr, productMapGenHooks(mp));
      ASSERT_TRUE(m.ok()) << m.message;
      auto pm = buildPlanningMap(m.value.points, cfg.pipeline, cfg.vehicle.radius);
      ASSERT_TRUE(pm.ok()) << pm.message;
      const Problem p = frontEndProblem(pm.value, m.value.start, m.value.goal, 0, cfg);
      alive.push_back(std::make_unique<JpsFrontEnd>());
      auto rj = alive.back()->plan(p, StopCondition());
      AStarFrontEnd astar;
      auto ra = astar.plan(p, StopCondition());
      ASSERT_EQ(rj.status, ra.status) << type << " " << seed;
      if (ra.ok()) {
        EXPECT_NEAR(rj.stats["grid_cost"], ra.stats["grid_cost"], 1e-9 * ra.stats["grid_cost"])
            << type << " " << seed;
      }
      if (seed == 4u) alive.erase(alive.begin());  // out of creation order
    }
  }
}

// The bit rows keep what jumps learnt about candidates (not forced: cleared; forced: marked)
// for as long as the map is unchanged, across searches and plans of one instance: many
// start / goal pairs on one cluttered map, with and without the tolerance fallback, must keep
// matching A*'s grid cost.
TEST(Jps, CandidateMemoryAcrossPlansOnOneMap) {
  Rng rng(4242);
  VoxelGrid g = makeGrid(Vec3(70, 40, 12), 1.0);  // rows longer than one 64-bit word along x
  for (int64_t i = 0; i < g.numVoxels(); ++i)
    if (rng.bernoulli(0.25)) g.setOccupied(g.unlinear(i));
  const std::vector<Vec3> free = freeCentres(g);
  JpsFrontEnd jps;
  AStarFrontEnd astar;
  int solved = 0;
  for (int it = 0; it < 60; ++it) {
    const Vec3 s = free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)];
    const Vec3 t = free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)];
    const Problem p = makeProblem(g, s, t, it % 2 ? 1.5 : 0.0);
    auto rj = jps.plan(p, StopCondition());
    auto ra = astar.plan(p, StopCondition());
    ASSERT_EQ(rj.status, ra.status) << it;
    if (!ra.ok()) continue;
    ++solved;
    ASSERT_NEAR(rj.stats["grid_cost"], ra.stats["grid_cost"], 1e-9 * ra.stats["grid_cost"])
        << it;
  }
  EXPECT_GT(solved, 20);
}

// The y- and z-rows are transposed from the x-rows per 64-voxel block when a jump first reads
// them, and the candidate words per word: one instance, maps of several blocks per axis whose
// obstacles change between plans (same dimensions), plans from many start / goal pairs so
// that blocks are filled in different orders; JPS's grid cost must equal A*'s throughout.
TEST(Jps, LazyRowBlocksFollowMapChanges) {
  Rng rng(9090);
  JpsFrontEnd jps;
  AStarFrontEnd astar;
  int solved = 0;
  for (int version = 0; version < 3; ++version) {
    VoxelGrid g = makeGrid(Vec3(70, 66, 68), 1.0);  // 2 words along every axis, 2 x-blocks
    const double density = 0.1 + 0.1 * version;
    for (int64_t i = 0; i < g.numVoxels(); ++i)
      if (rng.bernoulli(density)) g.setOccupied(g.unlinear(i));
    const std::vector<Vec3> free = freeCentres(g);
    for (int it = 0; it < 4; ++it) {
      const Problem p = makeProblem(g, free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)],
                                    free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)],
                                    0.0);
      auto rj = jps.plan(p, StopCondition());
      auto ra = astar.plan(p, StopCondition());
      ASSERT_EQ(rj.status, ra.status) << version << " " << it;
      if (!ra.ok()) continue;
      ++solved;
      ASSERT_NEAR(rj.stats["grid_cost"], ra.stats["grid_cost"], 1e-9 * ra.stats["grid_cost"])
          << version << " " << it;
      ASSERT_EQ(firstCollidingSegmentDense(rj.value, g, 0.1), -1) << version << " " << it;
    }
  }
  EXPECT_GT(solved, 6);
}

// The grid build packs occupancy rows 32 bytes per AVX2 compare where the CPU has it, else 16
// per SSE2 compare, then 8 per multiply and one by one: each path forced, against the bytes,
// on lengths around every block boundary (this machine runs only one path in the searches).
TEST(Jps, RowPackingPathsAgree) {
  Rng rng(5);
  int paths_run = 0;
  for (int n = 1; n <= 260; ++n) {
    std::vector<uint8_t> row(static_cast<size_t>(n));
    const double density = rng.uniform(0.0, 1.0);
    for (auto& b : row) b = rng.bernoulli(density) ? 1 : 0;
    std::vector<uint64_t> expected(static_cast<size_t>((n + 63) / 64), 0ull);
    for (int i = 0; i < n; ++i)
      if (row[i]) expected[i / 64] |= 1ull << (i % 64);
    for (jps::PackPath path : {jps::PackPath::kAuto, jps::PackPath::kAvx2, jps::PackPath::kSse2,
                               jps::PackPath::kScalar}) {
      std::vector<uint64_t> out(expected.size(), ~0ull);  // the call must clear it
      if (!jps::packOccupancyRow(row.data(), n, out.data(), path)) continue;
      ++paths_run;
      ASSERT_EQ(out, expected) << "n " << n << " path " << static_cast<int>(path);
    }
  }
  EXPECT_GE(paths_run, 3 * 260);  // auto, SSE2 and scalar exist on every x86-64 build
}

// Sparse maps with rows of 2-4 words along every axis: the diagonals' sub-jump tests then
// decide most axis jumps over several words without the full jump (and the planar loops
// advance their row pointers across word boundaries); JPS must still find A*'s cost.
TEST(Jps, MatchesAStarOnSparseMultiWordMaps) {
  Rng rng(31);
  JpsFrontEnd jps;
  AStarFrontEnd astar;
  int solved = 0;
  for (int it = 0; it < 12; ++it) {
    const int ax = it % 3;  // the long axis
    Vec3 size(rng.integer(10, 24), rng.integer(10, 24), rng.integer(6, 12));
    size(ax) = static_cast<double>(rng.integer(130, 250));
    VoxelGrid g = makeGrid(size, 1.0);
    const double density = rng.uniform(0.002, 0.03);
    for (int64_t i = 0; i < g.numVoxels(); ++i)
      if (rng.bernoulli(density)) g.setOccupied(g.unlinear(i));
    // Two walls across the long axis with a few holes: forced neighbours far along a row.
    for (int wall = 0; wall < 2; ++wall) {
      wallWithHoles(&g, ax, static_cast<int>(rng.integer(20, g.dims()(ax) - 20)), 0.03, &rng);
    }
    const std::vector<Vec3> free = freeCentres(g);
    const Problem p = makeProblem(g, free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)],
                                  free[rng.integer(0, static_cast<int64_t>(free.size()) - 1)],
                                  it % 4 == 3 ? 2.0 : 0.0);
    GridSearchParams params;
    params.heuristic = it % 2 ? "octile" : "euclidean";
    jps.setParams(params);
    astar.setParams(params);
    auto rj = jps.plan(p, StopCondition());
    auto ra = astar.plan(p, StopCondition());
    ASSERT_EQ(rj.status, ra.status) << "map " << it << ": " << rj.message << " | " << ra.message;
    if (!ra.ok()) continue;
    ++solved;
    ASSERT_NEAR(rj.stats["grid_cost"], ra.stats["grid_cost"], 1e-9 * ra.stats["grid_cost"])
        << "map " << it;
    ASSERT_EQ(firstCollidingSegmentDense(rj.value, g, 0.1), -1) << "map " << it;
  }
  EXPECT_GE(solved, 8);
}
