#include "quadplan/core/result.h"

namespace quadplan {

namespace {
struct StatusName {
  Status status;
  const char* name;
};
constexpr StatusName kStatusNames[] = {
    {Status::kSuccess, "success"},
    {Status::kInvalidInput, "invalid_input"},
    {Status::kStartInCollision, "start_in_collision"},
    {Status::kGoalInCollision, "goal_in_collision"},
    {Status::kOutOfBounds, "out_of_bounds"},
    {Status::kNoSolution, "no_solution"},
    {Status::kTimeout, "timeout"},
    {Status::kCancelled, "cancelled"},
    {Status::kInfeasible, "infeasible"},
    {Status::kNumericalFailure, "numerical_failure"},
    {Status::kValidationFailed, "validation_failed"},
    {Status::kIoError, "io_error"},
    {Status::kUnknownName, "unknown_name"},
    {Status::kInternalError, "internal_error"},
};
}  // namespace

const char* toString(Status s) {
  for (const auto& e : kStatusNames)
    if (e.status == s) return e.name;
  return "internal_error";
}

bool statusFromString(const std::string& name, Status* out) {
  for (const auto& e : kStatusNames)
    if (name == e.name) {
      *out = e.status;
      return true;
    }
  return false;
}

}  // namespace quadplan
