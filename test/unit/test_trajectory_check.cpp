#include <gtest/gtest.h>

#include "test_util.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quadplan/check/trajectory_check.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/mapgen/mapgen.h"

using namespace quadplan;

namespace {

using testing_util::restToRest;

struct Fixture {
  Corridor corridor;
  CheckTarget target;
  TrajectoryLimits limits;
  TrajectoryCheckParams params;
  Fixture(const Vec3& a, const Vec3& b) {
    corridor.polytopes.push_back(Polytope::fromBox({Vec3(-1, -1, 0), Vec3(11, 1, 3)}));
    target.start.pos = a;
    target.goal.pos = b;
    target.corridor = &corridor;
  }
};

}  // namespace

TEST(TrajectoryCheck, SlowStraightTrajectoryPasses) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  const auto rep = checkTrajectory(restToRest(a, b, 10.0), f.target, f.limits, f.params);
  EXPECT_TRUE(rep.ok) << rep.message;
  EXPECT_EQ(rep.failed, "");
  EXPECT_NEAR(rep.max_speed, 1.875, 1e-6);  // sampled at the midpoint knot-free but dense
  EXPECT_GE(rep.samples, 10000);
  ASSERT_NE(rep.find("speed"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("speed")->time, 5.0, 1e-3);
}

TEST(TrajectoryCheck, CatchesTooFast) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  // Peak 1.875 * 10 / 5 = 3.75 m/s > 3 * 1.05.
  const auto rep = checkTrajectory(restToRest(a, b, 5.0), f.target, f.limits, f.params);
  EXPECT_FALSE(rep.ok);
  EXPECT_EQ(rep.failed, "speed");
  ASSERT_NE(rep.find("speed"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("speed")->worst, 3.75, 1e-6);
  EXPECT_NE(rep.message.find("speed"), std::string::npos);
  // Within tolerance: peak 3.1 m/s passes (3.15 allowed), 3.2 does not.
  EXPECT_TRUE(checkTrajectory(restToRest(a, b, 18.75 / 3.1), f.target, f.limits, f.params).ok);
  EXPECT_FALSE(checkTrajectory(restToRest(a, b, 18.75 / 3.2), f.target, f.limits, f.params).ok);
}

TEST(TrajectoryCheck, CatchesLeavingTheCorridor) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  // Bulge sideways: add y(t) = 16 h s^2 (1-s)^2 with peak h = 1.5 m at s = 1/2 (the box
  // half-width is 1 m, so 0.5 m outside).
  Trajectory base = restToRest(a, b, 10.0);
  Trajectory::Coeffs c = base.coeffs()[0];
  const double T = 10.0, h = 1.5;
  c(1, 2) += 16 * h / std::pow(T, 2);
  c(1, 3) += -32 * h / std::pow(T, 3);
  c(1, 4) += 16 * h / std::pow(T, 4);
  const auto rep = checkTrajectory(Trajectory({T}, {c}), f.target, f.limits, f.params);
  EXPECT_FALSE(rep.ok);
  EXPECT_EQ(rep.failed, "corridor");
  ASSERT_NE(rep.find("corridor"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("corridor")->worst, 0.5, 1e-6);
  EXPECT_NEAR(rep.find("corridor")->time, 5.0, 1e-3);
  // A second polytope covering the bulge makes it pass the corridor check (union).
  Fixture g(a, b);
  g.corridor.polytopes.push_back(Polytope::fromBox({Vec3(-1, 0, 0), Vec3(11, 2, 3)}));
  const auto rep2 = checkTrajectory(Trajectory({T}, {c}), g.target, g.limits, g.params);
  ASSERT_NE(rep2.find("corridor"), nullptr) << rep2.message;
  EXPECT_TRUE(rep2.find("corridor")->ok) << rep2.message;
}

TEST(TrajectoryCheck, CatchesTiltBodyRateAndThrust) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  f.limits.v_max = 100.0;  // isolate the attitude checks
  // 10 m in 2.5 s: peak acceleration 5.77 * 10 / 2.5^2 = 9.2 m/s^2 -> tilt ~ 43 deg.
  const Trajectory fast = restToRest(a, b, 2.5);
  f.limits.tilt_max = 0.5;
  f.limits.body_rate_max = 1e3;
  auto rep = checkTrajectory(fast, f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "tilt");
  ASSERT_NE(rep.find("tilt"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("tilt")->worst, std::atan(5.7735 * 10 / 6.25 / 9.81), 2e-3);
  f.limits.tilt_max = 1.05;
  f.limits.body_rate_max = 2.1;
  rep = checkTrajectory(fast, f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "body_rate");
  ASSERT_NE(rep.find("body_rate"), nullptr) << rep.message;
  EXPECT_GT(rep.find("body_rate")->worst, 2.1 * 1.05);
  // Vertical: 4 m down in 1.2 s needs less than 2 N of thrust at the start.
  const Vec3 top(0, 0, 5), bottom(0, 0, 1);
  Fixture v(top, bottom);
  v.corridor.polytopes[0] = Polytope::fromBox({Vec3(-1, -1, 0), Vec3(1, 1, 6)});
  v.limits.v_max = 100.0;
  v.limits.thrust_min_floor = 2.0;  // GCOPTER's planning floor (the vehicle's own is 0.24 N)
  rep = checkTrajectory(restToRest(top, bottom, 1.2), v.target, v.limits, v.params);
  ASSERT_NE(rep.find("thrust_min"), nullptr) << rep.message;
  EXPECT_FALSE(rep.find("thrust_min")->ok);  // free fall in the first half
  EXPECT_LT(rep.find("thrust_min")->worst, 2.0 * 0.95);
  ASSERT_NE(rep.find("thrust_max"), nullptr) << rep.message;
  EXPECT_FALSE(rep.find("thrust_max")->ok);  // 38.7 N braking in the second half
  rep = checkTrajectory(restToRest(bottom, top, 1.2), v.target, v.limits, v.params);
  EXPECT_FALSE(rep.ok);  // goal/start swapped, and thrust above 4 k_f rpm_max^2 = 30.75 N
  ASSERT_NE(rep.find("thrust_max"), nullptr) << rep.message;
  EXPECT_FALSE(rep.find("thrust_max")->ok);
}

TEST(TrajectoryCheck, CatchesMapCollisionGoalAndNonFinite) {
  const Vec3 a(0, 0, 1), b(10, 0, 1);
  Fixture f(a, b);
  GridSpec spec;
  spec.origin = Vec3(-2, -2, 0);
  spec.size = Vec3(14, 4, 3);
  spec.resolution = 0.1;
  auto grid = VoxelGrid::create(spec);
  ASSERT_TRUE(grid.ok());
  grid.value.insertPoints({Vec3(5.0, 0.0, 1.0)});
  f.target.map = &grid.value;
  auto rep = checkTrajectory(restToRest(a, b, 10.0), f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "map");
  ASSERT_NE(rep.find("map"), nullptr) << rep.message;
  EXPECT_GT(rep.find("map")->worst, 0.0);
  EXPECT_NEAR(rep.find("map")->time, 5.0, 0.1);
  f.params.check_map = false;
  EXPECT_TRUE(checkTrajectory(restToRest(a, b, 10.0), f.target, f.limits, f.params).ok);
  // Ends 0.5 m short of the goal.
  rep = checkTrajectory(restToRest(a, Vec3(9.5, 0, 1), 10.0), f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "goal");
  ASSERT_NE(rep.find("goal"), nullptr) << rep.message;
  EXPECT_NEAR(rep.find("goal")->worst, 0.5, 1e-9);
  Trajectory::Coeffs bad = Trajectory::Coeffs::Zero(3, 6);
  bad(0, 2) = std::nan("");
  rep = checkTrajectory(Trajectory({1.0}, {bad}), f.target, f.limits, f.params);
  EXPECT_EQ(rep.failed, "finite");
  EXPECT_FALSE(checkTrajectory(Trajectory(), f.target, f.limits, f.params).ok);
  f.params.sample_dt = 0.0;
  EXPECT_EQ(checkTrajectory(restToRest(a, b, 10.0), f.target, f.limits, f.params).failed, "params");
}

// The check screens samples with bounds before the flatness map and skips corridor tests that
// a speed bound proves; this is what it must equal: every sample through the flatness map and
// the corridor, in time order (the check as it was before the screening).
namespace {

struct Sampled {
  double corridor = 0, corridor_t = 0, hits = 0, first_hit = 0, speed = 0, speed_t = 0, acc = 0,
         acc_t = 0, thr_max = 0, thr_max_t = 0, thr_min = 0, thr_min_t = 0, rate = 0, rate_t = 0,
         min_cos = 1, min_cos_t = 0;
  int samples = 0;
};

Sampled everySample(const Trajectory& traj, const CheckTarget& target, double dt) {
  Sampled r;
  FlatnessMap flat(target.vehicle);
  bool first = true;
  double t0 = 0.0;
  auto upd = [&](double value, double t, double* worst, double* when, bool lower) {
    if (first || (lower ? value < *worst : value > *worst)) {
      *worst = value;
      *when = t;
    }
  };
  for (size_t piece = 0; piece < traj.numPieces(); ++piece) {
    const double T = traj.durations()[piece];
    const int steps = std::max(1, static_cast<int>(std::ceil(T / dt)));
    const Trajectory::Coeffs& c = traj.coeffs()[piece];
    for (int s = 0; s <= steps; ++s) {
      const double tau = T * static_cast<double>(s) / steps, t = t0 + tau;
      Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero(), j = Vec3::Zero();
      for (int k = static_cast<int>(c.cols()) - 1; k >= 0; --k) {
        j = j * tau + a;
        a = a * tau + v;
        v = v * tau + p;
        p = p * tau + c.col(k);
      }
      a *= 2.0;
      j *= 6.0;
      ++r.samples;
      if (target.corridor) {
        double best = std::numeric_limits<double>::infinity();
        for (const Polytope& poly : target.corridor->polytopes)
          best = std::min(best, poly.violation(p));
        upd(std::max(best, 0.0), t, &r.corridor, &r.corridor_t, false);
      }
      if (target.map && target.map->pointCollides(p)) {
        if (r.hits == 0.0) r.first_hit = t;
        r.hits += 1.0;
      }
      const FlatState fs = flat.forward(v, a, j);
      upd(v.norm(), t, &r.speed, &r.speed_t, false);
      upd(a.norm(), t, &r.acc, &r.acc_t, false);
      upd(fs.thrust, t, &r.thr_max, &r.thr_max_t, false);
      upd(fs.thrust, t, &r.thr_min, &r.thr_min_t, true);
      upd(fs.body_rate.norm(), t, &r.rate, &r.rate_t, false);
      if (fs.cosTilt() < r.min_cos) {
        r.min_cos = fs.cosTilt();
        r.min_cos_t = t;
      }
      first = false;
    }
    t0 += T;
  }
  return r;
}

// Same verdict, same first failure, and every sampled worst value and its time as the plain
// sampler (the corridor's worst up to the polytope search order: the plain sampler takes the
// minimum over all polytopes, the check keeps the last one that contained a sample).
void expectSameAsEverySample(const Trajectory& traj, const CheckTarget& target,
                             const TrajectoryLimits& limits, const TrajectoryCheckParams& params,
                             const std::string& what) {
  SCOPED_TRACE(what);
  const TrajectoryCheckReport rep = checkTrajectory(traj, target, limits, params);
  const Sampled ref = everySample(traj, target, params.sample_dt);
  EXPECT_EQ(rep.samples, ref.samples);
  auto expect = [&](const char* name, double worst, double when) {
    const ConstraintCheck* c = rep.find(name);
    ASSERT_NE(c, nullptr) << name;
    EXPECT_EQ(c->worst, worst) << name;
    EXPECT_EQ(c->time, when) << name;
    EXPECT_EQ(c->ok, c->name == "thrust_min" ? worst >= c->allowed : worst <= c->allowed) << name;
  };
  if (target.corridor) {
    const ConstraintCheck* c = rep.find("corridor");
    ASSERT_NE(c, nullptr);
    EXPECT_NEAR(c->worst, ref.corridor, 1e-12);
    EXPECT_EQ(c->ok, ref.corridor <= c->allowed);
    if (ref.corridor > 0.0) {
      EXPECT_EQ(c->time, ref.corridor_t);
    }
  }
  if (target.map) expect("map", ref.hits, ref.first_hit);
  expect("speed", ref.speed, ref.speed_t);
  EXPECT_EQ(rep.max_acc, ref.acc);
  expect("thrust_max", ref.thr_max, ref.thr_max_t);
  expect("thrust_min", ref.thr_min, ref.thr_min_t);
  expect("body_rate", ref.rate, ref.rate_t);
  expect("tilt", std::acos(std::clamp(ref.min_cos, -1.0, 1.0)), ref.min_cos_t);
}

// The trajectory flown s times faster: p_s(t) = p(s t), coefficient k scaled by s^k.
Trajectory faster(const Trajectory& traj, double s) {
  std::vector<double> T;
  std::vector<Trajectory::Coeffs> C;
  for (size_t i = 0; i < traj.numPieces(); ++i) {
    T.push_back(traj.durations()[i] / s);
    Trajectory::Coeffs c = traj.coeffs()[i];
    for (int k = 0; k < c.cols(); ++k) c.col(k) *= std::pow(s, k);
    C.push_back(c);
  }
  return Trajectory(T, C);
}

Trajectory shifted(const Trajectory& traj, const Vec3& d) {
  std::vector<Trajectory::Coeffs> C = traj.coeffs();
  for (auto& c : C) c.col(0) += d;
  return Trajectory(traj.durations(), C);
}

}  // namespace

TEST(TrajectoryCheck, ScreenedSamplesGiveTheVerdictsOfEverySample) {
  PipelineConfig cfg;
  // Budgets wide enough for valgrind and sanitizers: this is about the check, not the planners.
  cfg.pipeline.frontend_timeout = 20.0;
  cfg.pipeline.corridor_timeout = 20.0;
  cfg.pipeline.backend_timeout = 60.0;
  int violating = 0, runs = 0;
  for (const char* type : {"maze", "obstacles"})
    for (uint64_t seed : {1, 2}) {
      auto m = generateMap(type, seed, MapGenParams(), nullptr,
                           productMapGenHooks(MapGenParams()));
      testing_util::requireOk(m);
      PipelineParams pp;
      pp.grid = m.value.box;
      auto pm = buildPlanningMap(m.value.points, pp, VehicleModel().radius);
      testing_util::requireOk(pm);
      EpisodeRequest req;
      req.start.pos = m.value.start.pos;
      req.goal.pos = m.value.goal.pos;
      req.frontend = "jps";
      req.backend = "gcopter";
      req.seed = seed;
      const EpisodeResult e = runEpisode(pm.value, req, cfg);
      ASSERT_FALSE(e.trajectory.empty()) << type << seed << " " << e.status;
      CheckTarget target;
      target.start = req.start;
      target.goal = req.goal;
      target.corridor = &e.corridor;
      target.map = pm.value.collision.get();
      target.vehicle = cfg.vehicle;
      TrajectoryLimits limits = cfg.limits;
      limits.thrust_min_floor = 2.0;
      TrajectoryCheckParams params = cfg.check;
      const std::string name = std::string(type) + std::to_string(seed);
      // As planned (passes), then flown faster (speed, thrust, tilt and rate violations), and
      // moved sideways (leaves the corridor and hits the map).
      for (double s : {1.0, 1.3, 1.8, 2.5}) {
        for (const Vec3& d : {Vec3(0, 0, 0), Vec3(0, 0.3, 0), Vec3(0.8, -0.8, 0.2)}) {
          const Trajectory traj = shifted(faster(e.trajectory, s), d);
          expectSameAsEverySample(traj, target, limits, params, name + " x" + std::to_string(s));
          violating += !checkTrajectory(traj, target, limits, params).ok;
          ++runs;
        }
      }
      // Nudged by a few cm: short, shallow corridor excursions between inside samples.
      for (const Vec3& d : {Vec3(0.03, 0, 0), Vec3(0, -0.03, 0), Vec3(0, 0.02, 0.04),
                            Vec3(-0.05, 0, -0.02)})
        expectSameAsEverySample(shifted(e.trajectory, d), target, limits, params, name + " nudged");
      params.sample_dt = 2e-3;  // GCOPTER's post-check step
      expectSameAsEverySample(e.trajectory, target, limits, params, name + " 2 ms");
    }
  EXPECT_GT(violating, runs / 2);
}
