// Helpers shared by the unit tests.
#pragma once

#include <stdexcept>
#include <string>

#include "quadplan/core/types.h"

#include "quadplan/core/result.h"

namespace quadplan {
namespace testing_util {
// For helper functions that return a value (where ASSERT_* cannot be used): a failed Result
// throws, and gtest records the exception as this test's failure and goes on with the next
// test, instead of the helper handing a default value on to code that may crash the binary.
template <class R>
void requireOk(const R& r, const std::string& what = "") {
  if (!r.ok())
    throw std::runtime_error((what.empty() ? "" : what + ": ") + std::string(toString(r.status)) +
                             ": " + r.message);
}
}  // namespace testing_util
}  // namespace quadplan

#include <cstdlib>

namespace quadplan {
namespace testing_util {
// The shared folder with the real maps: $QUADPLAN_SHARED_DIR, else ../shared next to the
// checkout (the same rule as scripts/quadplan_py/sweep.py). Ends with '/'.
inline std::string sharedDir() {
  const char* env = std::getenv("QUADPLAN_SHARED_DIR");
  return (env && *env ? std::string(env) : std::string(QP_SOURCE_DIR) + "/../shared") + "/";
}
// Rest-to-rest minimum-jerk quintic from a to b in T seconds (peak speed 1.875 |b-a| / T).
inline Trajectory restToRest(const Vec3& a, const Vec3& b, double T) {
  return Trajectory({T}, {hermiteQuintic(a, Vec3::Zero(), Vec3::Zero(), b, Vec3::Zero(),
                                         Vec3::Zero(), T)});
}
inline bool inCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}
}  // namespace testing_util
}  // namespace quadplan

// Skips the test when the real maps are missing, except in CI (CI=true), which must run it.
#define QP_REQUIRE_REAL_MAPS(found, where)                                                  \
  do {                                                                                      \
    if (!(found)) {                                                                         \
      if (::quadplan::testing_util::inCi()) FAIL() << "CI must run this test: no " << where \
                                                   << " (QUADPLAN_SHARED_DIR)";             \
      GTEST_SKIP() << "no " << where << " (QUADPLAN_SHARED_DIR)";                           \
    }                                                                                       \
  } while (0)
