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
