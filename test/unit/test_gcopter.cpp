// GCOPTER back-end on hand-made corridors: success + an independent sampler, infeasible and
// malformed input, determinism, stop conditions, parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "quadplan/backend/gcopter/gcopter.h"
#include "quadplan/backend/gcopter/geometry.h"
#include "quadplan/backend/gcopter/problem.h"
#include "quadplan/backend/gcopter/synthetic_corridors.h"
#include "quadplan/core/rng.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/check/trajectory_check.h"
#include "episode_test_util.h"

using namespace quadplan;
using namespace quadplan::gcopter;

namespace {

// Independent verification: a sampler written here (not the shared post-check the back-end
// calls itself), every 0.5 ms, against the problem and the back-end's stated limits, with the
// post-check's tolerances (1 cm, 5 %, 5 cm at the end points). Body rate: |d(zb)/dt| =
// |jerk perpendicular to zb| / |a + g| is a lower bound of |omega|, so it must respect the limit.
void expectValid(const BackEndInput& in, const Trajectory& traj, const GcopterBackEnd& be,
                 const std::string& what) {
  const GcopterParams& gp = be.params();
  const double m = in.vehicle.mass, g = in.vehicle.gravity, tol = 0.05;
  ASSERT_EQ(in.vehicle.drag_coefficient.norm(), 0.0);  // the thrust below assumes no drag
  ASSERT_GT(traj.numPieces(), 0u) << what;
  for (size_t i = 0; i < traj.numPieces(); ++i) {
    ASSERT_TRUE(traj.coeffs()[i].allFinite()) << what;
    ASSERT_GT(traj.durations()[i], 0.0) << what;
  }
  const double T = traj.duration();
  EXPECT_LE((traj.evaluate(0.0, 0) - in.start.pos).norm(), 0.05) << what;
  EXPECT_LE((traj.evaluate(T, 0) - in.goal.pos).norm(), 0.05) << what;
  EXPECT_LE((traj.evaluate(0.0, 1) - in.start.vel).norm(), 0.1) << what;
  EXPECT_LE((traj.evaluate(T, 1) - in.goal.vel).norm(), 0.1) << what;
  int bad = 0;
  for (int k = 0;; ++k) {
    const double t = std::min(k * 5e-4, T);
    const Vec3 p = traj.evaluate(t, 0), v = traj.evaluate(t, 1), a = traj.evaluate(t, 2),
               j = traj.evaluate(t, 3);
    double outside = INFINITY;  // distance outside the nearest polytope (<= 0: inside one)
    for (const Polytope& poly : in.corridor.polytopes) {
      double worst = -INFINITY;
      for (int f = 0; f < poly.numFaces(); ++f)
        worst = std::max(worst, (poly.A.row(f).dot(p) - poly.b(f)) / poly.A.row(f).norm());
      outside = std::min(outside, worst);
    }
    const Vec3 z = a + Vec3(0, 0, g);
    const double thrust = m * z.norm();
    const Vec3 zb = z.normalized();
    const double zb_rate = (j - j.dot(zb) * zb).norm() / z.norm();
    const double tilt = std::acos(std::clamp(zb.z(), -1.0, 1.0));
    const bool in_map = in.map && in.map->inBounds(p) && in.map->occupied(in.map->toIndex(p));
    if (outside > 0.01 || v.norm() > in.limits.v_max * (1 + tol) ||
        thrust > in.vehicle.maxTotalThrust() * (1 + tol) || thrust < gp.min_thrust * (1 - tol) ||
        tilt > gp.max_tilt * (1 + tol) || zb_rate > gp.max_body_rate * (1 + tol) || in_map) {
      if (++bad <= 3)
        ADD_FAILURE() << what << " at t=" << t << ": outside " << outside << " m, speed "
                      << v.norm() << ", thrust " << thrust << " N, tilt " << tilt
                      << ", |d zb/dt| " << zb_rate << (in_map ? ", in an occupied voxel" : "");
    }
    if (t >= T) break;
  }
  EXPECT_EQ(bad, 0) << what;
}

std::unique_ptr<GcopterBackEnd> makeBackEnd(const std::string& optimizer = "lbfgs") {
  auto be = std::make_unique<GcopterBackEnd>();
  EXPECT_EQ(be->configure("optimizer: " + optimizer), "");
  return be;
}

}  // namespace

TEST(Gcopter, RegisteredAndConfigurable) {
  auto be = backEndRegistry().create("gcopter");
  ASSERT_NE(be, nullptr);
  EXPECT_EQ(be->name(), "gcopter");
  EXPECT_EQ(be->configure("time_weight: 10\ncheck: {sample_dt: 0.002}"), "");
  EXPECT_NE(be->configure("no_such_key: 1").find("no_such_key"), std::string::npos);
  EXPECT_NE(be->configure("smoothing: -1"), "");
  EXPECT_NE(be->configure("optimizer: newton"), "");
  EXPECT_NE(be->configure("[1, 2"), "");
  // The shipped config parses, validates and equals the struct defaults.
  auto loaded =
      loadYamlFile<GcopterParams>(std::string(QP_SOURCE_DIR) + "/config/pipeline.yaml", "gcopter");
  ASSERT_TRUE(loaded.ok()) << loaded.message;
  EXPECT_EQ(toYaml(loaded.value), toYaml(GcopterParams()));
}

TEST(Gcopter, SingleBoxStraightLine) {
  const BackEndInput in =
      makeBoxCorridor({{Vec3(-1, -1, 0), Vec3(11, 1, 3)}}, Vec3(0, 0, 1), Vec3(10, 0, 1));
  auto be = makeBackEnd();
  const auto r = be->optimize(in, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  expectValid(in, r.value, *be, "single box");
  EXPECT_EQ(r.value.numPieces(), 1u);
  // Speed-limited: at least 10 m / 3 m/s, and not absurdly slow.
  EXPECT_GT(r.value.duration(), 10.0 / 3.0);
  EXPECT_LT(r.value.duration(), 10.0);
  EXPECT_GT(r.stats.at("iterations"), 0.0);
  EXPECT_GT(r.stats.at("time"), 0.0);
}

TEST(Gcopter, LShapedCorridor) {
  // 1 m wide corridor along x then along y, 8 m legs; the overlap is the 1 m x 1 m corner.
  // One quintic per leg cannot stay inside (the optimum bulges 0.2 m out of the first leg):
  // without the split fallback the post-check must reject it, with it (default) the problem
  // is rebuilt with pieces of <= 2 m and succeeds.
  const BackEndInput in = makeBoxCorridor(
      {{Vec3(-0.5, -0.5, 0.5), Vec3(8.5, 0.5, 2.5)}, {Vec3(7.5, -0.5, 0.5), Vec3(8.5, 8.5, 2.5)}},
      Vec3(0, 0, 1), Vec3(8, 8, 1));
  auto strict = makeBackEnd();
  ASSERT_EQ(strict->configure("retry_piece_length: .inf"), "");
  const auto rs = strict->optimize(in, StopCondition());
  EXPECT_EQ(rs.status, Status::kValidationFailed);
  EXPECT_NE(rs.message.find("corridor"), std::string::npos) << rs.message;
  EXPECT_EQ(rs.stats.at("attempts"), 3.0);
  for (const char* opt : {"lbfgs", "ceres"}) {
    auto be = makeBackEnd(opt);
    const auto r = be->optimize(in, StopCondition());
    ASSERT_TRUE(r.ok()) << opt << ": " << r.message;
    expectValid(in, r.value, *be, opt);
    EXPECT_EQ(r.stats.at("stage"), 1.0);
    EXPECT_GE(r.value.numPieces(), 8u);  // 1 + floor(~7.5 m / 2 m) per leg
  }
}

TEST(Gcopter, ZigZagMazeCorridors) {
  // 10-20 box chains with a turn at every box (maze-like), both optimisers.
  int successes = 0, runs = 0;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    Rng rng(seed);
    MazeCorridorSpec spec;
    spec.polytopes = 10 + static_cast<int>(rng.integer(0, 10));
    const BackEndInput in = makeMazeCorridor(rng, spec);
    ASSERT_EQ(in.corridor.size(), static_cast<size_t>(spec.polytopes));
    for (const char* opt : {"lbfgs", "ceres"}) {
      auto be = makeBackEnd(opt);
      const auto r = be->optimize(in, StopCondition());
      ++runs;
      if (!r.ok()) {
        ADD_FAILURE() << "seed " << seed << " " << opt << ": " << toString(r.status) << " "
                      << r.message;
        continue;
      }
      ++successes;
      expectValid(in, r.value, *be, "maze seed " + std::to_string(seed) + " " + opt);
      EXPECT_EQ(r.value.numPieces(), in.corridor.size());
    }
  }
  EXPECT_EQ(successes, runs);
}

TEST(Gcopter, ObstacleLikeRandomPolytopes) {
  for (uint64_t seed = 100; seed < 106; ++seed) {
    Rng rng(seed);
    ObstacleCorridorSpec spec;
    spec.polytopes = 4 + static_cast<int>(rng.integer(0, 6));
    const BackEndInput in = makeObstacleCorridor(rng, spec);
    auto be = makeBackEnd();
    const auto r = be->optimize(in, StopCondition());
    ASSERT_TRUE(r.ok()) << "seed " << seed << ": " << r.message;
    expectValid(in, r.value, *be, "obstacle seed " + std::to_string(seed));
  }
}

TEST(Gcopter, MovingStartState) {
  // Replanning from a moving state: 2 m/s along the corridor, a little acceleration.
  Rng rng(77);
  BackEndInput in = makeMazeCorridor(rng);
  in.start.vel = 2.0 * (in.reference.positions[1] - in.reference.positions[0]).normalized();
  in.start.acc = Vec3(0.0, 0.0, 0.5);
  auto be = makeBackEnd();
  const auto r = be->optimize(in, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  expectValid(in, r.value, *be, "moving start");
  EXPECT_NEAR((r.value.evaluate(0.0, 1) - in.start.vel).norm(), 0.0, 1e-9);
  EXPECT_NEAR((r.value.evaluate(0.0, 2) - in.start.acc).norm(), 0.0, 1e-9);
}

TEST(Gcopter, PrunesPolytopesThePathBarelyCrosses) {
  // A 6 cm thick box between two overlapping boxes: the shortest path crosses it for less
  // than prune_length, and the neighbours overlap, so it is dropped.
  const BackEndInput in = makeBoxCorridor({{Vec3(0, -1, 0), Vec3(4, 1, 2)},
                                           {Vec3(3.97, -0.5, 0.5), Vec3(4.03, 0.5, 1.5)},
                                           {Vec3(3.5, -1, 0), Vec3(8, 1, 2)}},
                                          Vec3(1, 0, 1), Vec3(7, 0, 1));
  auto be = makeBackEnd();
  const auto r = be->optimize(in, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.stats.at("pruned"), 1.0);
  EXPECT_EQ(r.value.numPieces(), 2u);
  expectValid(in, r.value, *be, "pruned");
}

TEST(Gcopter, OverlapVerticesAreThoseOfTheFullIntersection) {
  // The problem drops faces that hold on the other polytope's axis-aligned bounds before it
  // enumerates an overlap; the vertices must be those of the full intersection (a face
  // dropped wrongly would add vertices outside it). Corridors of the product on generated
  // maps and synthetic ones; pruning off, so every neighbouring pair is an overlap.
  PipelineConfig cfg;
  cfg.pipeline.frontend_timeout = 5.0;
  std::vector<BackEndInput> inputs;
  for (const char* type : {"maze", "obstacles"})
    for (uint64_t seed : {3, 4}) {
      const EpisodeResult e =
          testing_util::episodeOnGeneratedMap(type, seed, "jps", "gcopter", cfg);
      ASSERT_GE(e.corridor.size(), 2u) << type << seed;
      BackEndInput in;
      in.start.pos = e.path.positions.front();
      in.goal.pos = e.path.positions.back();
      in.reference = e.path;
      in.corridor = e.corridor;
      inputs.push_back(in);
    }
  Rng rng(5);
  for (int i = 0; i < 4; ++i) inputs.push_back(makeMazeCorridor(rng, MazeCorridorSpec()));
  GcopterParams params;
  params.prune_length = 0.0;
  int compared = 0;
  for (size_t c = 0; c < inputs.size(); ++c) {
    const auto& polys = inputs[c].corridor.polytopes;
    GcopterProblem prob;
    ASSERT_TRUE(prob.setup(inputs[c], params).ok()) << "input " << c;
    ASSERT_EQ(prob.overlapVertices().size() + 1, polys.size());
    for (size_t i = 0; i + 1 < polys.size(); ++i) {
      const auto ref = enumerateVertices(intersect(polys[i], polys[i + 1]), params.vertex_tol);
      ASSERT_TRUE(ref.ok()) << ref.message;
      const Eigen::Matrix3Xd& got = prob.overlapVertices()[i];
      ASSERT_EQ(got.cols(), ref.value.cols()) << "input " << c << " overlap " << i;
      for (int a = 0; a < got.cols(); ++a) {
        double nearest = INFINITY;
        for (int b = 0; b < ref.value.cols(); ++b)
          nearest = std::min(nearest, (got.col(a) - ref.value.col(b)).norm());
        EXPECT_LE(nearest, 1e-9) << "input " << c << " overlap " << i << " vertex " << a;
      }
      ++compared;
    }
  }
  EXPECT_GE(compared, 40);
}

TEST(Gcopter, SplitsLongPolytopesIntoSeveralPieces) {
  const BackEndInput in = makeBoxCorridor(
      {{Vec3(-0.5, -0.5, 0.5), Vec3(8.5, 0.5, 2.5)}, {Vec3(7.5, -0.5, 0.5), Vec3(8.5, 8.5, 2.5)}},
      Vec3(0, 0, 1), Vec3(8, 8, 1));
  auto be = makeBackEnd();
  ASSERT_EQ(be->configure("max_piece_length: 2.0"), "");
  const auto r = be->optimize(in, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.value.numPieces(), 4u);
  expectValid(in, r.value, *be, "split");
}

TEST(Gcopter, InfeasibleAndMalformedInputFailCleanly) {
  auto be = makeBackEnd();
  // Gap of 0.2 m between the boxes: the overlap is empty.
  BackEndInput gap =
      makeBoxCorridor({{Vec3(0, -1, 0), Vec3(4, 1, 2)}, {Vec3(4.2, -1, 0), Vec3(8, 1, 2)}},
                      Vec3(1, 0, 1), Vec3(7, 0, 1));
  auto r = be->optimize(gap, StopCondition());
  EXPECT_EQ(r.status, Status::kInfeasible);
  EXPECT_NE(r.message.find("do not overlap"), std::string::npos) << r.message;
  EXPECT_TRUE(r.value.empty());
  // Start outside the first polytope.
  BackEndInput out =
      makeBoxCorridor({{Vec3(0, -1, 0), Vec3(4, 1, 2)}}, Vec3(-1, 0, 1), Vec3(3, 0, 1));
  EXPECT_EQ(be->optimize(out, StopCondition()).status, Status::kInfeasible);
  // Empty corridor, NaN start, NaN polytope.
  BackEndInput empty = out;
  empty.corridor.polytopes.clear();
  EXPECT_EQ(be->optimize(empty, StopCondition()).status, Status::kInvalidInput);
  BackEndInput nan =
      makeBoxCorridor({{Vec3(0, -1, 0), Vec3(4, 1, 2)}}, Vec3(1, 0, 1), Vec3(3, 0, 1));
  nan.start.vel.x() = std::nan("");
  EXPECT_EQ(be->optimize(nan, StopCondition()).status, Status::kInvalidInput);
  nan = makeBoxCorridor({{Vec3(0, -1, 0), Vec3(4, 1, 2)}}, Vec3(1, 0, 1), Vec3(3, 0, 1));
  nan.corridor.polytopes[0].b(2) = std::nan("");
  EXPECT_EQ(be->optimize(nan, StopCondition()).status, Status::kInvalidInput);
  nan.corridor.polytopes[0].b(2) = 1.0;
  nan.limits.v_max = -1.0;
  EXPECT_EQ(be->optimize(nan, StopCondition()).status, Status::kInvalidInput);
}

TEST(Gcopter, PostCheckFailureNamesTheConstraint) {
  // Without a speed penalty and without retries the time weight drives the speed past the
  // limit: the post-check must refuse the result and say so.
  const BackEndInput in =
      makeBoxCorridor({{Vec3(-1, -1, 0), Vec3(31, 1, 3)}}, Vec3(0, 0, 1), Vec3(30, 0, 1));
  GcopterParams p;
  p.weight_speed = 0.0;
  p.max_retries = 0;
  p.time_weight = 1000.0;
  GcopterBackEnd be;
  ASSERT_EQ(be.setParams(p), "");
  const auto r = be.optimize(in, StopCondition());
  EXPECT_EQ(r.status, Status::kValidationFailed);
  EXPECT_NE(r.message.find("speed"), std::string::npos) << r.message;
  EXPECT_TRUE(r.value.empty());
}

TEST(Gcopter, PostCheckUsesTheInflatedMap) {
  // The corridor claims free space that the map says is occupied (an inconsistent corridor):
  // the optimiser is happy, the post-check is not.
  BackEndInput in =
      makeBoxCorridor({{Vec3(-1, -1, 0.5), Vec3(11, 1, 2.5)}}, Vec3(0, 0, 1), Vec3(10, 0, 1));
  GridSpec spec;
  spec.origin = Vec3(-2, -2, 0);
  spec.size = Vec3(14, 4, 3);
  auto grid = VoxelGrid::create(spec);
  ASSERT_TRUE(grid.ok());
  auto be = makeBackEnd();
  in.map = std::make_shared<VoxelGrid>(grid.value);
  const auto free_run = be->optimize(in, StopCondition());
  ASSERT_TRUE(free_run.ok()) << free_run.message;
  std::vector<Vec3> wall;
  for (double y = -1.0; y <= 1.0; y += 0.05)
    for (double z = 0.5; z <= 2.5; z += 0.05) wall.emplace_back(5.0, y, z);
  grid.value.insertPoints(wall);
  in.map = std::make_shared<VoxelGrid>(grid.value);
  const auto r = be->optimize(in, StopCondition());
  EXPECT_EQ(r.status, Status::kValidationFailed);
  EXPECT_NE(r.message.find("map"), std::string::npos) << r.message;
}

TEST(Gcopter, DeterministicBitwise) {
  Rng rng(42);
  MazeCorridorSpec spec;
  spec.polytopes = 12;
  const BackEndInput in = makeMazeCorridor(rng, spec);
  for (const char* opt : {"lbfgs", "ceres"}) {
    auto a = makeBackEnd(opt)->optimize(in, StopCondition());
    auto b = makeBackEnd(opt)->optimize(in, StopCondition());
    ASSERT_TRUE(a.ok() && b.ok()) << a.message << " / " << b.message;
    ASSERT_EQ(a.value.numPieces(), b.value.numPieces());
    EXPECT_EQ(a.stats.at("iterations"), b.stats.at("iterations"));
    for (size_t i = 0; i < a.value.numPieces(); ++i) {
      EXPECT_EQ(std::memcmp(&a.value.durations()[i], &b.value.durations()[i], sizeof(double)), 0);
      const auto& ca = a.value.coeffs()[i];
      const auto& cb = b.value.coeffs()[i];
      EXPECT_EQ(std::memcmp(ca.data(), cb.data(), sizeof(double) * ca.size()), 0) << opt;
    }
  }
}

TEST(Gcopter, StopConditionIsHonoured) {
  Rng rng(1);
  const BackEndInput in = makeMazeCorridor(rng);
  auto be = makeBackEnd();
  EXPECT_EQ(be->optimize(in, StopCondition::afterSeconds(-1.0)).status, Status::kTimeout);
  StopCondition c;
  c.cancel();
  EXPECT_EQ(be->optimize(in, c).status, Status::kCancelled);
  // A 100 us budget expires during setup or optimisation (a 14-box problem needs tens of
  // iterations of ~50 us each): a clean timeout, no trajectory.
  const auto r = be->optimize(in, StopCondition::afterSeconds(1e-4));
  EXPECT_EQ(r.status, Status::kTimeout) << r.message;
  EXPECT_TRUE(r.value.empty());
}
