// ALTRO-style back-end (Howell et al. 2019; the paper's "ALTRO" back-end), registered as
// "altro": iLQR with an augmented Lagrangian on the full 13-state quadrotor dynamics with
// rotor thrusts as inputs (model.h, problem.h, solver.h).
//
// Pipeline: (1) the front-end's timed reference sampled every dt gives N = ceil(T / dt)
// intervals and the tracking reference; each knot gets the polytopes whose time window
// contains it; (2) initial guess: a tracking rollout of the reference (tracking_guess; else
// hover inputs); (3) AL-iLQR; (4) knots (positions, velocities, accelerations R e3 F / m - g
// with F the mean of the two held thrusts, attitudes, body rates, rotor thrusts) ->
// Trajectory::fromKnots; (5) the shared post-check. Success only if the
// solver met constraint_tol and the post-check passed.
//
// Statuses: kInvalidInput (bad params, untimed reference, corridor without time windows,
// vehicle with drag), kInfeasible (goal outside the corridor, or the AL loop ended above
// constraint_tol), kTimeout / kCancelled, kNumericalFailure, kValidationFailed (post-check).
// Stats: time, setup_time, solve_time, check_time [s], iterations, outer_iterations, knots,
// rollouts (line-search trials), polish_iterations, acceptable, cost, violation, duration [s],
// jerk_integral [m^2/s^5], max_speed [m/s]; the thread CPU time [s] per phase: cpu_setup,
// cpu_guess, cpu_initial_rollout, cpu_dynamics, cpu_expansion, cpu_backward, cpu_forward,
// cpu_outer, cpu_polish (solver.h PhaseTimes), cpu_interpolation, cpu_check.
#pragma once

#include <string>

#include "quadplan/backend/altro/problem.h"
#include "quadplan/backend/backend.h"
#include "quadplan/check/trajectory_check.h"

namespace quadplan {
namespace altro {

class AltroBackEnd : public BackEnd {
 public:
  std::string name() const override { return "altro"; }
  std::string configure(const std::string& yaml) override;
  std::string paramsYaml() const override;
  std::vector<ParamInfo> paramInfo() const override;
  Result<Trajectory> optimize(const BackEndInput& input, const StopCondition& stop) override;

  const AltroParams& params() const { return params_; }
  TrajectoryLimits checkLimits(const BackEndInput& input) const;

 private:
  AltroParams params_;
};

// The knot trajectory of a solution (X: N + 1 states, U: N inputs).
Result<Trajectory> knotTrajectory(const AltroProblem& problem, const std::vector<StateVec>& X,
                                  const std::vector<InputVec>& U);

}  // namespace altro
}  // namespace quadplan
