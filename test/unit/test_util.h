// Helpers shared by the unit tests.
#pragma once

#include <stdexcept>
#include <string>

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
