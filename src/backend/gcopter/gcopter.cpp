#include "quadplan/backend/gcopter/gcopter.h"

#include <cmath>

#include "quadplan/backend/gcopter/problem.h"
#include "quadplan/core/log.h"
#include "quadplan/core/yaml_params.h"

namespace quadplan {
namespace gcopter {

std::string GcopterParams::validate() const {
  // Ranges are stated in visit(); only the rules that relate fields are written here.
  std::string e = checkRanges(*this);
  if (!e.empty()) return "gcopter: " + e;
  if (optimizer != "lbfgs" && optimizer != "ceres")
    return "gcopter: optimizer must be 'lbfgs' or 'ceres', got '" + optimizer + "'";
  e = check.validate();
  if (!e.empty()) return "gcopter: " + e;
  return "";
}

std::string GcopterBackEnd::setParams(const GcopterParams& params) {
  const std::string err = params.validate();
  if (err.empty()) params_ = params;
  return err;
}

std::string GcopterBackEnd::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> GcopterBackEnd::paramInfo() const { return describeParams(params_); }

std::string GcopterBackEnd::configure(const std::string& yaml) {
  GcopterParams p = params_;
  std::string err;
  try {
    if (!readYaml(YAML::Load(yaml), &p, &err)) return "gcopter: " + err;
  } catch (const YAML::Exception& e) {
    return std::string("gcopter: malformed YAML: ") + e.what();
  }
  return setParams(p);
}

TrajectoryLimits GcopterBackEnd::checkLimits(const BackEndInput& input) const {
  TrajectoryLimits l;
  l.v_max = input.limits.v_max;
  l.a_max = input.limits.a_max;
  l.check_acceleration = false;  // the formulation bounds thrust and tilt, not |a|
  l.thrust_min_floor = params_.min_thrust;
  l.body_rate_max = params_.max_body_rate;
  l.tilt_max = params_.max_tilt;
  return l;
}

namespace {
Status stopStatus(const StopCondition& stop) {
  return stop.cancelled() ? Status::kCancelled : Status::kTimeout;
}
}  // namespace

Result<Trajectory> GcopterBackEnd::optimize(const BackEndInput& input, const StopCondition& stop) {
  using R = Result<Trajectory>;
  Stopwatch total;
  std::map<std::string, double> stats;
  auto fail = [&](Status s, const std::string& msg) {
    R r = R::failure(s, msg);
    stats["time"] = total.seconds();
    r.stats = stats;
    return r;
  };
  if (stop.shouldStop()) return fail(stopStatus(stop), "gcopter: stopped before start");
  const std::string perr = params_.validate();
  if (!perr.empty()) return fail(Status::kInvalidInput, perr);
  const std::string lerr = input.limits.validate();
  if (!lerr.empty()) return fail(Status::kInvalidInput, "gcopter: " + lerr);

  const TrajectoryLimits limits = checkLimits(input);
  CheckTarget target;
  target.start = input.start;
  target.goal = input.goal;
  target.corridor = &input.corridor;
  target.map = input.map.get();
  target.vehicle = input.vehicle;

  // Stage 1 as configured; stage 2 (fallback) with long polytopes split into pieces of
  // retry_piece_length, which gives the trajectory the freedom one quintic per polytope
  // lacks in long cells or sharp turns (heavier weights cannot fix that).
  std::vector<GcopterParams> stages{params_};
  if (params_.retry_piece_length < params_.max_piece_length) {
    GcopterParams split = params_;
    split.max_piece_length = params_.retry_piece_length;
    stages.push_back(split);
  }
  int iterations = 0, evaluations = 0, attempts = 0;
  double setup_time = 0.0, opt_time = 0.0, check_time = 0.0;
  std::string last_message;
  for (size_t stage = 0; stage < stages.size(); ++stage) {
    const GcopterParams& sp = stages[stage];
    Stopwatch phase;
    GcopterProblem prob;
    const auto setup = prob.setup(input, sp, stop);
    setup_time += phase.seconds();
    stats["setup_time"] = setup_time;
    stats["polytopes"] = static_cast<double>(input.corridor.size());
    if (!setup.ok()) {
      if (stage == 0) return fail(setup.status, setup.message);
      last_message += " (split stage: " + setup.message + ")";
      break;  // keep reporting the stage-1 post-check failure
    }
    stats["stage"] = static_cast<double>(stage);
    stats["pieces"] = prob.pieces();
    stats["pruned"] = prob.pruned();
    stats["variables"] = prob.numVariables();
    stats["init_iterations"] = prob.initReport().iterations;
    Eigen::VectorXd x = prob.initialGuess();

    MinimizerOptions opt;
    opt.memory = sp.lbfgs_memory;
    opt.max_iterations = sp.max_iterations;
    opt.rel_cost_tol = sp.rel_cost_tol;
    opt.past = sp.lbfgs_past;
    const Objective f = [&prob](const Eigen::VectorXd& z, Eigen::VectorXd* g) {
      return prob.cost(z, g);
    };
    for (int retry = 0; retry <= sp.max_retries; ++retry) {
      if (retry > 0) {  // resume from the last point with heavier penalties
        PenaltySetup& p = prob.penalty();
        p.w_corridor *= sp.retry_weight_factor;
        p.w_speed *= sp.retry_weight_factor;
        p.w_thrust *= sp.retry_weight_factor;
        p.w_body_rate *= sp.retry_weight_factor;
        p.w_tilt *= sp.retry_weight_factor;
      }
      phase = Stopwatch();
      const MinimizerReport rep = minimize(sp.optimizer, f, &x, opt, stop);
      opt_time += phase.seconds();
      iterations += rep.iterations;
      evaluations += rep.evaluations;
      stats["attempts"] = ++attempts;
      stats["iterations"] = iterations;
      stats["evaluations"] = evaluations;
      stats["opt_time"] = opt_time;
      if (rep.status == MinimizerStatus::kStopped)
        return fail(stopStatus(stop), "gcopter: stopped during optimisation");
      Trajectory traj;
      if (!x.allFinite() || !prob.trajectory(x, &traj))
        return fail(Status::kNumericalFailure,
                    std::string("gcopter: optimiser produced an invalid point (") +
                        toString(rep.status) + ")");
      Eigen::VectorXd g(x.size());
      stats["cost"] = prob.cost(x, &g);
      stats["energy"] = prob.lastTerms().energy;
      stats["duration"] = traj.duration();
      stats["jerk_integral"] = traj.integralSquaredDerivative(3);

      phase = Stopwatch();
      const TrajectoryCheckReport check = checkTrajectory(traj, target, limits, sp.check);
      check_time += phase.seconds();
      stats["check_time"] = check_time;
      stats["max_speed"] = check.max_speed;
      if (check.ok) {
        stats["time"] = total.seconds();
        return R::success(std::move(traj), stats);
      }
      last_message = check.message;
      logDebug("gcopter: post-check failed (stage ", stage, ", attempt ", retry + 1,
               "): ", check.message);
      if (stop.shouldStop()) return fail(stopStatus(stop), "gcopter: stopped after a failed check");
    }
  }
  return fail(Status::kValidationFailed, "gcopter: post-check failed after " +
                                             std::to_string(attempts) +
                                             " attempts: " + last_message);
}

QP_REGISTER(backEndRegistry(), "gcopter", GcopterBackEnd);

}  // namespace gcopter
}  // namespace quadplan
