#pragma once
// Reading a run's JSON files in the tests (summary.json, <service>.json: core/json_file.hpp).
// A member a test reads is there: `.at()` throws for a missing one, and gtest reports the
// exception as the test's failure; nothing is read as a default.
#include <cmath>
#include <string>

#include "core/json_file.hpp"

namespace qvsim::testing {

/// Member `key` of `object` as a number: NaN where the file has null (a non-finite double is
/// written as null, core/json_file.hpp). Throws when `object` has no `key`.
inline double number(const core::Json& object, const std::string& key) {
  const core::Json& n = object.at(key);
  return n.is_null() ? std::nan("") : n.get<double>();
}

}  // namespace qvsim::testing
