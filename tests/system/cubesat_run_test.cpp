// scenarios/cubesat_3u.yaml through the real `qvsim run` (issue 15), judged from the recording
// (libs/report's figures of run.mcap), not from the launcher's monitor:
//   - on Fast DDS (and, as a repetition, "repeats" label, on a mixed deployment), cut to kDurationS
//     of lockstep: the loop closed (every truth tick the scenario publishes, a command every control
//     period, every estimate matched to the truth of its tick), converged (pointing and estimate
//     errors below the bounds below), and the same truth_sha256 as the in-process run
//     (`--dds inproc`, the services as threads) of the same duration;
//   - with an absurd external torque, the dynamics' hostile-number checks: the first step's
//     result is refused (services/dynamics/dynamics_service.hpp), the run stops with
//     Event{state_refused} and the reason in dynamics.json and summary.json, the launcher says the
//     run is incomplete and why, exits non-zero, and the recording holds no unusable state.
// Network rule: every participant binds to loopback (the default); domains 153–157 are this file's.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "../support/run_json.hpp"
#include "../support/shell.hpp"
#include "messages/event_codes.hpp"
#include "messages/validation.hpp"
#include "report/data.hpp"
#include "report/figures.hpp"

namespace {

namespace fs = std::filesystem;
namespace core = qvsim::core;

constexpr double kRadToDeg = 57.29577951308232;
constexpr int kRunTimeoutS = 120;
// 120 s of the 300 s scenario: detumble (pointing from 20.3 s), the slew and its settling.
constexpr double kDurationS = 120.0;
// The in-process run's pointing error (the same trajectory: the digests must agree) falls from 65°
// at 0 s as an exponential of time constant ~25 s: 10.9° at 60 s, 3.28° at 90 s, 1.01° at 120 s,
// then holds at 0.13–0.25° from 160 s (0.13° at 300 s). At 120 s the requirement's 2° (the demo's
// system test) is a 2× margin: a loop ~17 s slower, or one that had not converged, fails it. The
// estimate error is ≤ 0.2° from 30 s on (0.13° at 120 s); 0.5° leaves room for the filter's
// tuning, not for a filter that lost the attitude.
constexpr double kPointingBoundDeg = 2.0;
constexpr double kEstimateBoundDeg = 0.5;

struct RunResult final {
  int exit_code = -1;
  core::Json summary;  ///< null when the run wrote none
  fs::path dir;
};

/// The shipped scenario cut to `duration_s`, with `spacecraft_extra` (YAML lines) added to its
/// spacecraft section.
fs::path cubesat_scenario(const fs::path& dir, double duration_s, const std::string& spacecraft_extra = "") {
  std::string text = qvsim::testing::read_text(fs::path(QVSIM_SOURCE_DIR) / "scenarios/cubesat_3u.yaml");
  const std::string duration = "duration_s: 300\n";
  const std::size_t at = text.find(duration);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, duration.size(), "duration_s: " + std::to_string(duration_s) + "\n");
  const std::size_t spacecraft = text.find("spacecraft:\n");
  EXPECT_NE(spacecraft, std::string::npos);
  text.insert(spacecraft + std::string("spacecraft:\n").size(), spacecraft_extra);
  const fs::path path = dir / "cubesat.yaml";
  std::ofstream(path) << text;
  return path;
}

RunResult run_qvsim(const std::string& label, const std::string& dds, int domain,
                    const std::string& spacecraft_extra = "") {
  RunResult r;
  r.dir = fs::temp_directory_path() / ("qvsim_cubesat_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  const fs::path scenario = cubesat_scenario(r.dir, kDurationS, spacecraft_extra);
  const std::string cmd = "timeout -k 5 " + std::to_string(kRunTimeoutS + 20) + " '" + QVSIM_BINARY + "' run '" +
                          scenario.string() + "' --dds " + dds + " --domain " + std::to_string(domain) + " --out '" +
                          (r.dir / "run").string() + "' --timeout " + std::to_string(kRunTimeoutS) + " >'" +
                          (r.dir / "log.txt").string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (fs::exists(r.dir / "run" / "summary.json")) {
    r.summary = core::read_json_file(r.dir / "run" / "summary.json");
  }
  return r;
}

qvsim::report::Recording recording_of(const RunResult& r) {
  return qvsim::report::load_recording(r.dir / "run" / "run.mcap", qvsim::mcap::ReadMode::strict);
}

const qvsim::physics::Quat kTarget(0.8426149773176358, 0.2, -0.3, 0.4);  // w, x, y, z: target_q_RN

/// Closed and converged, from run.mcap.
void expect_the_recording_shows_a_converged_loop(const RunResult& r) {
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  ASSERT_TRUE(r.summary.is_object());
  EXPECT_TRUE(r.summary.at("complete").get<bool>());
  const qvsim::report::Recording recording = recording_of(r);
  const qvsim::report::Series series = qvsim::report::build_series(recording, kTarget);
  const qvsim::report::Figures f = qvsim::report::compute_figures(recording, series);
  const long ticks = std::lround(kDurationS / 0.01);  // tick_s 0.01, state every 10 ticks
  EXPECT_EQ(f.last_tick, static_cast<std::uint64_t>(ticks));
  EXPECT_EQ(f.ticks, static_cast<std::size_t>(ticks / 10 + 1)) << "every published truth tick once";
  EXPECT_EQ(series.commands.size(), static_cast<std::size_t>(std::lround(kDurationS / 0.1)))
      << "a command every control period (0.1 s)";
  ASSERT_TRUE(f.attitude.has_value());
  EXPECT_EQ(f.attitude->matched, static_cast<std::size_t>(std::lround(kDurationS / 0.1)) + 1)
      << "every estimate (0.1 s) matched to the truth of its tick";
  ASSERT_TRUE(f.final_pointing_rad.has_value());
  const double pointing_deg = *f.final_pointing_rad * kRadToDeg;
  const double estimate_deg = f.attitude->final_rad * kRadToDeg;
  EXPECT_LT(pointing_deg, kPointingBoundDeg);
  EXPECT_LT(estimate_deg, kEstimateBoundDeg);
  EXPECT_EQ(r.summary.at("recording").at("lost").get<long>(), 0);
  std::printf("[measured] cubesat %s, %.0f s: pointing %.4f deg, estimate error %.4f deg, truth %s\n",
              r.dir.filename().c_str(), kDurationS, pointing_deg, estimate_deg,
              r.summary.at("truth_sha256").get<std::string>().c_str());
}

std::string sha(const RunResult& r) {
  return r.summary.is_object() ? r.summary.at("truth_sha256").get<std::string>() : "";
}

void remove_if_passed(std::initializer_list<const RunResult*> runs) {
  if (!::testing::Test::HasFailure()) {
    for (const RunResult* r : runs) {
      fs::remove_all(r->dir);
    }
  }
}

/// The deployment's run against the in-process run of the same scenario (its own domain + 1).
void check_deployment(const std::string& label, const std::string& dds, int domain) {
  const RunResult inproc = run_qvsim(label + "_inproc", "inproc", domain + 1);
  ASSERT_EQ(inproc.exit_code, 0) << qvsim::testing::see(inproc.dir / "log.txt");
  const RunResult run = run_qvsim(label, dds, domain);
  expect_the_recording_shows_a_converged_loop(run);
  EXPECT_EQ(sha(run), sha(inproc)) << dds << " and in-process runs differ";
  remove_if_passed({&inproc, &run});
}

TEST(CubeSatRun, FastddsProcessesConvergeWithTheInprocTruth) { check_deployment("fastdds", "fastdds", 153); }

// A repetition (label "repeats", tests/CMakeLists.txt): the default stage runs it, the sanitizer
// stage has the Fast DDS run above, which takes the same code paths.
TEST(CubeSatRunRepeats, MixedVendorsConvergeWithTheInprocTruth) {
  check_deployment("mixed", "dynamics=cyclone,sensors=fastdds,estimator=cyclone,controller=fastdds", 155);
}

TEST(CubeSatRun, AnAbsurdTorqueStopsTheDynamicsBeforeAnUnusableStateIsPublished) {
  // 750 N m on I_x = 0.042 kg m²: the first step stays within the VI's own 90° limit but leaves
  // the body at ~180 rad/s, h·|ω| = 1.79 rad > π/2 (physics/result_guard.hpp).
  const RunResult r = run_qvsim("absurd_torque", "fastdds", 157, "  torque_disturbance_N_m: [750, 0, 0]\n");
  EXPECT_EQ(r.exit_code, 1) << qvsim::testing::see(r.dir / "log.txt");
  ASSERT_TRUE(r.summary.is_object()) << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_FALSE(r.summary.at("complete").get<bool>());
  ASSERT_TRUE(r.summary.contains("incomplete")) << "summary.json has no \"incomplete\"";
  const core::Json& why = r.summary.at("incomplete");
  EXPECT_EQ(why.at("service").get<std::string>(), "dynamics");
  const std::string reason = why.at("reason").get<std::string>();
  EXPECT_NE(reason.find("tick 0: the state of tick 1 is refused: vi: a step of h*|omega| = 1.79 rad"), std::string::npos)
      << reason;
  EXPECT_EQ(r.summary.at("services").at("dynamics").at("exit_code").get<int>(), 1);
  const core::Json dynamics = core::read_json_file(r.dir / "run" / "dynamics.json");
  EXPECT_FALSE(dynamics.at("ok").get<bool>());
  EXPECT_EQ(dynamics.at("failure").get<std::string>(), reason);
  EXPECT_EQ(dynamics.at("last_tick").get<long>(), 0);
  // The launcher's last line says why, as summary.json does.
  EXPECT_NE(qvsim::testing::read_text(r.dir / "log.txt").find("NOT complete (dynamics: " + reason + ")"),
            std::string::npos)
      << qvsim::testing::see(r.dir / "log.txt");

  const qvsim::report::Recording recording = recording_of(r);
  ASSERT_FALSE(recording.truth.empty()) << "tick 0 is published before the refused step";
  const qvsim::messages::ValidationLimits limits;
  for (const auto& x : recording.truth) {
    const qvsim::messages::TruthState& s = x.sample;
    EXPECT_TRUE(s.q_BN.coeffs().allFinite() && s.omega_BN_B.allFinite() && s.H_N.allFinite() &&
                std::isfinite(s.energy_J));
    EXPECT_LE(s.omega_BN_B.norm(), limits.max_rate_rad_s);
    EXPECT_EQ(s.header.tick, 0u);
  }
  EXPECT_EQ(recording.rejected_count, 0u);
  bool refused_event = false;
  for (const auto& e : recording.events) {
    refused_event = refused_event || (e.sample.code == qvsim::messages::code_value(qvsim::messages::EventCode::state_refused) &&
                                      e.sample.kind == qvsim::messages::EventKind::error &&
                                      e.sample.text.find("h*|omega| = 1.79 rad") != std::string::npos);
  }
  EXPECT_TRUE(refused_event) << "no state_refused event in run.mcap";
  remove_if_passed({&r});
}

}  // namespace
