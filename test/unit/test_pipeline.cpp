// End to end on generated maps: JPS -> corridor -> GCOPTER (and the timed reference), every
// success re-verified here by an independent sampler against the raw map and the limits.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/flight.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/core/rng.h"
#include "quadplan/mapgen/mapgen.h"
#include "test_util.h"

using namespace quadplan;

namespace {
struct Case {
  GeneratedMap map;
  PlanningMap planning;
};

Case makeCase(const std::string& type, uint64_t seed) {
  Case c;
  auto m = generateMap(type, seed, MapGenParams(), nullptr, productMapGenHooks(MapGenParams()));
  testing_util::requireOk(m);
  c.map = m.value;
  PipelineParams p;
  p.grid = c.map.box;
  auto pm = buildPlanningMap(c.map.points, p, VehicleModel().radius);
  testing_util::requireOk(pm);
  c.planning = pm.value;
  return c;
}

// Independent of the back-end's and the pipeline's own checks: the vehicle sphere against the
// raw occupancy, speed, and the end point, sampled every 2 ms.
void verify(const EpisodeResult& e, const Case& c, const PipelineConfig& cfg) {
  ASSERT_FALSE(e.trajectory.empty());
  const SphereCollisionChecker sphere(*c.planning.raw, cfg.vehicle.radius);
  const double T = e.trajectory.duration();
  for (double t = 0.0; t <= T; t += 2e-3) {
    const Vec3 p = e.trajectory.evaluate(t);
    ASSERT_TRUE(p.allFinite());
    ASSERT_TRUE(c.planning.raw->inBounds(p)) << "left the map at t = " << t;
    ASSERT_FALSE(sphere.collides(p)) << "collision at t = " << t << ": " << p.transpose();
    ASSERT_LE(e.trajectory.evaluate(t, 1).norm(), cfg.pipeline.limits.v_max * 1.05) << t;
  }
  EXPECT_LE((e.trajectory.evaluate(T) - c.map.goal.pos).norm(),
            cfg.pipeline.goal_tolerance + 1e-9);
  EXPECT_LT(e.trajectory.evaluate(T, 1).norm(), 0.1);
}
}  // namespace

TEST(Pipeline, JpsGcopterOnGeneratedMaps) {
  const PipelineConfig cfg;
  int successes = 0, runs = 0;
  for (const char* type : {"maze", "obstacles"})
    for (uint64_t seed : {1, 2, 3}) {
      const Case c = makeCase(type, seed);
      EpisodeRequest req;
      req.start.pos = c.map.start.pos;
      req.goal.pos = c.map.goal.pos;
      req.frontend = "jps";
      req.backend = "gcopter";
      req.seed = seed;
      const EpisodeResult e = runEpisode(c.planning, req, cfg);
      ++runs;
      // JPS is complete and every generated map passed the JPS feasibility filter.
      ASSERT_EQ(e.stages.at("frontend").status, Status::kSuccess) << type << seed;
      if (!e.success()) {
        ADD_FAILURE() << type << " " << seed << ": " << e.status << " "
                      << e.stages.rbegin()->second.message;
        continue;
      }
      ++successes;
      verify(e, c, cfg);
      EXPECT_GT(e.corridor.size(), 0u);
      EXPECT_EQ(e.check->ok, true);
    }
  EXPECT_EQ(successes, runs);
}

TEST(Pipeline, TimedReferenceBackEndAndFlight) {
  PipelineConfig cfg;
  cfg.flight.profile = "ideal";  // the 5 cm bound is the ideal tracker's
  const Case c = makeCase("maze", 4);
  EpisodeRequest req;
  req.start.pos = c.map.start.pos;
  req.goal.pos = c.map.goal.pos;
  req.frontend = "jps";
  req.backend = "none";
  req.fly = true;
  const EpisodeResult e = runEpisode(c.planning, req, cfg);
  ASSERT_TRUE(e.success()) << e.status;
  verify(e, c, cfg);
  ASSERT_TRUE(e.flight.has_value());
  EXPECT_FALSE(e.flight->crashed) << e.flight->crash_reason;
  EXPECT_TRUE(e.flight->reached_goal);
  EXPECT_LT(e.flight->tracking_error_mean, 0.05);
}

// The mocap flight's noise and gusts come from the run seed (a bug flew every run with seed 0):
// the same seed flies the same flight, another seed another one.
TEST(Pipeline, FlightDisturbancesFollowTheRunSeed) {
  PipelineConfig cfg;
  cfg.flight.profile = "mocap";
  const Case c = makeCase("obstacles", 5);
  auto fly = [&](uint64_t seed) {
    EpisodeRequest req;
    req.start.pos = c.map.start.pos;
    req.goal.pos = c.map.goal.pos;
    req.frontend = "jps";  // deterministic: the seed changes only the flight
    req.backend = "gcopter";
    req.fly = true;
    req.seed = seed;
    const EpisodeResult e = runEpisode(c.planning, req, cfg);
    EXPECT_TRUE(e.success()) << e.status;
    return e.flight ? e.flight->tracking_error_mean : -1.0;
  };
  const double a = fly(11), b = fly(11), other = fly(12);
  ASSERT_GT(a, 0.0);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
}

TEST(Pipeline, FailuresAreStatusesNamingTheStage) {
  const PipelineConfig cfg;
  const Case c = makeCase("maze", 1);
  EpisodeRequest req;
  req.start.pos = c.map.start.pos;
  req.goal.pos = c.map.goal.pos;
  req.frontend = "nope";
  req.backend = "gcopter";
  EpisodeResult e = runEpisode(c.planning, req, cfg);
  EXPECT_EQ(e.status, "frontend:unknown_name");
  req.frontend = "jps";
  req.backend = "nope";
  e = runEpisode(c.planning, req, cfg);
  EXPECT_EQ(e.status, "backend:unknown_name");
  req.backend = "gcopter";
  req.start.pos = Vec3(-9.95, -4.0, 1.0);  // inside the inflated border wall
  e = runEpisode(c.planning, req, cfg);
  EXPECT_EQ(e.status, "frontend:start_in_collision");
  EXPECT_TRUE(e.trajectory.empty());
  auto bad = PipelineConfig::fromYaml("{volcano: {x: 1}}");
  EXPECT_EQ(bad.status, Status::kInvalidInput);
  EXPECT_NE(bad.message.find("volcano"), std::string::npos);
  EXPECT_TRUE(PipelineConfig::fromYaml("{gcopter: {time_weight: 30}, pipeline: {inflation: 0.2}}").ok());
}

TEST(Pipeline, ConfigSectionsReachTheStages) {
  // time_parametrization is read (a jerk bound changes the reference), and the speed limit is
  // stated once.
  auto slow = PipelineConfig::fromYaml("{time_parametrization: {max_jerk: 1.0}}");
  ASSERT_TRUE(slow.ok()) << slow.message;
  EXPECT_DOUBLE_EQ(slow.value.time_param.max_jerk, 1.0);
  const Case c = makeCase("maze", 2);
  auto jps = frontEndRegistry().create("jps");
  auto fast = runFrontEndStage(*jps, c.planning, c.map.start, c.map.goal, 0, PipelineConfig());
  auto slowed = runFrontEndStage(*jps, c.planning, c.map.start, c.map.goal, 0, slow.value);
  ASSERT_TRUE(fast.ok() && slowed.ok());
  EXPECT_GT(slowed.value.times.back(), fast.value.times.back());
  auto v = PipelineConfig::fromYaml("{pipeline: {limits: {v_max: 2.0}}}");
  ASSERT_TRUE(v.ok());
  EXPECT_DOUBLE_EQ(v.value.limits.v_max, 2.0);
  EXPECT_EQ(PipelineConfig::fromYaml("{limits: {v_max: 5.0}}").status, Status::kInvalidInput);
}

namespace {
// A small box with the given obstacle points, planned with the given inflation.
PlanningMap boxMap(const std::vector<Vec3>& pts, const GridSpec& grid, double inflation) {
  PipelineParams p;
  p.grid = grid;
  p.inflation = inflation;
  auto m = buildPlanningMap(pts, p, VehicleModel().radius);
  EXPECT_TRUE(m.ok()) << m.message;
  return m.value;
}

Trajectory straight(const Vec3& a, const Vec3& b, double T) {
  return testing_util::restToRest(a, b, T);
}

Path endpoints(const Trajectory& t) {
  Path p;
  p.positions = {t.evaluate(0.0), t.evaluate(t.duration())};
  p.times = {0.0, t.duration()};
  return p;
}
}  // namespace

TEST(Pipeline, FlownRunSucceedsOnlyIfItNeitherCrashedNorMissedTheGoal) {
  PipelineConfig cfg;
  const Case c = makeCase("maze", 4);
  EpisodeRequest req;
  req.start.pos = c.map.start.pos;
  req.goal.pos = c.map.goal.pos;
  req.frontend = "jps";
  req.backend = "none";
  req.fly = true;
  // Any tracking error counts as divergence: the flight crashes after a valid plan.
  cfg.flight.divergence_error = 1e-9;
  EpisodeResult e = runEpisode(c.planning, req, cfg);
  ASSERT_TRUE(e.check && e.check->ok) << e.status;
  ASSERT_TRUE(e.flight.has_value());
  EXPECT_TRUE(e.flight->crashed);
  EXPECT_FALSE(e.success());
  EXPECT_EQ(e.status, "flight:crashed");
  EXPECT_EQ(e.failed_stage, "flight");
  // (A missed goal, flight:goal_not_reached, needs a goal region the plan reaches and the
  // flight does not; with one goal tolerance for both, Flight.GoalRegion covers reached_goal.)
  cfg.flight = FlightOptions();
  cfg.flight.profile = "ideal";
  // Not flown: the plan alone decides.
  req.fly = false;
  e = runEpisode(c.planning, req, cfg);
  EXPECT_TRUE(e.success()) << e.status;
}

TEST(Pipeline, CollisionFreeMeansRobotRadiusFromTheRawPointsWhateverTheInflation) {
  GridSpec grid;
  grid.origin = Vec3(0, 0, 0);
  grid.size = Vec3(3, 3, 3);
  Rng rng(11);
  std::vector<Vec3> pts;
  for (int i = 0; i < 60; ++i)
    pts.emplace_back(rng.uniform(0.5, 2.5), rng.uniform(0.5, 2.5), rng.uniform(0.5, 2.5));
  for (double inflation : {0.0, 0.3}) {
    const PlanningMap m = boxMap(pts, grid, inflation);
    int free_samples = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 p(rng.uniform(0, 3), rng.uniform(0, 3), rng.uniform(0, 3));
      double d = INFINITY;
      for (const Vec3& q : pts) d = std::min(d, (p - q).norm());
      if (!m.collision->pointCollides(p)) {
        ++free_samples;
        ASSERT_GE(d, 0.2) << "inflation " << inflation << ": free at " << p.transpose();
        ASSERT_GE(p.z(), 0.2) << "free below the floor clearance at " << p.transpose();
      }
      // Not more than two voxel diagonals conservative (p and the point each anywhere in
      // their voxels).
      if (d >= 0.2 + 0.2 * std::sqrt(3.0) + 1e-9 && p.z() >= 0.3 && m.raw->inBounds(p))
        ASSERT_FALSE(m.collision->pointCollides(p)) << p.transpose();
      // The planning map keeps robot radius + inflation between voxel centres (p and the
      // point each up to half a voxel diagonal from theirs).
      if (!m.inflated->pointCollides(p))
        ASSERT_GE(d, 0.2 + inflation - 0.1 * std::sqrt(3.0)) << p.transpose();
    }
    EXPECT_GT(free_samples, 5000);
  }
  // The case: a raw point 0.184 m from a trajectory, inflation 0. The trajectory's
  // closest point p and the raw point q lie in voxels two apart in x and y, whose centres are
  // 0.28 m apart: a centre-based robot_radius inflation calls it free. The check and verify
  // both reject it; at 0.21 m verify accepts, at 0.4 m both do.
  PipelineConfig cfg;
  cfg.pipeline.grid = grid;
  cfg.pipeline.inflation = 0.0;
  const Vec3 p(1.371, 1.571, 1.5), diag = Vec3(1, 1, 0).normalized();
  const Vec3 along = Vec3(1, -1, 0).normalized();
  const Trajectory t = straight(p - 0.7 * along, p + 0.7 * along, 4.0);
  const PlanningMap m = boxMap({p + 0.184 * diag}, grid, 0.0);
  EXPECT_FALSE(runValidationStage(t, endpoints(t), m, cfg).ok);
  const VerifyReport v = runVerifyStage(t, m, cfg);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.failed, "clearance");
  EXPECT_NEAR(v.min_clearance, 0.184, 0.006);
  EXPECT_TRUE(runVerifyStage(t, boxMap({p + 0.21 * diag}, grid, 0.0), cfg).ok);
  const PlanningMap far = boxMap({p + 0.4 * diag}, grid, 0.0);
  EXPECT_TRUE(runValidationStage(t, endpoints(t), far, cfg).ok);
  EXPECT_TRUE(runVerifyStage(t, far, cfg).ok);
  // With the requested goal: the end must lie inside pipeline.goal_tolerance of it.
  const Vec3 end = t.evaluate(t.duration());
  const Vec3 near_goal = end + Vec3(0, 0, 0.9 * cfg.pipeline.goal_tolerance);
  const Vec3 far_goal = end + Vec3(0, 0, 1.1 * cfg.pipeline.goal_tolerance);
  EXPECT_TRUE(runVerifyStage(t, far, cfg, &near_goal).ok);
  EXPECT_EQ(runVerifyStage(t, far, cfg, &far_goal).failed, "goal");
}

TEST(Pipeline, TheFloorIsAnObstacleNoSqueezingUnderAWall) {
  // A wall across the whole box at x = 2 that leaves a gap of height h at floor level. With
  // the robot radius 0.2 + inflation 0.3, the wall alone leaves centres below h - 0.5 free;
  // the floor closes everything below 0.5. h = 0.8: no way through (without the floor rule
  // planners went under at z < 0.3); h = 1.3: through at 0.5..0.8, clear of the floor.
  GridSpec grid;
  grid.origin = Vec3(0, 0, 0);
  grid.size = Vec3(4, 2, 3);
  for (double h : {0.8, 1.3}) {
    std::vector<Vec3> wall;
    for (double y = 0.0; y < 2.0; y += 0.05)
      for (double z = h; z < 3.0; z += 0.05) wall.emplace_back(2.0, y, z);
    PipelineConfig cfg;
    cfg.pipeline.grid = grid;
    const PlanningMap m = boxMap(wall, grid, cfg.pipeline.inflation);
    for (const char* fe : {"jps", "rrt_star"})
      for (const char* be : {"none", "gcopter"}) {
        EpisodeRequest req;
        req.start.pos = Vec3(0.6, 1.0, 0.6);
        req.goal.pos = Vec3(3.4, 1.0, 0.6);
        req.frontend = fe;
        req.backend = be;
        req.seed = 3;
        req.fly = true;
        const EpisodeResult e = runEpisode(m, req, cfg);
        if (h < 1.0) {
          EXPECT_EQ(e.failed_stage, "frontend") << fe << "+" << be << ": " << e.status;
          continue;
        }
        if (std::string(fe) == "rrt_star" && e.failed_stage == "frontend") continue;
        EXPECT_TRUE(e.success()) << fe << "+" << be << ": " << e.status;
        if (e.verify) {
          EXPECT_GE(e.verify->min_floor_clearance, 0.2) << fe << "+" << be;
        }
      }
  }
}

// One vehicle: the mass set in the config reaches GCOPTER's thrust penalty, the check and the
// simulator. A 2.9 kg vehicle (thrust/weight 1.08): the check weighs it (the same trajectory
// needs m |a + g|, so 2.9/1.5 times the thrust), and GCOPTER plans within its thrust range.
// A 2.2 kg vehicle flies its own plan without crashing and spins its rotors faster.
TEST(Pipeline, VehicleMassReachesPlannerCheckAndFlight) {
  const Case c = makeCase("obstacles", 2);
  const PipelineConfig light;
  EpisodeRequest req;
  req.start = c.map.start;
  req.goal = c.map.goal;
  req.frontend = "jps";
  req.backend = "gcopter";
  const EpisodeResult a = runEpisode(c.planning, req, light);
  ASSERT_TRUE(a.success()) << a.status;
  auto heavy = PipelineConfig::fromYaml("{vehicle: {mass: 2.9}}");
  ASSERT_TRUE(heavy.ok()) << heavy.message;
  const TrajectoryCheckReport cross = runValidationStage(a.trajectory, a.path, c.planning, heavy.value);
  ASSERT_NE(cross.find("thrust_max"), nullptr);
  ASSERT_NE(a.check->find("thrust_max"), nullptr);
  EXPECT_NEAR(cross.find("thrust_max")->worst, a.check->find("thrust_max")->worst * 2.9 / 1.5, 1e-6);
  const EpisodeResult b = runEpisode(c.planning, req, heavy.value);
  ASSERT_TRUE(b.success()) << b.status;
  ASSERT_NE(b.check->find("thrust_max"), nullptr);
  EXPECT_GE(b.check->find("thrust_max")->worst, 2.9 * 9.81);
  EXPECT_LE(b.check->find("thrust_max")->worst,
            heavy.value.vehicle.maxTotalThrust() * (1.0 + light.check.relative_tol));

  auto medium = PipelineConfig::fromYaml("{vehicle: {mass: 2.2}}");
  ASSERT_TRUE(medium.ok()) << medium.message;
  req.fly = true;
  const EpisodeResult fa = runEpisode(c.planning, req, light);
  const EpisodeResult fb = runEpisode(c.planning, req, medium.value);
  ASSERT_TRUE(fa.flight && fb.flight);
  EXPECT_FALSE(fb.flight->crashed) << fb.flight->crash_reason;
  // Hover rotor speed ~ sqrt(m): mean RPM^3 grows ~ (2.2 / 1.5)^1.5 = 1.78.
  EXPECT_GT(fb.flight->energy_rpm3, fa.flight->energy_rpm3 * 1.5);
}

// Full boundary states: a plan from a moving start leaves with that velocity, through the
// timed reference and through GCOPTER, and the check holds it to it.
TEST(Pipeline, MovingStartKeepsItsVelocity) {
  const Case c = makeCase("maze", 3);
  const PipelineConfig cfg;
  for (const char* backend : {"none", "gcopter"}) {
    EpisodeRequest req;
    req.start = c.map.start;
    req.start.vel = Vec3(0.8, 0.3, 0.0);
    req.start.acc = Vec3(0.0, 0.2, 0.0);
    req.goal = c.map.goal;
    req.frontend = "jps";
    req.backend = backend;
    const EpisodeResult e = runEpisode(c.planning, req, cfg);
    ASSERT_TRUE(e.success()) << backend << ": " << e.status;
    EXPECT_LT((e.path.velocities.front() - req.start.vel).norm(), 1e-12) << backend;
    EXPECT_LT((e.trajectory.evaluate(0.0, 1) - req.start.vel).norm(), 1e-3) << backend;
    EXPECT_LT((e.trajectory.evaluate(0.0, 2) - req.start.acc).norm(), 1e-3) << backend;
    EXPECT_LT(e.trajectory.evaluate(e.trajectory.duration(), 1).norm(), 1e-3) << backend;
  }
  // A start faster than v_max is bad input for the time parametrisation.
  EpisodeRequest fast;
  fast.start = c.map.start;
  fast.start.vel = Vec3(5.0, 0.0, 0.0);
  fast.goal = c.map.goal;
  fast.frontend = "jps";
  fast.backend = "none";
  EXPECT_EQ(runEpisode(c.planning, fast, cfg).status, "frontend:invalid_input");
}

// The generator's feasibility filter and the planning map follow the same floor rule: every
// accepted map is solvable on buildPlanningMap's grid (JPS without a deadline). Seeds 100-129
// include obstacle maps whose only passages ran under 0.5 m before the filter marked the floor.
TEST(Pipeline, EveryGeneratedMapIsSolvableOnThePlanningMap) {
  auto jps = frontEndRegistry().create("jps");
  ASSERT_TRUE(jps);
  for (const char* type : {"obstacles", "maze"}) {
    for (uint64_t seed = 100; seed < (std::string(type) == "maze" ? 105 : 130); ++seed) {
      const Case c = makeCase(type, seed);
      Problem prob;
      prob.start = c.map.start;
      prob.goal = c.map.goal;
      prob.map = c.planning.inflated;
      auto r = jps->plan(prob, StopCondition());
      EXPECT_TRUE(r.ok()) << type << " seed " << seed << ": " << r.message;
    }
  }
}

TEST(Pipeline, FrontEndsAimInsideTheGoalRegionByTheMargin) {
  PipelineConfig cfg;
  EXPECT_DOUBLE_EQ(cfg.pipeline.frontEndGoalTolerance(),
                   cfg.pipeline.goal_tolerance - cfg.pipeline.goal_margin);
  // The stage's Problem carries the shrunk region.
  EXPECT_DOUBLE_EQ(frontEndProblem(PlanningMap(), State(), State(), 0, cfg).goal_tolerance,
                   cfg.pipeline.goal_tolerance - cfg.pipeline.goal_margin);
  cfg.pipeline.goal_tolerance = 0.02;  // smaller than the margin: the exact goal
  EXPECT_EQ(cfg.pipeline.frontEndGoalTolerance(), 0.0);
  cfg.pipeline.goal_margin = -0.1;
  EXPECT_NE(cfg.pipeline.validate(), "");
}

// A kinodynamic reference (SST) may reach the goal region at speed. The back-ends still end
// at the request's goal velocity (default: at rest), and the check and verify reject an end
// that keeps flying: the flown sweep had an SST + GCOPTER trajectory that ended at 2.6 m/s
// 0.8 m before a maze's outer wall, passed both, and crashed after its end.
TEST(Pipeline, BackEndsEndAtTheRequestedGoalVelocityWhateverTheReferenceArrivesWith) {
  GridSpec grid;
  grid.origin = Vec3(0, 0, 0);
  grid.size = Vec3(8, 3, 3);
  const PlanningMap m = boxMap({Vec3(7.9, 2.9, 2.9)}, grid, 0.3);
  PipelineConfig cfg;
  cfg.pipeline.grid = grid;
  // Constant acceleration 0.5 m/s^2 from rest along x: 4 m in 4 s, arriving at 2 m/s.
  Path ref;
  for (int i = 0; i <= 20; ++i) {
    const double t = 0.2 * i;
    ref.positions.emplace_back(1.0 + 0.25 * t * t, 1.5, 1.5);
    ref.velocities.emplace_back(0.5 * t, 0.0, 0.0);
    ref.accelerations.emplace_back(0.5, 0.0, 0.0);
    ref.times.push_back(t);
  }
  const Vec3 goal = ref.positions.back();
  auto gen = corridorRegistry().create(cfg.pipeline.corridor);
  ASSERT_TRUE(gen);
  const auto corridor = runCorridorStage(*gen, ref, m, cfg);
  testing_util::requireOk(corridor);
  for (const char* name : {"gcopter", "altro"}) {
    auto backend = backEndRegistry().create(name);
    ASSERT_TRUE(backend);
    const auto traj = runBackEndStage(backend.get(), ref, corridor.value, m, cfg);
    testing_util::requireOk(traj, name);
    const double T = traj.value.duration();
    EXPECT_LT(traj.value.evaluate(T, 1).norm(), 0.05) << name;
    EXPECT_TRUE(runValidationStage(traj.value, ref, m, cfg).ok) << name;
    EXPECT_TRUE(runVerifyStage(traj.value, m, cfg, &goal).ok) << name;
  }
  // A requested velocity at the goal is met (GCOPTER's end state is exact).
  auto gcopter = backEndRegistry().create("gcopter");
  const Vec3 through(1.0, 0.0, 0.0);
  const auto moving = runBackEndStage(gcopter.get(), ref, corridor.value, m, cfg, through);
  testing_util::requireOk(moving);
  const Vec3 v_end = moving.value.evaluate(moving.value.duration(), 1);
  EXPECT_LT((v_end - through).norm(), 1e-6);
  EXPECT_TRUE(runValidationStage(moving.value, ref, m, cfg, through).ok);
  EXPECT_TRUE(runVerifyStage(moving.value, m, cfg, &goal, through).ok);
  // Asked to stop, a trajectory that arrives at 1 m/s fails both verdicts.
  EXPECT_FALSE(runValidationStage(moving.value, ref, m, cfg).ok);
  EXPECT_EQ(runVerifyStage(moving.value, m, cfg, &goal).failed, "goal_velocity");
  // The timed reference itself (back-end "none") keeps the front-end's arrival: 2 m/s.
  const auto none = runBackEndStage(nullptr, ref, corridor.value, m, cfg);
  testing_util::requireOk(none);
  const TrajectoryCheckReport check = runValidationStage(none.value, ref, m, cfg);
  EXPECT_FALSE(check.ok);
  ASSERT_TRUE(check.find("goal_velocity"));
  EXPECT_FALSE(check.find("goal_velocity")->ok);
}
