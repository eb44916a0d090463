// ALTRO-style back-end: the solver's margins (corridor_margin, limit_margin) never make the
// problem infeasible where the reference itself is feasible, and SST references on obstacle
// maps (near v_max, through thin polytope overlaps) converge and pass the independent checks.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/backend/altro/altro.h"
#include "quadplan/backend/altro/solver.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/mapgen/mapgen.h"
#include "altro_test_util.h"
#include "episode_test_util.h"
#include "test_util.h"

using namespace quadplan;
using namespace quadplan::altro;

TEST(AltroMargins, CorridorMarginKeepsTheReferenceInsideAThinOverlap) {
  // Two boxes that overlap by 2 cm around the reference position of knot j, which lies in
  // both time windows and gets their intersection. Shrunk by the full corridor_margin (2 cm)
  // the intersection is empty and the AL loop stalls 1 cm outside; shrunk by at most half the
  // reference's distance to each face it is a 1 cm slab around the reference.
  AltroParams params;
  ASSERT_DOUBLE_EQ(params.corridor_margin, 0.02);
  const VehicleModel vehicle;
  const QuadModel model(vehicle);
  const Vec3 a(0, 0, 1), b(3, 0, 1);
  const std::vector<StateVec> ref = testing_util::minimumJerkReference(model, params, a, b, 3.0);
  const int N = static_cast<int>(ref.size()) - 1;
  const int j = N / 2;
  const double xj = ref[j](kP);
  const Polytope first = Polytope::fromBox({Vec3(-1, -1, 0), Vec3(xj + 0.01, 1, 2)});
  const Polytope second = Polytope::fromBox({Vec3(xj - 0.01, -1, 0), Vec3(4, 1, 2)});
  std::vector<Polytope> polys(N + 1);
  for (int k = 0; k <= N; ++k)
    polys[k] = k < j ? first : k > j ? second : intersect(first, second);
  AltroProblem p;
  std::vector<bool> switch_knots(N + 1, false);
  switch_knots[j] = true;
  ASSERT_EQ(p.setupDirect(vehicle, params, model.hoverState(a), b, ref, polys, 3.0,
                          switch_knots),
            "");
  AlIlqrSolver s(p);
  const SolveReport r = s.solve(trackingInitialGuess(p), StopCondition());
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LE(r.violation, params.constraint_tol);
  EXPECT_TRUE(intersect(first, second).contains(s.states()[j].segment<3>(kP), 1e-6));
}

namespace {
// A box around the flight from (0, 0, 1) to (3, 0, 1) whose tip at the start is pinched by two
// faces, as where two obstacles are near the end of a corridor's first seed segment: the
// start lies on z <= 1 + 0.1 x, and z >= 1 - gap - 0.1 x leaves a slab `gap` thick there
// that widens by 0.2 m per m of x.
Polytope pinchedStart(double gap) {
  Polytope P = Polytope::fromBox({Vec3(-0.5, -0.5, 0.2), Vec3(3.5, 0.5, 1.8)});
  P.addHalfspace(Vec3(-0.1, 0, 1), 1.0);
  P.addHalfspace(Vec3(-0.1, 0, -1), -(1.0 - gap));
  return P;
}
}  // namespace

TEST(AltroMargins, StartOnAFaceOfAPinchedTipConverges) {
  // The start on a face and 1.8 cm from another (obstacle map seed 1799170003 after JPS:
  // the flown sweep's `knot 1 of 166` failures). Shrunk by the full 2 cm the start's
  // neighbourhood is empty, and knot 1, 0.1 s after a start at rest, cannot reach the part of
  // the slab 4 cm thick: the AL loop stalled at knot 1. Two references: minimum jerk (slow
  // start), and constant speed from t = 0 (JPS's and RRT*'s timing), which is 4 cm deep
  // after 2 knots while the vehicle is still near the start (a margin that returned once the
  // reference was deep stalled at knot 2: obstacle map 27 after RRT*).
  AltroParams params;
  ASSERT_DOUBLE_EQ(params.corridor_margin, 0.02);
  const VehicleModel vehicle;
  const QuadModel model(vehicle);
  const Vec3 a(0, 0, 1), b(3, 0, 1);
  const Polytope P = pinchedStart(0.018);
  ASSERT_TRUE(P.contains(a, 1e-12));
  std::vector<StateVec> constant_speed;
  const double speed = 1.3, T = (b - a).norm() / speed;
  for (int k = 0; k * params.dt < T + 1.0; ++k) {
    const double t = std::min(k * params.dt, T);
    constant_speed.push_back(model.hoverState(a + t * speed * (b - a).normalized()));
    if (k * params.dt < T) constant_speed.back().segment<3>(kV) = speed * (b - a).normalized();
  }
  for (const auto& ref : {testing_util::minimumJerkReference(model, params, a, b, 3.0),
                          constant_speed}) {
    const int N = static_cast<int>(ref.size()) - 1;
    AltroProblem p;
    ASSERT_EQ(p.setupDirect(vehicle, params, model.hoverState(a), b, ref,
                            std::vector<Polytope>(N + 1, P), 3.0),
              "");
    AlIlqrSolver s(p);
    const SolveReport r = s.solve(trackingInitialGuess(p), StopCondition());
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_FALSE(r.acceptable);
    EXPECT_LE(r.violation, params.constraint_tol);
    for (const StateVec& x : s.states()) EXPECT_TRUE(P.contains(x.segment<3>(kP), 1e-6));
    // A face far from the start keeps the full margin: 1 cm inside the box's end x <= 3.5
    // violates a row at knot N / 2.
    Eigen::VectorXd c(p.numConstraints(N / 2));
    p.constraints(N / 2, model.hoverState(Vec3(3.49, 0, 1)), p.hoverInput(), &c);
    EXPECT_GT(c.segment(8, P.numFaces()).maxCoeff(), 0.0);
  }
}

TEST(AltroMargins, StartOutsideThePolytopeStillFails) {
  // The relaxation keeps what the start allows; a start 5 cm outside a face (z <= 0.95) is
  // no start the dynamics can leave in time: a clean failure, no NaN.
  AltroParams params;
  params.max_outer_iterations = 6;
  const VehicleModel vehicle;
  const QuadModel model(vehicle);
  const Vec3 a(0, 0, 1), b(3, 0, 0.9);
  const std::vector<StateVec> ref = testing_util::minimumJerkReference(model, params, a, b, 3.0);
  const int N = static_cast<int>(ref.size()) - 1;
  Polytope P = Polytope::fromBox({Vec3(-0.5, -0.5, 0.2), Vec3(3.5, 0.5, 0.95)});
  AltroProblem p;
  ASSERT_EQ(p.setupDirect(vehicle, params, model.hoverState(a), b, ref,
                          std::vector<Polytope>(N + 1, P), 3.0),
            "");
  AlIlqrSolver s(p);
  const SolveReport r = s.solve(trackingInitialGuess(p), StopCondition());
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(std::isfinite(r.violation));
  EXPECT_GT(r.violation, 1e-3);
  for (const auto& x : s.states()) EXPECT_TRUE(x.allFinite());
}

TEST(AltroMargins, StartsOnPinchedCorridorTipsOfObstacleMapsSucceed) {
  // The two obstacle maps of the flown sweep whose ALTRO runs stalled at knot 1 (start near
  // the floor or the ceiling, on a face of the first polytope).
  struct Case {
    uint64_t map_seed, seed;
    Vec3 start, goal;
  };
  const Case cases[] = {{1799170003, 1958934606, {-3.95, 4.05, 0.55}, {9.25, -1.05, 3.45}},
                        {156459557, 1863316625, {-5.65, 2.05, 4.25}, {8.75, 1.85, 4.35}}};
  PipelineConfig cfg;
  cfg.pipeline.frontend_timeout = 5.0;
  cfg.pipeline.corridor_timeout = 5.0;
  for (const Case& c : cases) {
    const PlanningMap pm = testing_util::planningMapOfGenerated("obstacles", c.map_seed, cfg);
    EpisodeRequest req;
    req.start.pos = c.start;
    req.goal.pos = c.goal;
    req.frontend = "jps";
    req.backend = "altro";
    req.seed = c.seed;
    const EpisodeResult e = runEpisode(pm, req, cfg);
    ASSERT_EQ(e.stages.count("backend"), 1u) << c.map_seed << " " << e.status;
    EXPECT_TRUE(e.success()) << c.map_seed << ": " << e.status << " "
                             << e.stages.at("backend").message;
    EXPECT_TRUE(e.check && e.check->ok) << c.map_seed;
    EXPECT_TRUE(e.verify && e.verify->ok) << c.map_seed;
  }
}

TEST(AltroMargins, SpeedBoundLeavesHeadroomAboveTheReference) {
  // A reference at 0.95 v_max: the speed row allows up to v_max, not only 0.9 v_max (the
  // knots must catch up after corners); a slow reference keeps the full limit_margin.
  AltroParams params;
  const VehicleModel vehicle;
  const QuadModel model(vehicle);
  const double v_max = 3.0;
  const Box box{Vec3(-10, -10, -10), Vec3(10, 10, 10)};
  auto speedRow = [&](double v_ref, double v) {
    std::vector<StateVec> ref(11, model.hoverState(Vec3::Zero()));
    ref[5].segment<3>(kV) = Vec3(v_ref, 0, 0);
    AltroProblem p;
    EXPECT_EQ(p.setupDirect(vehicle, params, ref[0], Vec3::Zero(), ref,
                            std::vector<Polytope>(11, Polytope::fromBox(box)), v_max),
              "");
    StateVec x = model.hoverState(Vec3::Zero());
    x.segment<3>(kV) = Vec3(v, 0, 0);
    Eigen::VectorXd c(p.numConstraints(1));
    p.constraints(1, x, p.hoverInput(), &c);
    return c(8 + 6);  // after 8 thrust rows and the box's 6 faces
  };
  EXPECT_LE(speedRow(0.95 * v_max, 0.99 * v_max), 0.0);
  EXPECT_GT(speedRow(0.95 * v_max, 1.01 * v_max), 0.0);
  EXPECT_GT(speedRow(0.5 * v_max, 0.92 * v_max), 0.0);
  EXPECT_LE(speedRow(0.5 * v_max, 0.89 * v_max), 0.0);
}

TEST(AltroMargins, SstReferencesOnObstacleMapsConvergeAndPassTheChecks) {
  // bench_altro's obstacle maps 2 and 3 with SST: before the margin rules the AL loop stalled
  // at 3.4 mm (thin overlap) and 2.7 cm (knots behind the time windows at 0.9 v_max).
  PipelineConfig cfg;
  cfg.pipeline.frontend_timeout = 5.0;
  cfg.pipeline.corridor_timeout = 5.0;
  int reached = 0;
  for (uint64_t seed : {2, 3}) {
    const EpisodeResult e =
        testing_util::episodeOnGeneratedMap("obstacles", seed, "sst", "altro", cfg);
    if (e.stages.count("backend") == 0) continue;  // front-end or corridor failed
    ++reached;
    EXPECT_TRUE(e.success()) << "seed " << seed << ": " << e.status;
    if (!e.success()) continue;
    EXPECT_TRUE(e.check && e.check->ok) << seed;
    EXPECT_TRUE(e.verify && e.verify->ok) << seed;
  }
  EXPECT_GE(reached, 1);
}
