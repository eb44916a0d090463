// "dispersion": the builder's claimed dispersion recomputed independently, the file format
// (round trip, corrupt and old-version files), and planning (feasible, deterministic, moving
// start, 2-D and 3-D graphs).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

#include "episode_test_util.h"
#include "kino_test_util.h"
#include "quadplan/frontend/dispersion.h"

using namespace quadplan;
using kino_test::expectFeasible;

namespace {
DispersionBuildParams small2d() {
  DispersionBuildParams b;
  b.dimension = 2;
  b.vertices = 8;
  b.samples = 120;
  b.edge_tiles = 1;
  b.max_edges = 20;
  b.t_steps = 12;
  return b;
}

// The metric from its definition in dispersion.h, on core's Trajectory (not PolySegment):
// min over the geometric duration grid of jerk integral + rho T among durations whose quintic
// keeps |v|, |a| within the bounds at the limit_samples + 1 evenly spaced points.
double referenceCost(const State& a, const State& b, const DispersionBuildParams& p) {
  double best = std::numeric_limits<double>::infinity();
  for (int64_t i = 0; i < p.t_steps; ++i) {
    const double T =
        p.t_min * std::pow(p.t_max / p.t_min, static_cast<double>(i) / (p.t_steps - 1));
    const Trajectory tr({T}, {hermiteQuintic(a.pos, a.vel, a.acc, b.pos, b.vel, b.acc, T)});
    bool ok = true;
    for (int64_t k = 0; k <= p.limit_samples && ok; ++k) {
      const double t = T * k / p.limit_samples;
      ok = tr.evaluate(t, 1).norm() <= p.v_max + 1e-9 && tr.evaluate(t, 2).norm() <= p.a_max + 1e-9;
    }
    if (ok) best = std::min(best, tr.integralSquaredDerivative(3) + p.rho * T);
  }
  return best;
}

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/" + name;
}
}  // namespace

TEST(Dispersion, ClaimedDispersionRecomputedIndependently) {
  const DispersionBuildParams b = small2d();
  auto g = buildDispersionGraph(b);
  ASSERT_TRUE(g.ok()) << g.message;
  ASSERT_EQ(g.value.vertices.size(), 8u);
  const std::vector<State> samples = dispersionSamples(b);
  ASSERT_EQ(samples.size(), 120u);
  double disp = 0.0;
  int64_t unreachable = 0;
  for (const State& x : samples) {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& v : g.value.vertices)
      if (v.s.pos == x.pos && v.s.vel == x.vel && v.s.acc == x.acc) d = 0.0;  // a vertex itself
    for (const auto& v : g.value.vertices)
      for (int kx = -1; kx <= 1; ++kx)
        for (int ky = -1; ky <= 1; ++ky) {
          State y = v.s;
          y.pos += Vec3(kx, ky, 0) * b.tile_size;
          d = std::min(d, referenceCost(y, x, b));
        }
    if (std::isfinite(d)) disp = std::max(disp, d);
    unreachable += !std::isfinite(d);
  }
  EXPECT_GT(disp, 0.0);
  EXPECT_NEAR(g.value.dispersion, disp, 1e-6 * disp);
  EXPECT_EQ(g.value.unreachable_samples, unreachable);
  EXPECT_LT(unreachable, 60);
  // More vertices never increase the dispersion (greedy adds, never removes).
  DispersionBuildParams more = b;
  more.vertices = 16;
  auto g2 = buildDispersionGraph(more);
  ASSERT_TRUE(g2.ok());
  EXPECT_LE(g2.value.dispersion, g.value.dispersion);
  // Vertices are distinct states (a chosen sample is covered, never chosen again).
  for (size_t i = 0; i < g.value.vertices.size(); ++i)
    for (size_t j = 0; j < i; ++j) {
      const State& a = g.value.vertices[i].s;
      const State& c = g.value.vertices[j].s;
      EXPECT_FALSE(a.pos == c.pos && a.vel == c.vel && a.acc == c.acc) << i << " = " << j;
    }
  // The first vertex is the rest state at the tile origin; 2-D states have no z components.
  EXPECT_EQ(g.value.vertices[0].s.pos, Vec3::Zero());
  for (const auto& v : g.value.vertices) {
    EXPECT_EQ(v.s.pos.z(), 0.0);
    EXPECT_EQ(v.s.vel.z(), 0.0);
    EXPECT_LE(v.s.vel.norm(), b.v_max);
  }
  // Every edge's stored cost is the metric of its endpoints, and at most max_edges per vertex.
  for (const auto& e : g.value.edges) {
    State to = g.value.vertices[e.to].s;
    to.pos += e.tile.cast<double>() * b.tile_size;
    EXPECT_NEAR(e.cost, referenceCost(g.value.vertices[e.from].s, to, b), 1e-6 * e.cost);
  }
  for (const auto& o : g.value.out) EXPECT_LE(static_cast<int64_t>(o.size()), b.max_edges);
}

TEST(Dispersion, BuildIsDeterministicAndFileRoundTrips) {
  const DispersionBuildParams b = small2d();
  auto a = buildDispersionGraph(b), c = buildDispersionGraph(b);
  ASSERT_TRUE(a.ok() && c.ok());
  const std::string text = dispersionGraphToText(a.value);
  EXPECT_EQ(text, dispersionGraphToText(c.value));
  const std::string path = tempPath("kino_graph.yaml");
  ASSERT_TRUE(saveDispersionGraph(a.value, path).ok());
  auto l = loadDispersionGraph(path);
  ASSERT_TRUE(l.ok()) << l.message;
  EXPECT_EQ(dispersionGraphToText(l.value), text);
  ASSERT_EQ(l.value.vertices.size(), a.value.vertices.size());
  for (size_t i = 0; i < a.value.vertices.size(); ++i) {
    EXPECT_EQ(l.value.vertices[i].s.pos, a.value.vertices[i].s.pos);
    EXPECT_EQ(l.value.vertices[i].s.vel, a.value.vertices[i].s.vel);
    EXPECT_EQ(l.value.vertices[i].s.acc, a.value.vertices[i].s.acc);
  }
  ASSERT_EQ(l.value.edges.size(), a.value.edges.size());
  for (size_t i = 0; i < a.value.edges.size(); ++i) {
    EXPECT_EQ(l.value.edges[i].duration, a.value.edges[i].duration);
    EXPECT_EQ(l.value.edges[i].cost, a.value.edges[i].cost);
    EXPECT_EQ(l.value.edges[i].tile, a.value.edges[i].tile);
  }
  EXPECT_EQ(l.value.dispersion, a.value.dispersion);
  EXPECT_EQ(l.value.build.seed, b.seed);
  std::remove(path.c_str());
}

TEST(Dispersion, CorruptAndOldFilesAreRefusedClearly) {
  auto g = buildDispersionGraph(small2d());
  ASSERT_TRUE(g.ok());
  const std::string text = dispersionGraphToText(g.value);
  auto expectRefused = [](const std::string& t, const std::string& needle) {
    auto r = dispersionGraphFromText(t, "graph.yaml");
    EXPECT_EQ(r.status, Status::kIoError);
    EXPECT_NE(r.message.find(needle), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("graph.yaml"), std::string::npos) << r.message;
  };
  std::string old = text;
  old.replace(old.find("version: 1"), 10, "version: 0");
  expectRefused(old, "unsupported dispersion graph version 0");
  expectRefused(text.substr(0, text.find("\nedges:") + 30) + "\n  - [1, 2", "graph.yaml");
  expectRefused("format: something-else\nversion: 1\n", "not a dispersion graph");
  expectRefused("\x01\x02 binary", "not a dispersion graph");
  std::string bad_edge = text;
  bad_edge.replace(bad_edge.find("\nedges:"), 7, "\nedges:\n  - [0, 999, 0, 0, 0, 1, 1]\n#");
  expectRefused(bad_edge, "vertex index out of range");
  auto missing = loadDispersionGraph("/nonexistent/graph.yaml");
  EXPECT_EQ(missing.status, Status::kIoError);
  EXPECT_NE(missing.message.find("/nonexistent/graph.yaml"), std::string::npos);
}

TEST(Dispersion, PlansFeasiblyWithA2dGraphFromAFile) {
  auto g = buildDispersionGraph(small2d());
  ASSERT_TRUE(g.ok());
  const std::string path = tempPath("kino_graph_plan.yaml");
  ASSERT_TRUE(saveDispersionGraph(g.value, path).ok());
  DispersionFrontEnd fe;
  ASSERT_EQ(fe.configure("{graph_file: '" + path + "'}"), "");
  Problem p;
  p.map = kino_test::wallMap();
  p.start.pos = Vec3(1.0, 1.0, 1.5);
  p.goal.pos = Vec3(7.0, 3.0, 1.5);
  p.goal_tolerance = 0.5;
  auto r = fe.plan(p, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  expectFeasible(p, r.value);
  for (const Vec3& q : r.value.positions) EXPECT_NEAR(q.z(), 1.5, 1e-9);  // fixed height
  EXPECT_EQ(r.stats.at("graph_vertices"), 8);
  const double h = minTimeToGoal(p.start, p.goal.pos, p.goal_tolerance, Vec3::Constant(3),
                                 Vec3::Constant(2), 3.0);
  EXPECT_LE(h, r.stats.at("duration"));
  // Determinism (second instance, reused instance).
  DispersionFrontEnd fe2;
  ASSERT_EQ(fe2.configure("{graph_file: '" + path + "'}"), "");
  auto r2 = fe2.plan(p, StopCondition());
  auto r3 = fe.plan(p, StopCondition());
  ASSERT_TRUE(r2.ok() && r3.ok());
  EXPECT_EQ(r.value.positions, r2.value.positions);
  EXPECT_EQ(r.value.positions, r3.value.positions);
  // A 2-D graph refuses a start with vertical motion.
  Problem v = p;
  v.start.vel = Vec3(0, 0, 0.5);
  EXPECT_EQ(fe.plan(v, StopCondition()).status, Status::kInvalidInput);
  // A missing file is a configure() error naming it; the instance keeps its graph.
  const std::string bad = fe.configure("{graph_file: /nonexistent/g.yaml}");
  EXPECT_NE(bad.find("/nonexistent/g.yaml"), std::string::npos) << bad;
  EXPECT_NE(bad.find("not found"), std::string::npos) << bad;
  EXPECT_TRUE(fe.plan(p, StopCondition()).ok());
  std::remove(path.c_str());
}

TEST(Dispersion, PlansFromAMovingStartWithTheDefault3dGraph) {
  DispersionFrontEnd fe;  // default graph_file: the shipped 3-D graph
  Problem p;
  p.map = kino_test::wallMap();
  p.start.pos = Vec3(1.0, 1.0, 1.0);
  p.start.vel = Vec3(1.0, 0.5, 0.3);
  p.start.acc = Vec3(0.3, 0.0, -0.2);
  p.goal.pos = Vec3(7.0, 3.0, 2.0);
  p.goal_tolerance = 0.5;
  auto r = fe.plan(p, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  expectFeasible(p, r.value);
  EXPECT_EQ(r.value.velocities[0], p.start.vel);
  EXPECT_EQ(r.value.accelerations[0], p.start.acc);
  EXPECT_GT(r.stats.at("graph_edges"), 0);
  EXPECT_EQ(fe.graph()->build.dimension, 3);
}

TEST(Dispersion, ChainedSegmentsMeetAtTheExactNodePositions) {
  // A lattice vertex on an exact voxel corner (tile origins sit on voxel boundaries): the
  // previous edge's polynomial evaluated at its end is 1e-15 m off that vertex, and the chord
  // from there to the next sample crossed the corner into occupied voxels that the checked
  // chords (from the exact vertex) never touched. The corridor stage refused the path
  // ("path segment ending at point 23 collides with the map", generated obstacle map 1000038).
  // Every output chord must be free under the corridor's own test, on that map and others.
  PipelineConfig cfg;
  cfg.pipeline.frontend_timeout = 5.0;
  for (uint64_t seed : {1000038ull, 1000003ull, 1000010ull}) {
    GeneratedMap gm;
    const PlanningMap pm = testing_util::planningMapOfGenerated("obstacles", seed, cfg, &gm);
    auto fe = frontEndRegistry().create("dispersion");
    ASSERT_EQ(fe->configure(cfg.plannerYaml("dispersion")), "");
    State start, goal;
    start.pos = gm.start.pos;
    goal.pos = gm.goal.pos;
    const auto path = runFrontEndStage(*fe, pm, start, goal, seed, cfg);
    ASSERT_TRUE(path.ok()) << seed << ": " << path.message;
    for (size_t i = 1; i < path.value.size(); ++i)
      ASSERT_FALSE(pm.inflated->segmentCollides(path.value.positions[i - 1],
                                                path.value.positions[i]))
          << "map " << seed << ", chord ending at point " << i;
    auto gen = corridorRegistry().create(cfg.pipeline.corridor);
    gen->configure(cfg.plannerYaml(cfg.pipeline.corridor));
    const auto corridor = runCorridorStage(*gen, path.value, pm, cfg);
    EXPECT_NE(corridor.status, Status::kInvalidInput) << seed << ": " << corridor.message;
  }
}

// Relative graph names resolve against $QUADPLAN_DATA_DIR first, then the source maps/;
// a corrupt file or an unknown name is a configure() error, the in-memory build is explicit.
TEST(Dispersion, GraphFileResolutionAndErrors) {
  DispersionFrontEnd fe;
  ASSERT_EQ(fe.configure(""), "");
  EXPECT_EQ(fe.graphSource(), std::string(QP_SOURCE_DIR) + "/maps/dispersion_3d.yaml");
  ASSERT_EQ(fe.configure("{graph_file: dispersion_2d.yaml}"), "");
  EXPECT_EQ(fe.graph()->build.dimension, 2);
  const std::string dir = ::testing::TempDir() + "/kino_data_dir";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir + "/dispersion_2d.yaml") << "format: quadplan-dispersion-graph\nversion: 1\n";
  }
  setenv("QUADPLAN_DATA_DIR", dir.c_str(), 1);
  const std::string corrupt = fe.configure("{graph_file: dispersion_2d.yaml}");
  unsetenv("QUADPLAN_DATA_DIR");
  EXPECT_NE(corrupt.find(dir + "/dispersion_2d.yaml"), std::string::npos) << corrupt;
  const std::string missing = fe.configure("{graph_file: no_such_graph.yaml}");
  EXPECT_NE(missing.find("no_such_graph.yaml' not found"), std::string::npos) << missing;
  EXPECT_NE(missing.find(std::string(QP_SOURCE_DIR) + "/maps/no_such_graph.yaml"),
            std::string::npos)
      << missing;
  EXPECT_EQ(fe.graph()->build.dimension, 2);  // failed configures keep the last graph
  ASSERT_EQ(fe.configure("{build_in_memory: true, build: {dimension: 2, vertices: 4, "
                         "samples: 40, t_steps: 6}}"),
            "");
  EXPECT_EQ(fe.graphSource(), "memory");
  EXPECT_EQ(fe.graph()->vertices.size(), 4u);
  std::filesystem::remove_all(dir);
}

TEST(Dispersion, ParametersValidated) {
  DispersionFrontEnd fe;
  EXPECT_NE(fe.configure("{build: {dimension: 4}}"), "");
  EXPECT_NE(fe.configure("{build: {t_min: 2, t_max: 1}}"), "");
  EXPECT_NE(fe.configure("{build: {no_such: 1}}"), "");
  EXPECT_EQ(fe.configure("{build: {dimension: 2, vertices: 10}, start_edges: 8}"), "");
  EXPECT_EQ(fe.params().build.vertices, 10);
}
