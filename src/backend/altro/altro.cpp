#include "quadplan/backend/altro/altro.h"

#include "quadplan/backend/altro/solver.h"
#include "quadplan/core/log.h"
#include "quadplan/core/yaml_params.h"
#include "../../frontend/configure_yaml.h"

namespace quadplan {
namespace altro {

std::string AltroBackEnd::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> AltroBackEnd::paramInfo() const { return describeParams(params_); }

std::string AltroBackEnd::configure(const std::string& yaml) {
  const std::string err = detail::configureFromYaml(yaml, &params_);
  return err.empty() ? err : "altro: " + err;
}

TrajectoryLimits AltroBackEnd::checkLimits(const BackEndInput& input) const {
  TrajectoryLimits l;
  l.v_max = input.limits.v_max;
  l.a_max = input.limits.a_max;
  l.check_acceleration = false;  // thrust and tilt are bounded, not |a|
  l.body_rate_max = params_.max_body_rate;
  l.tilt_max = params_.max_tilt;
  return l;
}

Result<Trajectory> knotTrajectory(const AltroProblem& problem, const std::vector<StateVec>& X,
                                  const std::vector<InputVec>& U) {
  KnotSequence ks;
  ks.dt = problem.dt();
  const int N = problem.N();
  for (int k = 0; k <= N; ++k) {
    const StateVec& x = X[k];
    ks.positions.push_back(x.segment<3>(kP));
    ks.velocities.push_back(x.segment<3>(kV));
    // The thrust is held over each interval, so the true acceleration jumps at a knot from
    // R(q_k) e3 F_{k-1} / m - g to R(q_k) e3 F_k / m - g (the direction of the thrust is
    // continuous, its size is not). The C^2 interpolation needs one value: the mean of the
    // two sides (thrust direction exact, size the mean). Taking one side (as before) put the
    // whole jump into the neighbouring piece's jerk, and the jerk across the rotating thrust
    // axis is what the post-check reads as body rate (test_altro: 4x the gap to the knots'
    // body rate on alternating thrust). The first and last knots have one side only.
    const InputVec u_knot =
        k == 0 ? U[0] : k == N ? U[N - 1] : InputVec(0.5 * (U[k - 1] + U[k]));
    ks.accelerations.push_back(problem.model().acceleration(x, u_knot));
    ks.attitudes.push_back(quatOf(x).normalized());
    ks.body_rates.push_back(x.segment<3>(kW));
    if (k < N) ks.rotor_thrusts.push_back(U[k]);
  }
  return Trajectory::fromKnots(std::move(ks));
}

namespace {
Status stopStatus(const StopCondition& stop) {
  return stop.cancelled() ? Status::kCancelled : Status::kTimeout;
}
}  // namespace

Result<Trajectory> AltroBackEnd::optimize(const BackEndInput& input, const StopCondition& stop) {
  using R = Result<Trajectory>;
  Stopwatch total;
  std::map<std::string, double> stats;
  auto fail = [&](Status s, const std::string& msg) {
    R r = R::failure(s, msg);
    stats["time"] = total.seconds();
    r.stats = stats;
    return r;
  };
  if (stop.shouldStop()) return fail(stopStatus(stop), "altro: stopped before start");
  std::string e = params_.validate();
  if (!e.empty()) return fail(Status::kInvalidInput, e);
  e = input.limits.validate();
  if (!e.empty()) return fail(Status::kInvalidInput, "altro: " + e);
  e = input.vehicle.validate();
  if (!e.empty()) return fail(Status::kInvalidInput, "altro: " + e);
  if (!input.vehicle.drag_coefficient.isZero())
    return fail(Status::kInvalidInput, "altro: the dynamics model has no drag (drag_coefficient "
                                       "must be 0)");
  if (!input.start.pos.allFinite() || !input.start.vel.allFinite() ||
      !input.start.acc.allFinite() || !input.goal.pos.allFinite())
    return fail(Status::kInvalidInput, "altro: non-finite start or goal");
  if (input.corridor.size() == 0) return fail(Status::kInvalidInput, "altro: empty corridor");
  double goal_violation = INFINITY;
  for (const auto& p : input.corridor.polytopes)
    goal_violation = std::min(goal_violation, p.violation(input.goal.pos));
  if (goal_violation > params_.check.corridor_tol)
    return fail(Status::kInfeasible, "altro: the goal lies outside the corridor");

  Stopwatch phase;
  const double c_setup = clockSeconds(BudgetClock::kThreadCpu);
  AltroProblem prob;
  e = prob.setup(input, params_);
  stats["setup_time"] = phase.seconds();
  stats["cpu_setup"] = clockSeconds(BudgetClock::kThreadCpu) - c_setup;
  if (!e.empty()) return fail(Status::kInvalidInput, "altro: " + e);
  stats["knots"] = prob.N() + 1;

  phase = Stopwatch();
  // Thread CPU time per phase (cpu_*; the solver's split in SolveReport::times).
  auto cpuNow = [] { return clockSeconds(BudgetClock::kThreadCpu); };
  double c0 = cpuNow();
  const std::vector<InputVec> U0 = params_.tracking_guess
                                       ? trackingInitialGuess(prob)
                                       : std::vector<InputVec>(prob.N(), prob.hoverInput());
  stats["cpu_guess"] = cpuNow() - c0;
  AlIlqrSolver solver(prob);
  const SolveReport rep = solver.solve(U0, stop);
  stats["solve_time"] = phase.seconds();
  stats["cpu_initial_rollout"] = rep.times.initial_rollout;
  stats["cpu_dynamics"] = rep.times.dynamics;
  stats["cpu_expansion"] = rep.times.expansion;
  stats["cpu_backward"] = rep.times.backward;
  stats["cpu_forward"] = rep.times.forward;
  stats["cpu_outer"] = rep.times.outer;
  stats["cpu_polish"] = rep.times.polish;
  stats["iterations"] = rep.iterations;
  stats["outer_iterations"] = rep.outer_iterations;
  stats["cost"] = rep.cost;
  stats["violation"] = rep.violation;
  stats["polish_iterations"] = rep.polish_iterations;
  stats["rollouts"] = rep.rollouts;
  stats["acceptable"] = rep.acceptable ? 1.0 : 0.0;
  if (rep.stopped) return fail(stopStatus(stop), "altro: stopped during optimisation");
  if (rep.numerical_failure) return fail(Status::kNumericalFailure, "altro: " + rep.message);
  if (!rep.converged) return fail(Status::kInfeasible, "altro: " + rep.message);

  c0 = cpuNow();
  auto traj = knotTrajectory(prob, solver.states(), solver.inputs());
  if (!traj.ok()) return fail(Status::kNumericalFailure, "altro: " + traj.message);
  stats["duration"] = traj.value.duration();
  stats["jerk_integral"] = traj.value.integralSquaredDerivative(3);
  stats["cpu_interpolation"] = cpuNow() - c0;

  CheckTarget target;
  target.start = input.start;
  target.goal = input.goal;
  target.goal.vel.setZero();  // the solver ends at rest (terminal rows), whatever the reference
  target.corridor = &input.corridor;
  target.map = input.map.get();
  target.vehicle = input.vehicle;
  phase = Stopwatch();
  c0 = cpuNow();
  const TrajectoryCheckReport check =
      checkTrajectory(traj.value, target, checkLimits(input), params_.check);
  stats["check_time"] = phase.seconds();
  stats["cpu_check"] = cpuNow() - c0;
  stats["max_speed"] = check.max_speed;
  if (!check.ok) {
    logDebug("altro: post-check failed: ", check.message);
    return fail(Status::kValidationFailed, "altro: post-check failed: " + check.message);
  }
  stats["time"] = total.seconds();
  return R::success(std::move(traj.value), stats);
}

QP_REGISTER(backEndRegistry(), "altro", AltroBackEnd);

}  // namespace altro
}  // namespace quadplan
