// GCOPTER-style back-end (Wang et al., T-RO 2022), registered as "gcopter".
//
// Pipeline: (1) close the polytopes with a bounding box, enumerate the overlap vertices
// (empty overlap -> kInfeasible); (2) shortest path start -> overlaps -> goal, dropping
// polytopes the path crosses for less than prune_length when their neighbours overlap;
// (3) MINCO minimum-jerk pieces (one per remaining polytope by default), durations from
// distance / (init_speed_ratio v_max); (4) L-BFGS on the unconstrained (tau, xi) problem of
// problem.h; (5) independent post-check (GCOPTER itself has none). If the check fails, the
// optimisation resumes from its result with every penalty weight multiplied by
// retry_weight_factor, up to max_retries times; if all fail, the problem is rebuilt once with
// polytopes split into pieces of at most retry_piece_length (stage 1; one quintic per long
// polytope can be geometrically unable to stay inside, which weights cannot fix) and retried
// the same way. The result is a success only if a check passes. Only the corridor, start and
// goal drive the optimisation; the reference path only sizes the bounding box.
//
// Statuses: kInvalidInput (bad params/input), kInfeasible (empty overlap, start/goal outside
// the corridor), kTimeout / kCancelled (StopCondition), kNumericalFailure, kValidationFailed
// (post-check; the message names the constraint and its worst value).
// Stats: time, setup_time (geometry + initial guess), opt_time, check_time [s], iterations,
// evaluations, init_iterations, attempts, stage (0 or 1), polytopes, pruned, pieces,
// variables, cost, energy, duration [s], jerk_integral [m^2/s^5], max_speed [m/s].
#pragma once

#include <string>

#include "quadplan/backend/backend.h"
#include "quadplan/backend/gcopter/params.h"
#include "quadplan/check/trajectory_check.h"

namespace quadplan {
namespace gcopter {

class GcopterBackEnd : public BackEnd {
 public:
  std::string name() const override { return "gcopter"; }
  // YAML mapping with GcopterParams keys; "" on success, else the error (params unchanged).
  std::string configure(const std::string& yaml) override;
  std::string paramsYaml() const override;
  std::vector<ParamInfo> paramInfo() const override;
  Result<Trajectory> optimize(const BackEndInput& input, const StopCondition& stop) override;

  const GcopterParams& params() const { return params_; }
  // Returns validate()'s message; params are only replaced when valid.
  std::string setParams(const GcopterParams& params);
  // The limits the post-check applies to a result for `input`.
  TrajectoryLimits checkLimits(const BackEndInput& input) const;

 private:
  GcopterParams params_;
};

}  // namespace gcopter
}  // namespace quadplan
