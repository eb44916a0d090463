#include "quadplan/frontend/sst.h"

#include <functional>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/ControlSampler.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>

#include "configure_yaml.h"
#include "geodesic_guide.h"
#include "ompl_util.h"
#include "quadplan/core/rng.h"
#include "quadplan/map/path_utils.h"

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace quadplan {

std::string SstParams::validate() const {
  const std::string e = checkRanges(*this);
  if (!e.empty()) return e;
  if (min_steps > max_steps) return "min_steps must be <= max_steps";
  if (steer_prob > 0.0 && steer_tau < step)
    return "steer_tau must be >= step (the steering law must not overshoot within a step)";
  return "";
}

namespace {

constexpr int kTime = 6;  // index of the time coordinate in the 7-D state
using RvState = ob::RealVectorStateSpace::StateType;

Vec3 pos(const ob::State* s) {
  const double* x = s->as<RvState>()->values;
  return Vec3(x[0], x[1], x[2]);
}
Vec3 vel(const ob::State* s) {
  const double* x = s->as<RvState>()->values;
  return Vec3(x[3], x[4], x[5]);
}
double timeOf(const ob::State* s) { return s->as<RvState>()->values[kTime]; }
void setState(ob::State* s, const Vec3& p, const Vec3& v, double t) {
  double* x = s->as<RvState>()->values;
  for (int i = 0; i < 3; ++i) {
    x[i] = p(i);
    x[3 + i] = v(i);
  }
  x[kTime] = t;
}
// Control layout: acceleration (x, y, z), mode (>= 0.5: steer), steering speed [m/s].
constexpr int kControlDims = 5, kMode = 3, kSpeed = 4;
Vec3 accel(const oc::Control* c) {
  const double* u = c->as<oc::RealVectorControlSpace::ControlType>()->values;
  return Vec3(u[0], u[1], u[2]);
}
bool steers(const oc::Control* c) {
  return c->as<oc::RealVectorControlSpace::ControlType>()->values[kMode] >= 0.5;
}
double steerSpeed(const oc::Control* c) {
  return c->as<oc::RealVectorControlSpace::ControlType>()->values[kSpeed];
}

// The steering mode of a control (see sst.h): a velocity-tracking law towards the farthest of
// the next `lookahead` voxels of the exact voxel route that the straight segment from the
// current position reaches without collision (so the target lies in the same thin passage).
// Evaluated once per propagation step at the step's start state: the acceleration is constant
// within a step, so the motion stays an exact double integrator, and it is a function of
// (state, control) only, so re-propagating the solution reproduces it bit for bit. Scaling a
// uniformly onto the box and the a_max ball keeps v + a dt a convex combination of v and the
// desired velocity (dt <= tau), hence within v_max when both are.
class SteerLaw {
 public:
  SteerLaw(const VoxelGrid& map, const detail::VoxelRoute* route, const Vec3& goal,
           int lookahead, double tau, const Vec3& box, double a_max)
      : map_(map), route_(route), goal_(goal), lookahead_(lookahead), tau_(tau), box_(box),
        a_max_(a_max) {}
  bool enabled() const { return route_ != nullptr && route_->built(); }

  Vec3 accel(const Vec3& p, const Vec3& v, double speed, std::atomic<int64_t>* checks) const {
    bool seen = false;
    Vec3 target = goal_;
    int64_t next = -1;
    *checks += route_->visitVisibleAhead(
        p, static_cast<size_t>(lookahead_),
        [&](const Vec3& q) {
          target = q;
          return seen = true;
        },
        &next);
    if (!seen && next >= 0) target = map_.center(map_.unlinear(next));  // none ahead visible
    const Vec3 d = target - p;
    const double dist = d.norm();
    const Vec3 v_des = dist > 1e-9 ? Vec3(d * (speed / dist)) : Vec3::Zero();
    Vec3 a = (v_des - v) / tau_;
    double scale = 1.0;
    const double n = a.norm();
    if (n > a_max_) scale = a_max_ / n;
    for (int i = 0; i < 3; ++i)
      if (std::abs(a(i)) * scale > box_(i)) scale = box_(i) / std::abs(a(i));
    return a * scale;
  }

 private:
  const VoxelGrid& map_;
  const detail::VoxelRoute* route_;
  Vec3 goal_;
  int lookahead_;
  double tau_;
  Vec3 box_;
  double a_max_;
};

// The acceleration a control applies during a step that starts at (p, v).
Vec3 appliedAccel(const SteerLaw& law, const Vec3& p, const Vec3& v, const oc::Control* c,
                  std::atomic<int64_t>* checks) {
  if (steers(c) && law.enabled()) return law.accel(p, v, steerSpeed(c), checks);
  return accel(c);
}

// (p, v, t) with the distance sqrt(|dp|^2 + w^2 |dv|^2): a metric on the 6-D part (GNAT
// needs one); the time coordinate is bookkeeping for the objective.
class DoubleIntegratorSpace : public ob::RealVectorStateSpace {
 public:
  explicit DoubleIntegratorSpace(double velocity_weight)
      : ob::RealVectorStateSpace(7), w2_(velocity_weight * velocity_weight) {}
  double distance(const ob::State* a, const ob::State* b) const override {
    const double* x = a->as<RvState>()->values;
    const double* y = b->as<RvState>()->values;
    double dp = 0.0, dv = 0.0;
    for (int i = 0; i < 3; ++i) {
      dp += (x[i] - y[i]) * (x[i] - y[i]);
      dv += (x[3 + i] - y[3 + i]) * (x[3 + i] - y[3 + i]);
    }
    return std::sqrt(dp + w2_ * dv);
  }
  double getMaximumExtent() const override {
    const auto& bd = getBounds();
    double e = 0.0;
    for (int i = 0; i < 6; ++i) {
      const double d = bd.high[i] - bd.low[i];
      e += (i < 3 ? 1.0 : w2_) * d * d;
    }
    return std::sqrt(e);
  }

 private:
  double w2_;
};

// Positions uniform in the box, or (probability guide_bias) uniform within guide_spread of a
// random point of the guide polyline; velocities in the speed ball; time 0; locally seeded.
class DoubleIntegratorSampler : public ob::StateSampler {
 public:
  DoubleIntegratorSampler(const ob::StateSpace* space, uint32_t seed, double v_max,
                          std::vector<Vec3> guide, double guide_bias, double guide_spread)
      : ob::StateSampler(space),
        v_max_(v_max),
        guide_(std::move(guide)),
        guide_bias_(guide_bias),
        guide_spread_(guide_spread) {
    rng_.setLocalSeed(seed);
  }
  void sampleUniform(ob::State* s) override {
    const auto& bd = space_->as<ob::RealVectorStateSpace>()->getBounds();
    Vec3 p, v;
    if (guide_.size() >= 2 && rng_.uniform01() < guide_bias_) {
      const double u = rng_.uniformReal(0.0, static_cast<double>(guide_.size() - 1));
      const size_t k = std::min(guide_.size() - 2, static_cast<size_t>(u));
      const Vec3 c = guide_[k] + (u - static_cast<double>(k)) * (guide_[k + 1] - guide_[k]);
      for (int i = 0; i < 3; ++i)
        p(i) = std::clamp(c(i) + rng_.uniformReal(-guide_spread_, guide_spread_), bd.low[i],
                          bd.high[i]);
    } else {
      for (int i = 0; i < 3; ++i) p(i) = rng_.uniformReal(bd.low[i], bd.high[i]);
    }
    do {
      for (int i = 0; i < 3; ++i) v(i) = rng_.uniformReal(-v_max_, v_max_);
    } while (v.norm() > v_max_);
    setState(s, p, v, 0.0);
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double d) override {
    Vec3 p = pos(near), v = vel(near);
    for (int i = 0; i < 3; ++i) {
      p(i) += rng_.uniformReal(-d, d);
      v(i) += rng_.uniformReal(-d, d);
    }
    setState(s, p, v, 0.0);
    space_->enforceBounds(s);
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sd) override {
    Vec3 p = pos(mean), v = vel(mean);
    for (int i = 0; i < 3; ++i) {
      p(i) += rng_.gaussian(0.0, sd);
      v(i) += rng_.gaussian(0.0, sd);
    }
    setState(s, p, v, 0.0);
    space_->enforceBounds(s);
  }

 private:
  double v_max_;
  std::vector<Vec3> guide_;
  double guide_bias_, guide_spread_;
};

// Accelerations uniform in box ∩ {|a| <= a_max} (rejection from the box); counts iterations
// (SST draws one control per iteration).
class BoundedAccelSampler : public oc::ControlSampler {
 public:
  BoundedAccelSampler(const oc::ControlSpace* space, uint32_t seed, const Vec3& box, double a_max,
                      double steer_prob, double steer_min_speed, double v_max,
                      std::atomic<int64_t>* count)
      : oc::ControlSampler(space), box_(box), a_max_(a_max), steer_prob_(steer_prob),
        steer_min_speed_(std::min(steer_min_speed, v_max)), v_max_(v_max), count_(count) {
    rng_.setLocalSeed(seed);
  }
  void sample(oc::Control* c) override {
    ++*count_;
    double* u = c->as<oc::RealVectorControlSpace::ControlType>()->values;
    u[kMode] = 0.0;
    u[kSpeed] = 0.0;
    if (steer_prob_ > 0.0 && rng_.uniform01() < steer_prob_) {
      for (int i = 0; i < 3; ++i) u[i] = 0.0;
      u[kMode] = 1.0;
      u[kSpeed] = rng_.uniformReal(steer_min_speed_, v_max_);
      return;
    }
    Vec3 a;
    do {
      for (int i = 0; i < 3; ++i) a(i) = rng_.uniformReal(-box_(i), box_(i));
    } while (a.norm() > a_max_);
    for (int i = 0; i < 3; ++i) u[i] = a(i);
  }

 private:
  Vec3 box_;
  double a_max_, steer_prob_, steer_min_speed_, v_max_;
  std::atomic<int64_t>* count_;
};

// Samples of one propagation step at spacing <= `spacing` [m]: calls f(k, n, tau) for
// k = 1..n (tau = k dt / n). The speed is convex along a constant-acceleration step, so the
// end speeds bound the distance travelled.
template <class F>
void forEachStepSample(const Vec3& v0, const Vec3& a, double dt, double spacing, F f) {
  const double vmax = std::max(v0.norm(), (v0 + a * dt).norm());
  const int n = std::max(1, static_cast<int>(std::ceil(vmax * dt / spacing)));
  for (int k = 1; k <= n; ++k) f(k, n, dt * k / n);
}

class DoubleIntegratorPropagator : public oc::StatePropagator {
 public:
  DoubleIntegratorPropagator(const oc::SpaceInformationPtr& si, const VoxelGrid& map,
                             double spacing, const SteerLaw& law, std::atomic<int64_t>* checks)
      : oc::StatePropagator(si), map_(map), spacing_(spacing), law_(law), checks_(checks) {}

  void propagate(const ob::State* s, const oc::Control* c, double dt,
                 ob::State* out) const override {
    const Vec3 p0 = pos(s), v0 = vel(s), a = appliedAccel(law_, p0, v0, c, checks_);
    bool collides = false;
    Vec3 prev = p0;
    forEachStepSample(v0, a, dt, spacing_, [&](int, int, double tau) {
      if (collides) return;
      Vec3 p, v;
      doubleIntegrator(p0, v0, a, tau, &p, &v);
      ++*checks_;
      collides = segmentCollidesConservative(map_, prev, p);
      prev = p;
    });
    Vec3 p, v;
    doubleIntegrator(p0, v0, a, dt, &p, &v);
    // A step through an obstacle poisons its end state (see sst.h).
    setState(out, p, v, collides ? std::numeric_limits<double>::quiet_NaN() : timeOf(s) + dt);
  }

 private:
  const VoxelGrid& map_;
  double spacing_;
  const SteerLaw& law_;
  std::atomic<int64_t>* checks_;
};

class DoubleIntegratorValidity : public ob::StateValidityChecker {
 public:
  DoubleIntegratorValidity(const ob::SpaceInformationPtr& si, const VoxelGrid& map, double v_max)
      : ob::StateValidityChecker(si), map_(map), v_max2_(v_max * v_max * (1 + 1e-12)) {}
  bool isValid(const ob::State* s) const override {
    return std::isfinite(timeOf(s)) && vel(s).squaredNorm() <= v_max2_ &&
           !map_.pointCollides(pos(s));
  }

 private:
  const VoxelGrid& map_;
  double v_max2_;
};

// Edge cost = duration (time coordinate difference); path cost = trajectory time.
class MinimumTimeObjective : public ob::OptimizationObjective {
 public:
  explicit MinimumTimeObjective(const ob::SpaceInformationPtr& si) : ob::OptimizationObjective(si) {
    description_ = "minimum time";
  }
  ob::Cost stateCost(const ob::State*) const override { return identityCost(); }
  ob::Cost motionCost(const ob::State* a, const ob::State* b) const override {
    return ob::Cost(timeOf(b) - timeOf(a));
  }
};

class GoalPositionRegion : public ob::GoalSampleableRegion {
 public:
  // on_reached(t) is told the arrival time of every state found in the region: OMPL 1.5's SST
  // tests each new tree state here and reports no intermediate solutions, so this is where the
  // best solution's cost (the minimum-time objective's arrival time) becomes visible.
  GoalPositionRegion(const ob::SpaceInformationPtr& si, const Vec3& goal, const Vec3& goal_vel,
                     double tolerance, double max_speed, std::function<void(double)> on_reached)
      : ob::GoalSampleableRegion(si),
        goal_(goal),
        goal_vel_(goal_vel),
        max_speed_(max_speed),
        on_reached_(std::move(on_reached)) {
    setThreshold(tolerance);
  }
  double distanceGoal(const ob::State* s) const override { return (pos(s) - goal_).norm(); }
  bool isSatisfied(const ob::State* s, double* distance) const override {
    const double d = distanceGoal(s);
    if (distance) *distance = d;
    const bool in = d <= threshold_ && (max_speed_ <= 0.0 || vel(s).norm() <= max_speed_);
    if (in && on_reached_) on_reached_(timeOf(s));
    return in;
  }
  bool isSatisfied(const ob::State* s) const override { return isSatisfied(s, nullptr); }
  void sampleGoal(ob::State* s) const override { setState(s, goal_, goal_vel_, 0.0); }
  unsigned int maxSampleCount() const override { return 1; }

 private:
  Vec3 goal_, goal_vel_;
  double max_speed_;
  std::function<void(double)> on_reached_;
};

// SST whose RNG (durations, goal bias) is seeded locally and whose tree size is visible.
class SeededSst : public oc::SST {
 public:
  SeededSst(const oc::SpaceInformationPtr& si, uint32_t seed) : oc::SST(si) {
    rng_.setLocalSeed(seed);
  }
  size_t treeSize() const { return nn_ ? nn_->size() : 0; }
};

}  // namespace

std::string SstFrontEnd::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> SstFrontEnd::paramInfo() const { return describeParams(params_); }

std::string SstFrontEnd::configure(const std::string& yaml) {
  return detail::configureFromYaml(yaml, &params_);
}

Result<Path> SstFrontEnd::plan(const Problem& problem, const StopCondition& stop) {
  using R = Result<Path>;
  Stopwatch watch;
  ClockStopwatch cpu(BudgetClock::kThreadCpu);
  const Result<bool> check = checkProblem(problem);
  if (!check.ok()) return R::failureFrom(check);
  const std::string perr = params_.validate();
  if (!perr.empty()) return R::failure(Status::kInvalidInput, perr);
  const std::string lerr = problem.limits.validate();
  if (!lerr.empty()) return R::failure(Status::kInvalidInput, "limits: " + lerr);
  const double v_max = problem.limits.v_max, a_max = problem.limits.a_max;
  if (!problem.start.vel.allFinite() || problem.start.vel.norm() > v_max)
    return R::failure(Status::kInvalidInput, "SST: start speed exceeds v_max or is not finite");
  detail::installOmplLogging();
  const VoxelGrid& map = *problem.map;
  const SstParams& p = params_;
  const double spacing = p.check_spacing * map.resolution();

  auto space = std::make_shared<DoubleIntegratorSpace>(p.velocity_weight);
  ob::RealVectorBounds bounds(7);
  const Box box = map.box();
  for (int a = 0; a < 3; ++a) {
    bounds.setLow(a, box.lo(a));
    bounds.setHigh(a, std::nextafter(box.hi(a), box.lo(a)));  // upper face is outside the map
    bounds.setLow(3 + a, -v_max);
    bounds.setHigh(3 + a, v_max);
  }
  bounds.setLow(kTime, 0.0);
  bounds.setHigh(kTime, 1e9);
  space->setBounds(bounds);

  Rng rng(problem.seed);
  const uint32_t state_seed = detail::ompl32(rng.next());
  const uint32_t control_seed = detail::ompl32(rng.next());
  const uint32_t planner_seed = detail::ompl32(rng.next());
  std::vector<Vec3> guide_path;
  detail::VoxelRoute route;
  const bool need_route = p.steer_prob > 0.0 || (p.guide_bias > 0.0 && p.guide_route);
  if (need_route && !route.build(map, problem.goal.pos, problem.goal_tolerance, stop,
                                 p.route_budget_share * stop.remaining()))
    route = detail::VoxelRoute();  // stopped: no route, no steering
  if (p.guide_bias > 0.0 && p.guide_route) {
    if (route.built())
      for (int64_t v : route.routeFrom(problem.start.pos))
        guide_path.push_back(map.center(map.unlinear(v)));
  } else if (p.guide_bias > 0.0 && p.guide_cells > 0) {
    detail::GeodesicGuide guide;
    if (guide.build(map, problem.goal.pos, static_cast<int>(p.guide_cells), stop))
      guide_path = guide.pathFrom(problem.start.pos);
  }
  if (!guide_path.empty()) {
    guide_path.front() = problem.start.pos;
    guide_path.back() = problem.goal.pos;
  }
  const double spread = p.guide_spread;
  const double bias = p.guide_bias;
  space->setStateSamplerAllocator([state_seed, v_max, guide_path, bias, spread](
                                      const ob::StateSpace* s) {
    return std::make_shared<DoubleIntegratorSampler>(s, state_seed, v_max, guide_path, bias,
                                                     spread);
  });

  auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, kControlDims);
  const Vec3 abox(std::min(p.accel_xy, a_max), std::min(p.accel_xy, a_max),
                  std::min(p.accel_z, a_max));
  ob::RealVectorBounds cb(kControlDims);
  for (int a = 0; a < 3; ++a) {
    cb.setLow(a, -abox(a));
    cb.setHigh(a, abox(a));
  }
  cb.setLow(kMode, 0.0);
  cb.setHigh(kMode, 1.0);
  cb.setLow(kSpeed, 0.0);
  cb.setHigh(kSpeed, v_max);
  cspace->setBounds(cb);
  std::atomic<int64_t> iterations{0}, checks{0};
  const SteerLaw law(map, route.built() ? &route : nullptr, problem.goal.pos,
                     static_cast<int>(p.steer_lookahead), p.steer_tau, abox, a_max);
  const double steer_prob = law.enabled() ? p.steer_prob : 0.0;
  cspace->setControlSamplerAllocator([&, control_seed, steer_prob](const oc::ControlSpace* cs) {
    return std::make_shared<BoundedAccelSampler>(cs, control_seed, abox, a_max, steer_prob,
                                                 p.steer_min_speed, v_max, &iterations);
  });

  auto si = std::make_shared<oc::SpaceInformation>(space, cspace);
  si->setStateValidityChecker(std::make_shared<DoubleIntegratorValidity>(si, map, v_max));
  si->setStatePropagator(std::make_shared<DoubleIntegratorPropagator>(si, map, spacing, law, &checks));
  si->setPropagationStepSize(p.step);
  si->setMinMaxControlDuration(p.min_steps, p.max_steps);
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space);
  setState(start.get(), problem.start.pos, problem.start.vel, 0.0);
  pdef->addStartState(start);
  Vec3 goal_vel = problem.goal.vel.allFinite() ? problem.goal.vel : Vec3::Zero();
  if (goal_vel.norm() > v_max) goal_vel *= v_max / goal_vel.norm();
  double first_solution_time = -1.0;
  // The planner's own budget runs on the caller's clock (thread CPU time or wall time).
  const StopCondition budget = StopCondition::afterSeconds(p.time_budget, stop.clock());
  // Iteration of the last improvement by more than converge_rel, and its cost.
  int64_t window_start = -1;
  double window_cost = std::numeric_limits<double>::infinity();
  double best_cost = std::numeric_limits<double>::infinity();
  int solutions = 0;
  auto on_reached = [&](double arrival) {
    if (arrival >= best_cost) return;
    best_cost = arrival;
    ++solutions;
    if (first_solution_time < 0.0) first_solution_time = watch.seconds();
    if (arrival < window_cost * (1.0 - p.converge_rel)) {
      window_cost = arrival;
      window_start = iterations.load();
    }
  };
  pdef->setGoal(std::make_shared<GoalPositionRegion>(si, problem.goal.pos, goal_vel,
                                                     problem.goal_tolerance, p.goal_max_speed,
                                                     on_reached));
  pdef->setOptimizationObjective(std::make_shared<MinimumTimeObjective>(si));

  auto planner = std::make_shared<SeededSst>(si, planner_seed);
  planner->setGoalBias(p.goal_bias);
  planner->setSelectionRadius(p.selection_radius);
  planner->setPruningRadius(p.pruning_radius);
  planner->setProblemDefinition(pdef);
  planner->setup();

  bool hit_time = false, hit_iterations = false, converged = false;
  ob::PlannerTerminationCondition ptc([&] {
    if (stop.shouldStop() || budget.expired()) return hit_time = true;
    if (p.converge_iterations > 0 && window_start >= 0 &&
        iterations.load() - window_start >= p.converge_iterations)
      return converged = true;
    if (p.max_iterations > 0 && iterations.load() >= p.max_iterations)
      return hit_iterations = true;
    return false;
  });
  const ob::PlannerStatus status = planner->solve(ptc);

  std::map<std::string, double> stats;
  stats["samples"] = static_cast<double>(iterations.load());
  stats["expansions"] = static_cast<double>(planner->treeSize());
  if (first_solution_time >= 0.0) stats["first_solution_time"] = first_solution_time;
  stats["solutions"] = solutions;
  stats["converged"] = converged ? 1.0 : 0.0;
  auto finish = [&](R r) {
    stats["collision_checks"] = static_cast<double>(checks.load());
    stats["time"] = watch.seconds();
    stats["cpu_time"] = cpu.seconds();
    r.stats = stats;
    return r;
  };
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
    if (stop.cancelled()) return finish(R::failure(Status::kCancelled, "SST cancelled"));
    std::ostringstream os;
    os << "SST found no trajectory within " << problem.goal_tolerance << " m of the goal after "
       << iterations.load() << " iterations";
    if (hit_time || !hit_iterations)
      return finish(R::failure(Status::kTimeout, os.str() + " (time budget)"));
    return finish(R::failure(Status::kNoSolution, os.str() + " (iteration limit)"));
  }

  // Re-propagate the controls from the exact start: the same closed form and sub-steps as the
  // planner's checks, so the samples are the checked polyline (bit for bit).
  const auto* sol = pdef->getSolutionPath()->as<oc::PathControl>();
  Path path;
  Vec3 pk = problem.start.pos, vk = problem.start.vel;
  double t = 0.0;
  auto push = [&](const Vec3& q, const Vec3& v, const Vec3& a, double time) {
    path.positions.push_back(q);
    path.velocities.push_back(v);
    path.accelerations.push_back(a);
    path.times.push_back(time);
  };
  int steer_controls = 0;
  for (size_t i = 0; i < sol->getControlCount(); ++i) {
    const oc::Control* control = sol->getControl(i);
    if (steers(control) && law.enabled()) ++steer_controls;
    const int steps = static_cast<int>(std::lround(sol->getControlDuration(i) / p.step));
    for (int s = 0; s < steps; ++s) {
      const Vec3 a = appliedAccel(law, pk, vk, control, &checks);
      if (path.positions.empty()) push(pk, vk, a, t);
      else path.accelerations.back() = a;  // the knot starts this step
      const Vec3 p0 = pk, v0 = vk;
      forEachStepSample(v0, a, p.step, spacing, [&](int k, int n, double tau) {
        Vec3 q, v;
        doubleIntegrator(p0, v0, a, k == n ? p.step : tau, &q, &v);
        push(q, v, a, t + (k == n ? p.step : tau));
        if (k == n) {
          pk = q;
          vk = v;
        }
      });
      t += p.step;
    }
  }
  if (path.positions.empty()) push(pk, vk, Vec3::Zero(), 0.0);
  // Consistency with the planner's own end state (same arithmetic: exact equality expected).
  const ob::State* end = sol->getState(sol->getStateCount() - 1);
  if ((pos(end) - pk).norm() > 1e-9 || (vel(end) - vk).norm() > 1e-9)
    return finish(R::failure(Status::kInternalError,
                             "SST: re-propagated trajectory does not reach the planner's end state"));
  stats["duration"] = t;
  stats["controls"] = static_cast<double>(sol->getControlCount());
  stats["steer_controls"] = steer_controls;
  stats["planner_cost"] = timeOf(end);  // [s] sum of the objective's edge costs from t = 0
  stats["cost"] = path.length();
  return finish(R::success(std::move(path)));
}

QP_REGISTER(frontEndRegistry(), "sst", SstFrontEnd);

}  // namespace quadplan
