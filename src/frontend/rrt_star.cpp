#include "quadplan/frontend/rrt_star.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>

#include "configure_yaml.h"
#include "geodesic_guide.h"
#include "ompl_util.h"
#include "quadplan/core/log.h"
#include "quadplan/core/rng.h"
#include "quadplan/map/path_utils.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace quadplan {

std::string RrtStarParams::validate() const {
  return checkRanges(*this);
}

namespace {

// Collinearity tolerance of the post-processing [m] (floating-point noise level).
constexpr double kCollinearTol = 1e-9;

using detail::installOmplLogging;
using detail::ompl32;

Vec3 toVec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return Vec3(r->values[0], r->values[1], r->values[2]);
}

class VoxelValidityChecker : public ob::StateValidityChecker {
 public:
  VoxelValidityChecker(const ob::SpaceInformationPtr& si, const VoxelGrid& map,
                       std::atomic<int64_t>* checks)
      : ob::StateValidityChecker(si), map_(map), checks_(checks) {}
  bool isValid(const ob::State* s) const override {
    ++*checks_;
    return !map_.pointCollides(toVec(s));
  }

 private:
  const VoxelGrid& map_;
  std::atomic<int64_t>* checks_;
};

// Exact voxel traversal: every voxel the segment touches is free (no sampling resolution).
class VoxelMotionValidator : public ob::MotionValidator {
 public:
  VoxelMotionValidator(const ob::SpaceInformationPtr& si, const VoxelGrid& map,
                       std::atomic<int64_t>* checks)
      : ob::MotionValidator(si), map_(map), checks_(checks) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    ++*checks_;
    const bool ok = !segmentCollidesConservative(map_, toVec(s1), toVec(s2));
    (ok ? valid_ : invalid_)++;
    return ok;
  }

  // Last valid state by stepping a quarter voxel at a time (RRT* itself does not call this).
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    const Vec3 a = toVec(s1), b = toVec(s2);
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(4.0 * len / map_.resolution())));
    double t_ok = 0.0;
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      if (segmentCollidesConservative(map_, a, a + t * (b - a))) break;
      t_ok = t;
    }
    if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, t_ok, last_valid.first);
    last_valid.second = t_ok;
    return false;
  }

 private:
  const VoxelGrid& map_;
  std::atomic<int64_t>* checks_;
};

// Seeds OMPL's uniform sampling locally (see rrt_star.h).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

// Uniform over the free voxels of the map (each voxel's cube uniformly): the uniform
// distribution on X_free that RRT*'s guarantees assume, instead of the box, where most samples
// of a cluttered inflated map fall inside obstacles and steer the tree into them. With
// probability guide_bias the sample is taken near the exact voxel route start -> goal instead
// (geodesic_guide.h VoxelRoute): a route voxel uniformly, then a free point within
// guide_spread of it (else a point of that voxel). The mixture keeps a density bounded below on
// all of X_free, which RRT*'s asymptotic optimality needs, and puts samples into passages one
// or two voxels wide, which uniform samples almost never hit.
class FreeSpaceSampler : public ob::StateSampler {
 public:
  // route_cdf: cumulative weights of the route voxels (empty: uniform along the route).
  FreeSpaceSampler(const ob::StateSpace* space, uint32_t seed, const VoxelGrid& map,
                   std::shared_ptr<const std::vector<int64_t>> free,
                   std::shared_ptr<const std::vector<int64_t>> route,
                   std::shared_ptr<const std::vector<double>> route_cdf, double guide_bias,
                   double guide_spread)
      : ob::StateSampler(space),
        map_(map),
        free_(std::move(free)),
        route_(std::move(route)),
        route_cdf_(std::move(route_cdf)),
        guide_bias_(guide_bias),
        guide_spread_(guide_spread) {
    rng_.setLocalSeed(seed);
  }
  void sampleUniform(ob::State* s) override {
    auto* r = s->as<ob::RealVectorStateSpace::StateType>();
    const double res = map_.resolution();
    auto inVoxel = [&](int64_t idx) {
      const Vec3i c = map_.unlinear(idx);
      for (int a = 0; a < 3; ++a)
        r->values[a] = map_.origin()(a) + (c(a) + rng_.uniform01()) * res;
    };
    if (route_ && !route_->empty() && rng_.uniform01() < guide_bias_) {
      const int64_t v = (*route_)[pickRouteVoxel()];
      const Vec3 c = map_.center(map_.unlinear(v));
      constexpr int kTries = 3;  // free points near the route, else the route voxel itself
      for (int t = 0; t < kTries; ++t) {
        Vec3 q;
        for (int a = 0; a < 3; ++a) q(a) = c(a) + rng_.uniformReal(-guide_spread_, guide_spread_);
        if (!map_.pointCollides(q)) {
          for (int a = 0; a < 3; ++a) r->values[a] = q(a);
          return;
        }
      }
      inVoxel(v);
      space_->enforceBounds(s);
      return;
    }
    inVoxel((*free_)[rng_.uniformInt(0, static_cast<int>(free_->size()) - 1)]);
    space_->enforceBounds(s);
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double d) override {
    fallback_.sampleUniformNear(s, near, d);
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sd) override {
    fallback_.sampleGaussian(s, mean, sd);
  }

 private:
  size_t pickRouteVoxel() {
    if (!route_cdf_ || route_cdf_->size() != route_->size())
      return static_cast<size_t>(rng_.uniformInt(0, static_cast<int>(route_->size()) - 1));
    const double x = rng_.uniform01() * route_cdf_->back();
    const auto it = std::upper_bound(route_cdf_->begin(), route_cdf_->end(), x);
    return std::min(route_->size() - 1, static_cast<size_t>(it - route_cdf_->begin()));
  }
  const VoxelGrid& map_;
  std::shared_ptr<const std::vector<int64_t>> free_, route_;
  std::shared_ptr<const std::vector<double>> route_cdf_;
  double guide_bias_, guide_spread_;
  ob::RealVectorStateSampler fallback_{space_};
};

// Cumulative sampling weights of the route voxels: 1 + narrow_weight x (occupied or
// out-of-map voxels among the 26 neighbours). A voxel in open space weighs 1, one in a
// one-voxel shaft up to 1 + 24 w: a tree crosses a passage about one voxel per sample that
// lands just ahead of its frontier there, whereas one sample carries it metres through open
// space. Linear and mild (w = 0.1: a shaft voxel 3.4x an open one) on purpose: on 100 obstacle
// maps x 2 runs, w = 0 / 0.1 / 1 and 0.1 x blocked^2 failed 4 / 0 / 2 / 2 runs, since most
// route voxels of an obstacle map touch an obstacle and a strong weight starves the rest.
std::vector<double> routeNarrowCdf(const VoxelGrid& map, const std::vector<int64_t>& route,
                                   double narrow_weight) {
  std::vector<double> cdf;
  cdf.reserve(route.size());
  double total = 0.0;
  const Vec3i n = map.dims();
  for (const int64_t v : route) {
    const Vec3i c = map.unlinear(v);
    int blocked = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Vec3i q = c + Vec3i(dx, dy, dz);
          if ((q.array() < 0).any() || (q.array() >= n.array()).any() || map.occupied(q))
            ++blocked;
        }
    total += 1.0 + narrow_weight * blocked;
    cdf.push_back(total);
  }
  return cdf;
}

// RRT* whose goal-bias RNG is seeded locally and whose tree size is visible.
class SeededRrtStar : public og::RRTstar {
 public:
  SeededRrtStar(const ob::SpaceInformationPtr& si, uint32_t seed) : og::RRTstar(si) {
    rng_.setLocalSeed(seed);
  }
  size_t treeSize() const { return nn_ ? nn_->size() : 0; }
};

}  // namespace

std::string RrtStarFrontEnd::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> RrtStarFrontEnd::paramInfo() const { return describeParams(params_); }

std::string RrtStarFrontEnd::configure(const std::string& yaml) {
  return detail::configureFromYaml(yaml, &params_);
}

Result<Path> RrtStarFrontEnd::plan(const Problem& problem, const StopCondition& stop) {
  using R = Result<Path>;
  Stopwatch watch;
  const Result<bool> check = checkProblem(problem);
  if (!check.ok()) return R::failureFrom(check);
  const std::string perr = params_.validate();
  if (!perr.empty()) return R::failure(Status::kInvalidInput, perr);
  installOmplLogging();
  const VoxelGrid& map = *problem.map;
  const RrtStarParams& p = params_;

  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  const Box box = map.box();
  for (int a = 0; a < 3; ++a) {
    bounds.setLow(a, box.lo(a));
    // The upper face is outside the map (voxel index = floor): stay just below it.
    bounds.setHigh(a, std::nextafter(box.hi(a), box.lo(a)));
  }
  space->setBounds(bounds);
  std::map<std::string, double> stats;
  Rng rng(problem.seed);
  const uint32_t sampler_seed = ompl32(rng.next());
  const uint32_t planner_seed = ompl32(rng.next());
  if (p.sample_free_space) {
    auto free = std::make_shared<std::vector<int64_t>>();
    for (int64_t i = 0; i < map.numVoxels(); ++i)
      if (!map.occupiedLinear(i)) free->push_back(i);
    std::shared_ptr<const std::vector<int64_t>> route;
    std::shared_ptr<const std::vector<double>> route_cdf;
    if (p.guide_bias > 0.0) {
      Stopwatch guide_watch;
      detail::VoxelRoute guide;
      if (guide.build(map, problem.goal.pos, problem.goal_tolerance, stop,
                      p.route_budget_share * stop.remaining()))
        route = std::make_shared<const std::vector<int64_t>>(guide.routeFrom(problem.start.pos));
      if (route && p.guide_narrow_weight > 0.0) {
        auto cdf = std::make_shared<std::vector<double>>(routeNarrowCdf(map, *route, p.guide_narrow_weight));
        stats["guide_narrow_share"] =
            cdf->empty() ? 0.0 : 1.0 - static_cast<double>(route->size()) / cdf->back();
        route_cdf = std::move(cdf);
      }
      stats["guide_time"] = guide_watch.seconds();
      stats["guide_route_voxels"] = route ? static_cast<double>(route->size()) : 0.0;
    }
    const double bias = p.guide_bias, spread = p.guide_spread;
    space->setStateSamplerAllocator(
        [sampler_seed, &map, free, route, route_cdf, bias, spread](const ob::StateSpace* s) {
          return std::make_shared<FreeSpaceSampler>(s, sampler_seed, map, free, route, route_cdf,
                                                    bias, spread);
        });
  } else {
    space->setStateSamplerAllocator([sampler_seed](const ob::StateSpace* s) {
      return std::make_shared<SeededSampler>(s, sampler_seed);
    });
  }

  auto si = std::make_shared<ob::SpaceInformation>(space);
  std::atomic<int64_t> checks{0};
  si->setStateValidityChecker(std::make_shared<VoxelValidityChecker>(si, map, &checks));
  si->setMotionValidator(std::make_shared<VoxelMotionValidator>(si, map, &checks));
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
  for (int a = 0; a < 3; ++a) {
    start[a] = problem.start.pos(a);
    goal[a] = problem.goal.pos(a);
  }
  pdef->addStartState(start);
  auto goal_region = std::make_shared<ob::GoalState>(si);
  goal_region->setState(goal);
  const double threshold = p.goal_threshold > 0.0
                               ? std::min(p.goal_threshold, problem.goal_tolerance)
                               : problem.goal_tolerance;
  // OMPL tests distance < threshold; a zero tolerance still needs an (epsilon) region.
  goal_region->setThreshold(std::max(threshold, std::numeric_limits<double>::epsilon()));
  pdef->setGoal(goal_region);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  double first_solution_time = -1.0;
  pdef->setIntermediateSolutionCallback(
      [&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost) {
        if (first_solution_time < 0.0) first_solution_time = watch.seconds();
      });

  auto planner = std::make_shared<SeededRrtStar>(si, planner_seed);
  if (p.range > 0.0) planner->setRange(p.range);
  planner->setGoalBias(p.goal_bias);
  planner->setRewireFactor(p.rewire_factor);
  planner->setKNearest(p.k_nearest);
  planner->setDelayCC(p.delay_collision_checking);
  planner->setProblemDefinition(pdef);
  planner->setup();

  // The planner's own budget runs on the caller's clock (thread CPU time or wall time).
  const StopCondition budget = StopCondition::afterSeconds(p.time_budget, stop.clock());
  bool hit_time = false, hit_iterations = false;
  ob::PlannerTerminationCondition ptc([&] {
    if (stop.shouldStop() || budget.expired()) return hit_time = true;
    if (p.max_iterations > 0 && static_cast<int64_t>(planner->numIterations()) >= p.max_iterations)
      return hit_iterations = true;
    return false;
  });
  const ob::PlannerStatus status = planner->solve(ptc);

  stats["samples"] = planner->numIterations();
  stats["expansions"] = static_cast<double>(planner->treeSize());
  if (first_solution_time >= 0.0) stats["first_solution_time"] = first_solution_time;
  auto finish = [&](R r) {
    stats["collision_checks"] = static_cast<double>(checks.load());
    stats["time"] = watch.seconds();
    r.stats = stats;
    return r;
  };
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
    if (stop.cancelled()) return finish(R::failure(Status::kCancelled, "RRT* cancelled"));
    std::ostringstream os;
    os << "RRT* found no path within " << threshold << " m of the goal after "
       << planner->numIterations() << " iterations";
    if (hit_time || !hit_iterations)
      return finish(R::failure(Status::kTimeout, os.str() + " (time budget)"));
    return finish(R::failure(Status::kNoSolution, os.str() + " (iteration limit)"));
  }
  stats["planner_cost"] = planner->bestCost().value();

  Path path;
  const auto* solution = pdef->getSolutionPath()->as<og::PathGeometric>();
  for (size_t i = 0; i < solution->getStateCount(); ++i)
    path.positions.push_back(toVec(solution->getState(i)));
  if (path.positions.empty() || path.positions.front() != problem.start.pos)
    path.positions.insert(path.positions.begin(), problem.start.pos);
  if (p.connect_goal && path.positions.back() != problem.goal.pos &&
      !segmentCollidesConservative(map, path.positions.back(), problem.goal.pos)) {
    ++checks;
    path.positions.push_back(problem.goal.pos);
  }
  if (p.simplify) {
    int64_t n = 0;
    path = shortcutPath(removeCollinear(path, kCollinearTol), map, &n);
    checks += n;
  }
  stats["cost"] = path.length();
  return finish(R::success(std::move(path)));
}

QP_REGISTER(frontEndRegistry(), "rrt_star", RrtStarFrontEnd);

}  // namespace quadplan
