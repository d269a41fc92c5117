#pragma once
// The Node tooling of the cross-checks with Foxglove's own libraries: `node` (as CMake found it)
// and the npm modules that tests/mcap/node/package-lock.json pins. Missing, it fails a test where
// CI promises it (tools/test.sh installs it) and skips the test elsewhere.
#include <filesystem>
#include <string>

#include "shell.hpp"

namespace qvsim::testing {

/// What of the tooling is missing ("" if nothing): `node` is its path ("" if CMake found none),
/// `node_dir` the folder of package.json.
inline std::string node_tooling_missing(const std::string& node, const std::filesystem::path& node_dir) {
  if (node.empty()) {
    return "node was not found when CMake configured the build (install nodejs and re-run cmake)";
  }
  for (const char* package : {"@mcap/core", "@foxglove/wasm-zstd", "@foxglove/wasm-lz4", "lz4js",
                              "@foxglove/omgidl-parser", "@foxglove/omgidl-serialization", "typescript"}) {
    if (!std::filesystem::exists(node_dir / "node_modules" / package)) {
      return std::string(package) + " is not installed: run `npm ci` in " + node_dir.string();
    }
  }
  return "";
}

}  // namespace qvsim::testing

// The first statement of a test that needs the tooling. A macro: GTEST_SKIP and FAIL return from
// the test body itself.
#define QVSIM_REQUIRE_NODE_TOOLING(node, node_dir)                                    \
  if (const std::string why = qvsim::testing::node_tooling_missing(node, node_dir); !why.empty()) { \
    if (qvsim::testing::tooling_promised()) {                                        \
      FAIL() << why << " (CI=true: tools/test.sh installs it)";                       \
    }                                                                                \
    GTEST_SKIP() << why;                                                             \
  }
