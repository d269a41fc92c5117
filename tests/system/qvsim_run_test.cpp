// The whole closed loop through the real launcher: `qvsim run scenarios/demo.yaml` with the four
// services as processes on Fast DDS, on Cyclone DDS, on a mixed deployment, and as threads on the
// in-process bus. Checks the requirement's figures in summary.json — the estimate within 1° of the
// truth by 100 s of sim time and the final pointing error below 2° — and lockstep determinism:
// two runs with the same seed give the same truth_sha256, and every deployment gives the same one
// as the in-process run (the vendors move the same samples; in lockstep nothing may differ).
//
// The launcher computes the errors from the samples it hears itself (truth vs estimate at each
// estimator output tick; truth vs the scenario's target); the test holds them to the requirement
// thresholds, not to any earlier run's numbers. Every run is bounded twice: `qvsim run --timeout`
// and timeout(1) around it (whose SIGKILL of the launcher also ends the services: PDEATHSIG).
// Network rule: the services bind to loopback (their default); each run has its own domain id
// (150, 160, 170, 138).
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "../support/run_json.hpp"
#include "../support/shell.hpp"
#include "core/json_file.hpp"

namespace {

namespace fs = std::filesystem;
using qvsim::core::Json;
using qvsim::testing::number;

/// Sim time of each run: the whole demo (detumble, slew, hold) for the thresholds to mean much.
constexpr double kDurationS = 300.0;
constexpr int kRunTimeoutS = 150;

struct RunResult final {
  int exit_code = -1;
  Json summary;  // null when the run wrote none
  fs::path dir;
};

RunResult run_qvsim(const std::string& label, const std::string& dds, int domain, double duration_s = kDurationS) {
  RunResult r;
  r.dir = fs::temp_directory_path() / ("qvsim_system_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  const std::string cmd = "timeout -k 5 " + std::to_string(kRunTimeoutS + 20) + " '" + QVSIM_BINARY + "' run '" +
                          QVSIM_SOURCE_DIR + "/scenarios/demo.yaml' --duration " + std::to_string(duration_s) +
                          " --dds " + dds + " --domain " + std::to_string(domain) + " --out '" + r.dir.string() +
                          "' --timeout " + std::to_string(kRunTimeoutS) + " >'" +
                          (r.dir / "log.txt").string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.summary = qvsim::core::read_json_file_if_present(r.dir / "summary.json").value_or(Json());
  return r;
}

/// The figures every complete demo run must show.
void expect_closed_loop_works(const RunResult& r, double duration_s = kDurationS) {
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  ASSERT_TRUE(r.summary.is_object()) << "no summary.json in " << r.dir;
  EXPECT_TRUE(r.summary.at("complete").get<bool>());
  for (const char* service : {"dynamics", "sensors", "estimator", "controller"}) {
    EXPECT_EQ(r.summary.at("services").at(service).at("exit_code").get<int>(), 0) << service;
    EXPECT_EQ(r.summary.at("services").at(service).at("restarts").get<int>(), 0) << service;
  }
  const double tick_s = 0.01;  // scenarios/demo.yaml
  EXPECT_EQ(r.summary.at("ticks").get<long>(), std::lround(duration_s / tick_s) + 1);
  EXPECT_NEAR(number(r.summary, "sim_time_s"), duration_s, 1e-9);
  EXPECT_GT(number(r.summary, "real_time_factor"), 0.0);
  // Requirement: estimate error < 1° within 100 s of sim time (and from then on), final pointing < 2°.
  EXPECT_LE(number(r.summary, "attitude_converged_s"), 100.0);
  EXPECT_LT(number(r.summary, "attitude_error_deg_final"), 1.0);
  EXPECT_LT(number(r.summary, "pointing_error_deg_final"), 2.0);
  // The estimator took its sun/mag updates (1 Hz each, paired) and the loop closed every 0.1 s.
  EXPECT_GT(r.summary.at("estimator_updates").get<long>(), static_cast<long>(duration_s / 2));
  EXPECT_EQ(r.summary.at("commands_applied").get<long>(), std::lround(duration_s / 0.1));
  // Lockstep on a clean bus: nothing stale, nothing rejected.
  EXPECT_EQ(r.summary.at("stale_commands").get<long>(), 0);
  EXPECT_EQ(r.summary.at("rejected_samples").get<long>(), 0);
  EXPECT_EQ(r.summary.at("truth_sha256").get<std::string>().size(), 64u);
}

std::string sha(const RunResult& r) {
  return r.summary.is_object() ? r.summary.at("truth_sha256").get<std::string>() : "";
}

// One run on the deployment against an in-process run. Two runs of one deployment agree because
// each agrees with the in-process run, which repeats bit for bit (the test below); the
// 16 vendor assignments (label "repeats") add 16 more processes-vs-threads comparisons.
void check_deployment(const std::string& label, const std::string& dds, int domain) {
  const RunResult run = run_qvsim(label, dds, domain);
  expect_closed_loop_works(run);
  const RunResult inproc = run_qvsim(label + "_inproc", "inproc", domain + 2);
  ASSERT_EQ(inproc.exit_code, 0) << qvsim::testing::see(inproc.dir / "log.txt");
  EXPECT_EQ(sha(run), sha(inproc)) << dds << " and in-process runs differ";
  if (!::testing::Test::HasFailure()) {
    for (const RunResult* r : {&run, &inproc}) {
      fs::remove_all(r->dir);
    }
  }
}

TEST(QvsimRun, InprocClosesTheLoopAndRepeatsBitExactly) {
  const RunResult first = run_qvsim("inproc_1", "inproc", 140);
  expect_closed_loop_works(first);
  const RunResult second = run_qvsim("inproc_2", "inproc", 141);
  ASSERT_EQ(second.exit_code, 0);
  EXPECT_EQ(sha(first), sha(second));
  if (!HasFailure()) {
    fs::remove_all(first.dir);
    fs::remove_all(second.dir);
  }
}

TEST(QvsimRun, FastddsProcessesCloseTheLoopAndMatchInproc) { check_deployment("fastdds", "fastdds", 150); }

TEST(QvsimRun, CycloneProcessesCloseTheLoopAndMatchInproc) { check_deployment("cyclone", "cyclone", 160); }

TEST(QvsimRun, MixedVendorsCloseTheLoopAndMatchInproc) {
  check_deployment("mixed", "dynamics=fastdds,sensors=cyclone,estimator=fastdds,controller=cyclone", 170);
}

TEST(QvsimRun, AnIncompleteRunSaysWhyAndWhereItStopped) {
  // A long lockstep run whose controller is killed from outside (no restart policy): the launcher
  // stops the run. Its summary must say that it is incomplete, which service ended it and why,
  // and give the sim time and digest of the ticks that did run, agreeing with dynamics.json.
  const fs::path dir = fs::temp_directory_path() / ("qvsim_system_" + std::to_string(::getpid()) + "_incomplete");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path log = dir / "log.txt";
  const std::string cmd = "timeout -k 5 80 '" + std::string(QVSIM_BINARY) + "' run '" + QVSIM_SOURCE_DIR +
                          "/scenarios/demo.yaml' --duration 100000 --dds fastdds --domain 138 --no-record --out '" +
                          dir.string() + "' --timeout 60 >'" + log.string() + "' 2>&1";
  int status = -1;
  std::thread run([&] { status = std::system(cmd.c_str()); });
  // Until the run has stepped: the launcher's progress line shows sim time > 0 (at most 30 s).
  const bool stepping =
      qvsim::testing::wait_until([&] { return qvsim::testing::launcher_sim_time(log) > 0.0; }, std::chrono::seconds(30));
  // "[q]": the pattern must not match the shell that runs pkill.
  const int killed = qvsim::testing::sh("pkill -KILL -f '[q]vsim-controller.*" + dir.string() + "'");
  run.join();
  ASSERT_TRUE(stepping) << "the run never stepped: " << qvsim::testing::see(log);
  ASSERT_EQ(killed, 0) << "no controller process to kill";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0) << qvsim::testing::see(log);
  ASSERT_TRUE(fs::exists(dir / "summary.json")) << qvsim::testing::see(log);
  const Json summary = qvsim::core::read_json_file(dir / "summary.json");
  EXPECT_FALSE(summary.at("complete").get<bool>());
  ASSERT_TRUE(summary.contains("incomplete") && summary.at("incomplete").is_object())
      << "summary.json has no \"incomplete\"";
  const Json& why = summary.at("incomplete");
  EXPECT_EQ(why.at("service").get<std::string>(), "controller");
  EXPECT_FALSE(why.at("reason").get<std::string>().empty());
  EXPECT_EQ(why.at("expected_last_tick").get<long>(), 10000000);
  // The ticks that ran, as the dynamics itself recorded them.
  const Json dynamics = qvsim::core::read_json_file(dir / "dynamics.json");
  const long last_tick = dynamics.at("last_tick").get<long>();
  EXPECT_GT(last_tick, 0);
  EXPECT_EQ(why.at("last_tick").get<long>(), last_tick);
  EXPECT_EQ(summary.at("ticks").get<long>(), last_tick + 1);
  EXPECT_NEAR(summary.at("sim_time_s").get<double>(), 0.01 * static_cast<double>(last_tick), 1e-9);
  EXPECT_EQ(summary.at("truth_sha256").get<std::string>(), dynamics.at("truth_sha256").get<std::string>());
  EXPECT_NE(summary.at("truth_sha256").get<std::string>(),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855")  // SHA-256 of nothing
      << "the digest covers no tick";
  std::printf("[measured] incomplete run: stopped at tick %ld by the %s (%s)\n", last_tick,
              why.at("service").get<std::string>().c_str(), why.at("reason").get<std::string>().c_str());
  if (!HasFailure()) {
    fs::remove_all(dir);
  }
}

TEST(QvsimRun, RejectsBadFlagsWithExitCode2) {
  for (const std::string flags : {"--dds inproc,cyclone", "--dds sensors=bogus", "--duration -1", "--domain 999"}) {
    const std::string cmd = std::string("'") + QVSIM_BINARY + "' run " + flags + " >/dev/null 2>&1";
    const int status = std::system(cmd.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << flags;
  }
}

}  // namespace
