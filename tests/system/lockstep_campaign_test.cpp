// A lockstep fault campaign is reproducible bit for bit (issue 13): scenarios/faults_lockstep.yaml
// cut to 60 sim s with one kill each of the estimator, the controller, the dynamics and the
// sensors and a pause of the sensors, run through the real `qvsim run`: once (both CI stages), and
// as a repetition matrix twice on Fast DDS, once on Cyclone DDS and once on a mixed deployment.
// Every run must complete with every fault injected at its tick and recovered, and the matrix
// must end with one truth_sha256: kills and pauses take effect while the loop holds
// at a tick (core::lockstep_fault_tick) and a restarted service joins there, so neither timing nor
// the vendor's history depth can move the trajectory. The accuracy is judged from the recording
// (libs/report's figures of run.mcap), which must agree with what the launcher's monitor said.
// So is every fault's recovery: run.mcap must show each target's streams back, each silence at
// least the service's downtime, no sim time lost meanwhile (lockstep), and the loop flowing again
// when the monitor said so (report/fault_recovery.hpp, tests/support/fault_recovery_checks.hpp).
// The recording must hold every truth tick once: the dynamics flushes its truth to every reader at
// a fault hold (before that, 1 of 4 runs with a dynamics kill lost 7 truth ticks of the recording,
// unnoticed). (The full 280 s, 11-fault campaign is the shipped scenario; docs/services.md has its
// figures.) Network rule: every participant on loopback; domains 132-134, 142 and 146.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/fault_recovery_checks.hpp"
#include "../support/shell.hpp"
#include "core/json_file.hpp"
#include "report/data.hpp"
#include "report/fault_recovery.hpp"
#include "report/figures.hpp"

namespace {

namespace fs = std::filesystem;

constexpr int kRunTimeoutS = 150;
constexpr double kRadToDeg = 57.29577951308232;

/// The shipped campaign's spacecraft and settings, 60 sim s and five faults.
fs::path bounded_campaign(const fs::path& dir) {
  std::string text = qvsim::testing::read_text(fs::path(QVSIM_SOURCE_DIR) / "scenarios/faults_lockstep.yaml");
  const std::size_t faults = text.find("\nfaults:");
  EXPECT_NE(faults, std::string::npos);
  text = text.substr(0, faults + 1) +
         "faults:\n"
         "  estimator_crash:  {type: kill, target: estimator, at_s: 10, restart_after_s: 1}\n"
         "  controller_crash: {type: kill, target: controller, at_s: 20, restart_after_s: 1}\n"
         "  dynamics_crash:   {type: kill, target: dynamics, at_s: 30, restart_after_s: 1}\n"
         "  sensors_crash:    {type: kill, target: sensors, at_s: 40, restart_after_s: 1}\n"
         "  sensors_stall:    {type: pause, target: sensors, at_s: 50, duration_s: 1}\n";
  const std::size_t duration = text.find("duration_s: 280");
  EXPECT_NE(duration, std::string::npos);
  text.replace(duration, std::string("duration_s: 280").size(), "duration_s: 60");
  const fs::path path = dir / "campaign.yaml";
  std::ofstream(path) << text;
  return path;
}

struct CampaignRun final {
  int exit_code = -1;
  qvsim::core::Json summary;  // null when the run wrote none
  fs::path dir;
};

CampaignRun run_campaign(const std::string& label, const std::string& dds, int domain) {
  CampaignRun r;
  r.dir = fs::temp_directory_path() / ("qvsim_campaign_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  const fs::path scenario = bounded_campaign(r.dir);
  const fs::path out = r.dir / "run";
  const std::string cmd = "timeout -k 5 " + std::to_string(kRunTimeoutS + 20) + " '" + QVSIM_BINARY + "' run '" +
                          scenario.string() + "' --dds " + dds + " --domain " + std::to_string(domain) + " --out '" +
                          out.string() + "' --timeout " + std::to_string(kRunTimeoutS) + " >'" +
                          (r.dir / "log.txt").string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.summary = qvsim::core::read_json_file_if_present(out / "summary.json").value_or(qvsim::core::Json());
  return r;
}

void expect_every_fault_recovered(const CampaignRun& r) {
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  ASSERT_TRUE(r.summary.is_object());
  EXPECT_TRUE(r.summary.at("complete").get<bool>());
  const qvsim::core::Json& faults = r.summary.at("faults");
  ASSERT_EQ(faults.size(), 5u);
  for (const auto& [name, f] : faults.items()) {
    EXPECT_TRUE(f.at("injected").get<bool>()) << name;
    EXPECT_DOUBLE_EQ(f.at("time_s").get<double>(), f.at("at_s").get<double>()) << name << ": not at its tick";
    EXPECT_FALSE(f.at("recovery_s").is_null()) << name << " did not recover";
    EXPECT_FALSE(f.at("service_lost").get<bool>()) << name;
  }
  for (const char* service : {"dynamics", "sensors", "estimator", "controller"}) {
    EXPECT_EQ(r.summary.at("services").at(service).at("exit_code").get<int>(), 0) << service;
  }
}

/// The final attitude and pointing errors and every fault's recovery computed from run.mcap,
/// against the monitor's.
void expect_the_recording_agrees(const CampaignRun& r) {
  const qvsim::report::Recording recording =
      qvsim::report::load_recording(r.dir / "run" / "run.mcap", qvsim::mcap::ReadMode::strict);
  const qvsim::physics::Quat target(0.8426149773176358, 0.2, -0.3, 0.4);  // w, x, y, z: the scenario's target_q_RN
  const qvsim::report::Figures f =
      qvsim::report::compute_figures(recording, qvsim::report::build_series(recording, target));
  ASSERT_TRUE(f.attitude.has_value());
  ASSERT_TRUE(f.final_pointing_rad.has_value());
  EXPECT_EQ(f.last_tick, 6000u);
  EXPECT_EQ(f.ticks, 6001u) << "every truth tick once";  // the campaign publishes every tick of 0.01 s
  const double attitude_deg = f.attitude->final_rad * kRadToDeg;
  const double pointing_deg = *f.final_pointing_rad * kRadToDeg;
  EXPECT_LT(attitude_deg, 1.0);
  EXPECT_NEAR(attitude_deg, r.summary.at("attitude_error_deg_final").get<double>(), 1e-6);
  EXPECT_NEAR(pointing_deg, r.summary.at("pointing_error_deg_final").get<double>(), 1e-6);
  EXPECT_EQ(r.summary.at("recording").at("lost").get<long>(), 0);
  const std::vector<qvsim::report::FaultRecovery> recoveries = qvsim::report::fault_recoveries(recording);
  EXPECT_EQ(recoveries.size(), 5u);
  for (const char* name : {"estimator_crash", "controller_crash", "dynamics_crash", "sensors_crash", "sensors_stall"}) {
    // Each kill restarts after 1 s, the pause lasts 1 s: every stream of the target silent that long.
    qvsim::testing::check_fault_recovery(recoveries, r.summary, name, 1.0, true);
  }
}

void remove_if_passed(std::initializer_list<const CampaignRun*> runs) {
  if (!::testing::Test::HasFailure()) {
    for (const CampaignRun* r : runs) {
      fs::remove_all(r->dir);
    }
  }
}

// One run of the campaign: every fault at its tick and recovered, the recording whole and in
// agreement with the monitor. Both CI stages run it (under ASan + UBSan it is the instrumented
// pass over every service's kill, rejoin and checkpoint paths).
TEST(LockstepCampaign, KillsAndAPauseRecoverAndTheRecordingAgreesWithTheMonitor) {
  const CampaignRun run = run_campaign("once", "fastdds", 132);
  expect_every_fault_recovered(run);
  expect_the_recording_agrees(run);
  EXPECT_EQ(run.summary.at("truth_sha256").get<std::string>().size(), 64u);
  remove_if_passed({&run});
}

// The same campaign twice on Fast DDS, once on Cyclone and once mixed: one truth_sha256. A
// repetition matrix (label "repeats", tests/CMakeLists.txt): the default stage runs it; the
// sanitizer stage has the single run above, which takes every one of its code paths.
TEST(LockstepCampaignRepeats, TheTruthIsTheSameOnEveryRunAndVendor) {
  const CampaignRun first = run_campaign("fastdds_1", "fastdds", 133);
  expect_every_fault_recovered(first);
  expect_the_recording_agrees(first);
  const CampaignRun second = run_campaign("fastdds_2", "fastdds", 134);
  expect_every_fault_recovered(second);
  expect_the_recording_agrees(second);
  const CampaignRun cyclone = run_campaign("cyclone", "cyclone", 142);
  expect_every_fault_recovered(cyclone);
  expect_the_recording_agrees(cyclone);
  const CampaignRun mixed =
      run_campaign("mixed", "dynamics=fastdds,sensors=cyclone,estimator=cyclone,controller=fastdds", 146);
  expect_every_fault_recovered(mixed);
  expect_the_recording_agrees(mixed);
  const std::string sha = first.summary.at("truth_sha256").get<std::string>();
  EXPECT_EQ(sha.size(), 64u);
  EXPECT_EQ(second.summary.at("truth_sha256").get<std::string>(), sha) << "the same campaign twice";
  EXPECT_EQ(cyclone.summary.at("truth_sha256").get<std::string>(), sha) << "Cyclone and Fast DDS";
  EXPECT_EQ(mixed.summary.at("truth_sha256").get<std::string>(), sha) << "a mixed deployment and Fast DDS";
  remove_if_passed({&first, &second, &cyclone, &mixed});
}

}  // namespace
