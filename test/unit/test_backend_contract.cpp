// The back-end contract, checked for every back-end in backEndRegistry() (gcopter, altro):
// naming and parameters, success on simple corridors with a timed reference and a result
// that passes the shared post-check, clean failures (stop conditions, bad and infeasible
// input: a status, never NaN or a crash), determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/backend/backend.h"
#include "quadplan/check/trajectory_check.h"
#include "quadplan/frontend/time_parametrization.h"
#include "test_util.h"

using namespace quadplan;

namespace {

// Box corridor through waypoints, the reference time-parametrised by the pipeline's own
// function, each box's time window from where the reference is inside it.
BackEndInput boxInput(const std::vector<Box>& boxes, const std::vector<Vec3>& waypoints) {
  BackEndInput in;
  Path geo;
  geo.positions = waypoints;
  auto timed = timeParametrize(geo, in.limits);
  testing_util::requireOk(timed);
  in.reference = timed.value;
  in.start.pos = waypoints.front();
  in.goal.pos = waypoints.back();
  const Trajectory ref = timedPathToTrajectory(in.reference);
  for (const Box& b : boxes) {
    in.corridor.polytopes.push_back(Polytope::fromBox(b));
    double t0 = INFINITY, t1 = -INFINITY;
    for (double t = 0.0; t <= ref.duration() + 1e-9; t += 0.01)
      if (b.contains(ref.evaluate(t), 1e-9)) t0 = std::min(t0, t), t1 = std::max(t1, t);
    in.corridor.time_windows.emplace_back(t0, t1);
  }
  return in;
}

BackEndInput straightInput() {
  return boxInput({{Vec3(-1, -1, 0), Vec3(7, 1, 2)}}, {Vec3(0, 0, 1), Vec3(6, 0, 1)});
}
BackEndInput lInput() {
  return boxInput({{Vec3(-0.6, -0.6, 0.4), Vec3(6.6, 0.6, 1.6)},
                   {Vec3(5.4, -0.6, 0.4), Vec3(6.6, 6.6, 1.6)}},
                  {Vec3(0, 0, 1), Vec3(6, 0, 1), Vec3(6, 6, 1)});
}

// The shared post-check with the pipeline's default limits (independent of the back-end's
// own configuration), against the corridor.
void expectPassesCheck(const BackEndInput& in, const Trajectory& traj, const std::string& what) {
  CheckTarget target;
  target.start = in.start;
  target.goal = in.goal;
  target.corridor = &in.corridor;
  target.vehicle = in.vehicle;
  TrajectoryLimits limits;
  limits.v_max = in.limits.v_max;
  TrajectoryCheckParams params;
  params.sample_dt = 5e-4;
  const TrajectoryCheckReport rep = checkTrajectory(traj, target, limits, params);
  EXPECT_TRUE(rep.ok) << what << ": " << rep.message;
  EXPECT_LT(traj.evaluate(traj.duration(), 1).norm(), 0.1) << what;
}

class BackEndContract : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<BackEnd> make() {
    auto be = backEndRegistry().create(GetParam());
    EXPECT_TRUE(be);
    return be;
  }
};

}  // namespace

TEST_P(BackEndContract, NameAndParameters) {
  auto be = make();
  EXPECT_EQ(be->name(), GetParam());
  EXPECT_FALSE(be->paramInfo().empty());
  const std::string yaml = be->paramsYaml();
  EXPECT_EQ(be->configure(yaml), "");
  EXPECT_EQ(be->paramsYaml(), yaml);
  EXPECT_NE(be->configure("[unclosed"), "");
  EXPECT_NE(be->configure("no_such_parameter: 1"), "");
  EXPECT_EQ(be->paramsYaml(), yaml);  // rejected configurations leave the parameters alone
}

TEST_P(BackEndContract, StraightBoxAndLCorridorSucceed) {
  for (const auto& [what, in] : {std::make_pair("straight", straightInput()),
                                 std::make_pair("L", lInput())}) {
    auto be = make();
    const auto r = be->optimize(in, StopCondition());
    ASSERT_TRUE(r.ok()) << GetParam() << " " << what << ": " << r.message;
    expectPassesCheck(in, r.value, GetParam() + " " + what);
    EXPECT_GT(r.stats.at("time"), 0.0);
    EXPECT_TRUE(r.stats.count("iterations"));
  }
}

TEST_P(BackEndContract, StopConditionsGiveTimeoutOrCancelled) {
  auto be = make();
  const BackEndInput in = lInput();
  EXPECT_EQ(be->optimize(in, StopCondition::afterSeconds(-1.0)).status, Status::kTimeout);
  StopCondition c;
  c.cancel();
  const auto r = be->optimize(in, c);
  EXPECT_EQ(r.status, Status::kCancelled);
  EXPECT_TRUE(r.value.empty());
}

TEST_P(BackEndContract, BadAndInfeasibleInputFailCleanly) {
  auto be = make();
  BackEndInput nan_start = straightInput();
  nan_start.start.pos.x() = NAN;
  auto r = be->optimize(nan_start, StopCondition());
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.message.empty());

  BackEndInput empty = straightInput();
  empty.corridor = Corridor();
  EXPECT_FALSE(be->optimize(empty, StopCondition()).ok());

  // Goal 3 m outside the only box.
  BackEndInput outside = straightInput();
  outside.goal.pos = Vec3(6, 4, 1);
  r = be->optimize(outside, StopCondition());
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.value.empty());
  for (const auto& kv : r.stats) EXPECT_TRUE(std::isfinite(kv.second)) << kv.first;
}

TEST_P(BackEndContract, Deterministic) {
  const BackEndInput in = lInput();
  const auto a = make()->optimize(in, StopCondition());
  const auto b = make()->optimize(in, StopCondition());
  // A reused instance answers as a fresh one: the planner nodes keep their configured
  // back-end between requests (ConfiguredPlanners).
  auto reused = make();
  ASSERT_TRUE(reused->optimize(straightInput(), StopCondition()).ok());
  const auto c = reused->optimize(in, StopCondition());
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a.value.duration(), b.value.duration());
  ASSERT_EQ(a.value.duration(), c.value.duration());
  for (double t = 0.0; t < a.value.duration(); t += 0.37) {
    EXPECT_EQ(a.value.evaluate(t), b.value.evaluate(t)) << t;
    EXPECT_EQ(a.value.evaluate(t), c.value.evaluate(t)) << t;
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackEnds, BackEndContract,
                         ::testing::ValuesIn(backEndRegistry().names()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });
