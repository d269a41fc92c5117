// Soak: a long sped-up real-time run of the demo spacecraft with periodic kills and pauses, on
// the real launcher and service processes (loopback, Fast DDS, own domain ids 198..199). What
// must hold at the end:
//  * the run completes: every tick, every service back after each fault, exit codes 0;
//  * memory stays flat: the RSS of every process that lived through the faults (dynamics, the
//    recorder, the launcher itself — allowed in addition the per-estimate series its summary needs)
//    grows less than 5 % from its warm state to its end, and the
//    open descriptors do not grow (a leaked socket or file per restart of a peer would show);
//    the figures are the launcher's own /proc sampling (summary.json "resources",
//    launch/resource_usage.hpp);
//  * the recording stays complete: nothing lost on a keep-all topic, and every state the
//    dynamics published is in the file.
// Two sizes of the same run at 20× the wall clock: `Soak` (10 min of faulted sim time, in the
// default suite and in CI) and `SlowSoak` (3 h, label slow: tools/test.sh --slow), each followed
// by a quiet tail. Faults every `period` of sim time, cycling through: kill the estimator
// (restart after 1 s), pause the sensors 1 s, kill the controller (restarted by the supervision
// policy). The dynamics and the recorder are never killed: they see their peers come and go all
// run long, which is where leaks would collect. Real time, not lockstep: repeated kills in lockstep do not all recover yet
// (docs/services.md, "Known problems").
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "../support/run_json.hpp"
#include "../support/shell.hpp"
#include "core/json_file.hpp"

namespace {

namespace fs = std::filesystem;
using qvsim::core::Json;
using qvsim::testing::number;

// ASan's quarantine keeps freed memory resident, so RSS grows by design in the sanitizer build
// (gcc says so with __SANITIZE_ADDRESS__, clang with __has_feature).
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

struct SoakPlan final {
  const char* label;
  int domain;
  double duration_s;  // sim, the faulted part: duration_s / period_s cycles
  double period_s;    // sim, one kill or pause in each third of it
  int timeout_s;      // wall
};

/// Sim time after the last cycle with no fault: the final pointing check needs the controller
/// killed last to come back and slew again. Its restart alone took 1.7 s wall (34 sim s) under
/// ASan, and in a CI sanitizer stage with two tests at once 80 sim s after the kill were not
/// enough (2.6° left); 10 s wall of quiet is.
constexpr double kQuietTailS = 200.0;

YAML::Node soak_scenario(const SoakPlan& plan) {
  YAML::Node s = YAML::LoadFile(std::string(QVSIM_SOURCE_DIR) + "/scenarios/demo.yaml");
  s["duration_s"] = plan.duration_s + kQuietTailS;
  s["dynamics"]["lockstep"] = false;
  s["dynamics"]["real_time_factor"] = 20;
  s["supervision"]["restart"] = "on_failure";
  s["supervision"]["backoff_s"] = 0.5;
  s["supervision"]["backoff_max_s"] = 1;
  const int cycles = static_cast<int>(plan.duration_s / plan.period_s);
  s["supervision"]["max_restarts"] = cycles;
  const auto fault = [&s](const std::string& name, const char* type, const char* target, double at_s) {
    YAML::Node f;
    f["type"] = type;
    f["target"] = target;
    f["at_s"] = at_s;
    s["faults"][name] = f;
    return f;
  };
  for (int c = 0; c < cycles; ++c) {
    const double t0 = c * plan.period_s;
    const std::string n = std::to_string(c);
    fault("estimator_crash_" + n, "kill", "estimator", t0 + 0.15 * plan.period_s)["restart_after_s"] = 1;
    fault("sensors_stall_" + n, "pause", "sensors", t0 + 0.4 * plan.period_s)["duration_s"] = 1;
    fault("controller_crash_" + n, "kill", "controller", t0 + 0.6 * plan.period_s);  // the policy restarts it
  }
  return s;
}

void run_soak(const SoakPlan& plan) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_soak_" + std::to_string(::getpid()) + "_" + plan.label);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "soak.yaml";
  const YAML::Node scenario = soak_scenario(plan);
  {
    YAML::Emitter out;
    out.SetDoublePrecision(17);
    out << scenario;
    std::ofstream(file) << out.c_str() << "\n";
  }
  const fs::path out_dir = dir / "out";
  const std::string cmd = "timeout -k 5 " + std::to_string(plan.timeout_s + 30) + " '" + QVSIM_BINARY + "' run '" +
                          file.string() + "' --dds fastdds --domain " + std::to_string(plan.domain) + " --out '" +
                          out_dir.string() + "' --timeout " + std::to_string(plan.timeout_s) + " >'" +
                          (dir / "log.txt").string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << qvsim::testing::see(dir / "log.txt");
  const Json summary = qvsim::core::read_json_file(out_dir / "summary.json");
  const Json dynamics = qvsim::core::read_json_file(out_dir / "dynamics.json");
  const Json recorder = qvsim::core::read_json_file(out_dir / "recorder.json");

  // Completed, with every fault injected and every killed service back.
  ASSERT_TRUE(summary.at("complete").get<bool>()) << qvsim::testing::see(dir / "log.txt");
  const int cycles = static_cast<int>(plan.duration_s / plan.period_s);
  int injected = 0;
  for (const Json& f : summary.at("faults")) {
    injected += f.at("injected").get<bool>() ? 1 : 0;
  }
  EXPECT_EQ(injected, 3 * cycles);
  EXPECT_EQ(summary.at("services").at("estimator").at("restarts").get<int>(), cycles);
  EXPECT_EQ(summary.at("services").at("controller").at("restarts").get<int>(), cycles);
  EXPECT_EQ(summary.at("services").at("dynamics").at("restarts").get<int>(), 0);
  for (const auto& [name, s] : summary.at("services").items()) {
    EXPECT_EQ(s.at("exit_code").get<int>(), 0) << name;
  }
  // Still flying: the loop closed again after the last fault.
  EXPECT_LT(number(summary, "attitude_error_deg_final"), 1.0);
  EXPECT_LT(number(summary, "pointing_error_deg_final"), 2.0) << qvsim::testing::see(dir / "log.txt");

  // Memory and descriptors flat in every process that lived through all the faults.
  ASSERT_TRUE(summary.contains("resources") && summary.at("resources").is_object()) << "no resources in summary.json";
  const Json& resources = summary.at("resources");
  // The launcher keeps each matched estimate's error and σ for the summary (RunMonitor, ≤ 64 B
  // each): its allowance is that on top of the 5 %.
  const double launcher_series_kb = 64.0 * summary.at("estimates_matched").get<double>() / 1024.0;
  for (const char* name : {"dynamics", "recorder", "launcher"}) {
    ASSERT_TRUE(resources.contains(name) && resources.at(name).is_object()) << name;
    const Json& r = resources.at(name);
    EXPECT_EQ(r.at("processes").get<int>(), 1) << name;
    ASSERT_TRUE(r.at("verdict").get<bool>())
        << name << " sampled too briefly: " << r.at("life_s").get<double>() << " s";
    if (!kAddressSanitizer) {
      const double allowance_pct =
          std::string_view(name) == "launcher" ? 100.0 * launcher_series_kb / r.at("rss_kb_warm").get<double>() : 0.0;
      EXPECT_LT(number(r, "rss_growth_pct"), 5.0 + allowance_pct)
          << name << ": " << r.at("rss_kb_warm").get<long>() << " kB warm, " << r.at("rss_kb_final").get<long>()
          << " kB at the end";
    }
    EXPECT_LE(r.at("fds_final").get<long>(), r.at("fds_warm").get<long>() + 2) << name << ": descriptors grew";
    std::printf("%-10s RSS %ld kB warm, %ld kB final (%+.2f %%), peak %ld kB; fds %ld -> %ld; %.0f s\n", name,
                r.at("rss_kb_warm").get<long>(), r.at("rss_kb_final").get<long>(), number(r, "rss_growth_pct"),
                r.at("rss_kb_peak").get<long>(), r.at("fds_warm").get<long>(), r.at("fds_final").get<long>(),
                number(r, "life_s"));
  }
  // Every process of a restarted service sampled as a new one.
  EXPECT_EQ(resources.at("estimator").at("processes").get<int>(), cycles + 1);
  EXPECT_EQ(resources.at("controller").at("processes").get<int>(), cycles + 1);

  // The recording is complete: nothing lost on a keep-all topic, every state the dynamics
  // published (one per state_publish_every_ticks) is in the file.
  EXPECT_EQ(summary.at("recording").at("lost").get<long>(), 0);
  EXPECT_EQ(recorder.at("topics").at("qvsim/command").at("lost").get<long>(), 0);
  // The real-time QoS set makes the state best effort: a gap is counted as missing_allowed, and
  // the very last state may leave with the process (no later sample shows its gap).
  const long every = scenario["dynamics"]["state_publish_every_ticks"].as<long>(1);
  const Json& state = recorder.at("topics").at("qvsim/state");
  EXPECT_GE(state.at("messages").get<long>() + state.at("missing_allowed").get<long>(),
            dynamics.at("topics").at("qvsim/state").at("published").get<long>() - 1);
  // The dynamics published one state per `every` ticks; the file holds each of them or counts its
  // gap (a best-effort sample may be dropped: a clean-clone CI run recorded 7996 of 8000, with the
  // four gaps counted), so the accounting above is the check, not the received count alone.
  EXPECT_GE(dynamics.at("topics").at("qvsim/state").at("published").get<long>(),
            summary.at("ticks").get<long>() / every);
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(dir);
  }
}

TEST(Soak, TenMinutesOfSimTimeWithNineFaultsKeepMemoryFlatAndTheRecordingWhole) {
  run_soak(SoakPlan{"bounded", 198, 600.0, 200.0, 120});
}

TEST(SlowSoak, ThreeHoursOfSimTimeWithFaultsKeepMemoryFlatAndTheRecordingWhole) {
  run_soak(SoakPlan{"hours", 199, 10800.0, 600.0, 900});
}

}  // namespace
