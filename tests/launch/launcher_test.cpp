// The launcher's start sequence (issue 14's cascade, issue 17): nothing in the launcher waits for
// its monitor before the clock starts, so a monitor whose estimate reader matches later than the
// services' lockstep bound (dynamics.lockstep_timeout_s) costs the summary its accuracy figures,
// never the run. The launcher used to hold the dynamics until the monitor had matched the
// estimator's writer (up to 10 s) while the controller waited its own lockstep bound for the
// dynamics: with the monitor 4 s late and a 2 s bound that run failed ("the dynamics ... were not
// matched within 2 s") every time. Runs the real service binaries of build/bin, on Fast DDS, in
// the caller's network namespace (the suite runs in one with only loopback, tools/test.sh).
#include "launch/launcher.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "core/json_file.hpp"
#include "launch/demo_scenario.hpp"
#include "launch/launch_options.hpp"

namespace qvsim::launch {
namespace {

namespace fs = std::filesystem;

TEST(LauncherStart, AMonitorLaterThanTheLockstepBoundDoesNotFailTheRun) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_launcher_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scenario = dir / "late_monitor.yaml";
  {
    // The demo with a 2 s lockstep bound instead of its 10 s.
    std::string text(demo_scenario_text());
    const std::string key = "  lockstep_timeout_s: 10\n";
    const std::size_t at = text.find(key);
    ASSERT_NE(at, std::string::npos) << "the demo's dynamics block has no lockstep_timeout_s: 10";
    text.replace(at, key.size(), "  lockstep_timeout_s: 2\n");
    std::ofstream(scenario) << text;
  }
  LaunchOptions options;
  options.scenario_path = scenario.string();
  options.duration_s = 5.0;
  for (const char* s : kServices) {
    options.backends[s] = bus::BackendKind::fastdds;
  }
  options.domain_id = 176;
  options.out_dir = (dir / "run").string();
  options.log_level = "warn";
  options.timeout_s = 60.0;
  options.service_dir = QVSIM_BIN_DIR;
  options.monitor_estimates_after = std::chrono::seconds(4);  // twice the bound

  EXPECT_EQ(run_scenario(options), LaunchStatus::complete);
  const core::Json summary = core::read_json_file(fs::path(options.out_dir) / "summary.json");
  EXPECT_TRUE(summary.at("complete").get<bool>());
  EXPECT_EQ(summary.at("ticks").get<std::uint64_t>(), 501U);  // 0..500: 5 s at 10 ms
  EXPECT_EQ(summary.at("recording").at("lost").get<std::uint64_t>(), 0U);
  // The monitor was late indeed: it subscribed after the run's last estimate.
  EXPECT_EQ(summary.at("estimates_matched").get<std::uint64_t>(), 0U);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace qvsim::launch
