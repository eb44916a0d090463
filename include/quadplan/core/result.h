// Status codes and Result<T>: expected failures are values, not exceptions.
#pragma once

#include <map>
#include <string>
#include <utility>

namespace quadplan {

enum class Status {
  kSuccess = 0,
  kInvalidInput,       // malformed parameters, NaN, empty where not allowed
  kStartInCollision,   // start state occupied on the (inflated) map
  kGoalInCollision,    // goal state occupied on the (inflated) map
  kOutOfBounds,        // start/goal or data outside the map box
  kNoSolution,         // search exhausted without reaching the goal
  kTimeout,            // deadline of the StopCondition reached
  kCancelled,          // StopCondition cancelled
  kInfeasible,         // constraints cannot be satisfied (e.g. empty corridor overlap)
  kNumericalFailure,   // NaN/inf produced by an optimiser
  kValidationFailed,   // independent post-check rejected the result
  kIoError,            // unreadable / malformed file
  kUnknownName,        // registry lookup failed
  kInternalError,
};

const char* toString(Status s);
// Parses the strings produced by toString(); returns false if unknown.
bool statusFromString(const std::string& name, Status* out);

template <class T>
struct Result {
  Status status = Status::kInternalError;
  T value{};
  std::map<std::string, double> stats;  // named statistics: iterations, expansions, times [s]
  std::string message;                  // human-readable reason on failure

  bool ok() const { return status == Status::kSuccess; }

  static Result success(T v, std::map<std::string, double> stats = {}) {
    Result r;
    r.status = Status::kSuccess;
    r.value = std::move(v);
    r.stats = std::move(stats);
    return r;
  }
  static Result failure(Status s, std::string msg) {
    Result r;
    r.status = s;
    r.message = std::move(msg);
    return r;
  }
  // Re-wraps another result's failure (status, message, stats) into this value type.
  template <class U>
  static Result failureFrom(const Result<U>& other) {
    Result r;
    r.status = other.status;
    r.message = other.message;
    r.stats = other.stats;
    return r;
  }
};

}  // namespace quadplan
