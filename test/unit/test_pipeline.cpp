// End to end on generated maps: JPS -> corridor -> GCOPTER (and the timed reference), every
// success re-verified here by an independent sampler against the raw map and the limits.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/flight.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;

namespace {
struct Case {
  GeneratedMap map;
  PlanningMap planning;
};

Case makeCase(const std::string& type, uint64_t seed) {
  Case c;
  auto m = generateMap(type, seed, MapGenParams(), nullptr, productMapGenHooks(MapGenParams()));
  EXPECT_TRUE(m.ok()) << m.message;
  c.map = m.value;
  PipelineParams p;
  p.grid = c.map.box;
  auto pm = buildPlanningMap(c.map.points, p, VehicleModel().radius);
  EXPECT_TRUE(pm.ok()) << pm.message;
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
  const PipelineConfig cfg;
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
