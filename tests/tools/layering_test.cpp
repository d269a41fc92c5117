// The dependency rule of docs/architecture.md, checked on the sources' own #include lines:
// tools/qvsim → launch → services/* → libs/*, nothing includes upward, and the math core
// (libs/physics, libs/estimation) includes no DDS, no services and no other library but itself.
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

const fs::path kRoot = QVSIM_SOURCE_DIR;

/// One quoted #include line of a source file.
struct Include final {
  std::string file;  ///< the including file, relative to the source root
  int line = 0;
  std::string target;  ///< what it includes, as written
};

std::vector<Include> includes_under(const fs::path& dir) {
  static const std::regex quoted(R"re(^\s*#\s*include\s*"([^"]+)")re");
  std::vector<Include> out;
  for (const auto& entry : fs::recursive_directory_iterator(kRoot / dir)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".cpp" && ext != ".hpp" && ext != ".in")) {
      continue;
    }
    std::ifstream in(entry.path());
    std::string text;
    int number = 0;
    while (std::getline(in, text)) {
      ++number;
      std::smatch m;
      if (std::regex_search(text, m, quoted)) {
        out.push_back({fs::relative(entry.path(), kRoot).string(), number, m[1]});
      }
    }
  }
  return out;
}

std::string root_of(const std::string& target) {
  const std::size_t slash = target.find('/');
  return slash == std::string::npos ? "" : target.substr(0, slash);
}

/// Every include under `dir` whose root is one of `forbidden`, as "file:line: target" lines.
std::string violations(const fs::path& dir, const std::set<std::string>& forbidden) {
  std::string out;
  for (const Include& i : includes_under(dir)) {
    // The CLI's own headers have no folder ("run_command.hpp").
    const bool cli_header = root_of(i.target).empty() && i.target.ends_with("_command.hpp");
    if (forbidden.contains(root_of(i.target)) || cli_header) {
      out += i.file + ":" + std::to_string(i.line) + ": " + i.target + "\n";
    }
  }
  return out;
}

const std::set<std::string> kServiceRoots = {"common", "dynamics", "sensors", "estimator", "controller", "recorder"};

std::set<std::string> with(std::set<std::string> a, const std::set<std::string>& b) {
  a.insert(b.begin(), b.end());
  return a;
}

TEST(Layering, TheScannerSeesTheIncludesItJudges) {
  // A scanner that read nothing would pass every rule below.
  EXPECT_GT(includes_under("libs").size(), 100u);
  EXPECT_GT(includes_under("launch").size(), 20u);
  EXPECT_EQ(violations("tools/qvsim", {"launch"}).empty(), false) << "the CLI is expected to use the launcher";
}

TEST(Layering, LibrariesIncludeNoServiceLauncherOrCli) {
  EXPECT_EQ(violations("libs", with(kServiceRoots, {"launch", "tools"})), "");
}

TEST(Layering, ServicesIncludeNoLauncherOrCli) {
  EXPECT_EQ(violations("services", {"launch", "tools"}), "");
}

TEST(Layering, TheLauncherIncludesNoCli) { EXPECT_EQ(violations("launch", {"tools"}), ""); }

TEST(Layering, TheMathCoreIncludesOnlyItself) {
  const std::set<std::string> others = with(kServiceRoots, {"launch", "tools", "bus", "messages", "mcap", "core",
                                                            "process", "report", "experiments"});
  EXPECT_EQ(violations("libs/physics", with(others, {"estimation"})), "");
  EXPECT_EQ(violations("libs/estimation", others), "");
}

TEST(Layering, TheExperimentsUseNoDds) {
  // The paper's reproductions run on the math core and the scenario types alone.
  EXPECT_EQ(violations("libs/experiments", with(kServiceRoots, {"launch", "tools", "bus", "mcap", "report", "process"})),
            "");
}

}  // namespace
