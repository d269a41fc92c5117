// `qvsim run --secure DIR` end to end (docs/dds.md, "Security"), with one keystore made per test
// binary by the real CLI (`qvsim keystore init`):
//   - a secure lockstep demo run converges on Fast DDS and on Cyclone DDS while an intruder (an
//     open participant in this test process, same domain) publishes commands and listens to the
//     truth; the run's truth_sha256 equals that of an open in-process run with the same seed
//     (lockstep runs are deterministic, so equality shows that not one command got in), and the
//     intruder heard nothing;
//   - the same intruder against an OPEN run does get in (the sha differs or the run breaks): the
//     control that shows the intruder is able to disturb a run at all;
//   - a mixed-vendor secure run is refused before anything starts, with the reason;
//   - `qvsim replay --secure DIR --identity NAME` reaches a secure reader and no open one, and
//     cannot publish outside the identity's grant;
//   - a capture of a secure run (deploy/capture/capture.sh, its own network namespace) holds
//     SRTPS/SEC_* submessages and no clear user DATA and no qvsim topic name in discovery, where
//     an open run's capture has both;
//   - secure lockstep starts in a row all complete (5 per vendor here, 30 in SlowSecureStartUp):
//     no run of this file is retried.
// Domains 104-109, 115, 136-137 and 144-145 (the slow sequences: ctest may run them beside the
// bounded ones); every participant on loopback (the services' default) or in the capture's
// namespace.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <optional>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "../support/shell.hpp"
#include "core/json_file.hpp"
#include "bus/bus.hpp"
#include "mcap/mcap_reader.hpp"

namespace {

namespace fs = std::filesystem;
using qvsim::core::Json;
using namespace std::chrono_literals;
using qvsim::bus::BackendKind;

/// Sim seconds of each run: long enough for the estimate to converge below 1° (the demo's
/// estimator does within a few seconds) and short enough for a default-suite test.
constexpr double kDurationS = 20.0;
constexpr int kRunTimeoutS = 60;

std::string shell_quote(const std::string& s) { return "'" + s + "'"; }

using qvsim::testing::read_text;

fs::path test_dir(const std::string& label) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_security_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// The keystore of this binary, made with `qvsim keystore init`, removed at exit.
class Keystore final {
 public:
  static const fs::path& dir() {
    static Keystore keystore;
    return keystore.dir_;
  }
  ~Keystore() {
    std::error_code ec;
    fs::remove_all(dir_.parent_path(), ec);
  }

 private:
  Keystore() : dir_(test_dir("keys") / "keys") {
    const int code = qvsim::testing::sh(shell_quote(QVSIM_BINARY) + " keystore init " + shell_quote(dir_.string()) + " >" +
                               shell_quote((dir_.parent_path() / "init.log").string()) + " 2>&1");
    EXPECT_EQ(code, 0) << read_text(dir_.parent_path() / "init.log");
  }
  fs::path dir_;
};

struct RunResult final {
  int exit_code = -1;
  Json summary;  // null when the run wrote none
  fs::path dir;
  double wall_s = 0;
};

/// `qvsim run SCENARIO --duration duration_s` with `flags`; `prefix` runs it under another command
/// (the capture script).
RunResult run_qvsim(const std::string& label, const std::string& flags, const std::string& prefix = "",
                    const fs::path& scenario = fs::path(QVSIM_SOURCE_DIR) / "scenarios/demo.yaml",
                    double duration_s = kDurationS) {
  RunResult r;
  r.dir = test_dir(label);
  const std::string cmd = prefix + "timeout -k 5 " + std::to_string(kRunTimeoutS + 20) + " " +
                          shell_quote(QVSIM_BINARY) + " run " + shell_quote(scenario.string()) +
                          " --duration " + std::to_string(duration_s) + " " + flags + " --no-record --out " +
                          shell_quote(r.dir.string()) + " --timeout " + std::to_string(kRunTimeoutS) + " >" +
                          shell_quote((r.dir / "log.txt").string()) + " 2>&1";
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.summary = qvsim::core::read_json_file_if_present(r.dir / "summary.json").value_or(Json());
  return r;
}

std::string sha(const RunResult& r) {
  const bool has = r.summary.is_object() && r.summary.contains("truth_sha256");
  return has ? r.summary.at("truth_sha256").get<std::string>() : "";
}

void expect_converged(const RunResult& r) {
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  ASSERT_TRUE(r.summary.is_object());
  EXPECT_TRUE(r.summary.at("complete").get<bool>());
  EXPECT_EQ(r.summary.at("ticks").get<long>(), std::lround(kDurationS / 0.01) + 1);
  EXPECT_LT(r.summary.at("attitude_error_deg_final").get<double>(), 1.0);
  EXPECT_LT(r.summary.at("attitude_converged_s").get<double>(), kDurationS);
  EXPECT_EQ(sha(r).size(), 64u);
}

/// An open participant on the run's domain, from this process: publishes a full-torque command
/// every 2 ms, aimed at a tick the run will reach once it hears the run's truth (before that at
/// every tick number in turn), and counts the truth samples it hears.
class Intruder final {
 public:
  /// command_readers > 0: its truth reader, which the control run's dynamics waits for before
  /// tick 0, is made only once that many readers have taken its command writer (at most 15 s).
  /// Matching is one-sided: the dynamics' command reader took a Fast DDS writer made before the
  /// run up to 1-2 s after it appeared, and a lockstep run of 20 sim s is over in well under a
  /// second, so without this the control run was undisturbed in 4 of 10 tries.
  Intruder(BackendKind backend, std::uint32_t domain, std::uint32_t command_readers = 0) {
    qvsim::bus::BusConfig config;
    config.backend = backend;
    config.domain_id = domain;
    config.service = "controller";  // pretends to be the controller
    config.qos_set = qvsim::bus::QosSet::lockstep;
    thread_ = std::jthread([this, config, command_readers](std::stop_token stop) {
      const qvsim::bus::Bus bus(config);
      auto out = bus.writer<qvsim::messages::ActuatorCommand>();
      std::optional<qvsim::bus::Reader<qvsim::messages::TruthState>> truth_in;
      const auto listen = [&] {
        truth_in.emplace(bus.reader<qvsim::messages::TruthState>({.on_sample = [this](const qvsim::messages::TruthState& t) {
          ++truth_heard_;
          last_truth_tick_ = t.header.tick;
        }}));
      };
      const auto give_up = std::chrono::steady_clock::now() + 15s;
      std::uint64_t blind_tick = 0;
      while (!stop.stop_requested()) {
        if (!truth_in && (out.stats().matched_readers >= command_readers || std::chrono::steady_clock::now() > give_up)) {
          listen();
        }
        // Hearing the run, it aims at a tick the run has not reached yet (kLead ahead of the
        // truth it heard: the loop moves a few ticks per write), so its command is due while the
        // run lasts and arrives before the controller's, which needs that tick's truth first
        // (the dynamics applies the newest command due). Hearing nothing, it tries every tick.
        const bool hearing = truth_heard_ > 0;
        const std::uint64_t tick = hearing ? last_truth_tick_.load() + kLead : blind_tick;
        qvsim::messages::ActuatorCommand c;
        c.header.tick = tick;
        c.header.sim_time_s = static_cast<double>(tick) * 0.01;
        c.apply_tick = tick;
        c.torque_B = Eigen::Vector3d(0.5, -0.5, 0.5);
        c.wheel_torques = Eigen::Vector3d(0.05, -0.05, 0.05);
        if (out.write(c)) {
          ++written_;
        }
        matched_readers_ = std::max(matched_readers_.load(), out.stats().matched_readers);
        blind_tick = (blind_tick + 10) % 20000;
        std::this_thread::sleep_for(2ms);
      }
    });
  }
  std::uint64_t written() const { return written_; }
  /// Until the intruder has published a few commands (its participant is up), at most 10 s.
  void wait_until_publishing() const {
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    while (written_ < 20 && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(10ms);
    }
  }
  std::uint64_t truth_heard() const { return truth_heard_; }
  /// The most readers its command writer was ever matched with: > 0 once a run's dynamics took it in.
  std::uint32_t matched_readers() const { return matched_readers_; }
  void stop() { thread_ = std::jthread(); }

 private:
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint32_t> matched_readers_{0};
  static constexpr std::uint64_t kLead = 50;  // ticks (0.5 sim s)
  std::atomic<std::uint64_t> truth_heard_{0};
  std::atomic<std::uint64_t> last_truth_tick_{0};
  std::jthread thread_;
};

/// The open in-process run of the same scenario and duration: the reference truth.
const std::string& reference_sha() {
  static const std::string value = [] {
    const RunResult r = run_qvsim("inproc", "--dds inproc");
    EXPECT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
    return sha(r);
  }();
  return value;
}

void check_secure_run(BackendKind backend, std::uint32_t domain) {
  const std::string vendor(qvsim::bus::backend_name(backend));
  Intruder intruder(backend, domain);
  intruder.wait_until_publishing();
  const std::string flags =
      "--dds " + vendor + " --domain " + std::to_string(domain) + " --secure " + shell_quote(Keystore::dir().string());
  const RunResult r = run_qvsim("secure_" + vendor, flags);
  intruder.stop();
  expect_converged(r);
  EXPECT_GE(intruder.written(), 20u) << "the intruder did not publish";
  EXPECT_EQ(intruder.truth_heard(), 0u) << "the intruder heard the secure run's truth";
  EXPECT_EQ(sha(r), reference_sha()) << "the secure run's truth differs from the open in-process run";
  std::printf("[measured] secure %s run of %.0f sim s: %.1f s wall (qvsim run, incl. start-up)\n", vendor.c_str(),
              kDurationS, r.wall_s);
}

TEST(SecureRun, FastddsConvergesAndAnIntruderChangesNothing) { check_secure_run(BackendKind::fastdds, 104); }

TEST(SecureRun, CycloneConvergesAndAnIntruderChangesNothing) { check_secure_run(BackendKind::cyclone, 105); }

/// The demo scenario whose dynamics also waits, before tick 0, for one truth reader outside the run
/// (dynamics.monitor_state_readers counts readers beyond qvsim run's own): the intruder's. Paced at
/// 4× real time (20 sim s in 5 s): the dynamics' command reader takes the intruder's writer on its
/// own schedule (Fast DDS: up to 1-2 s after the run starts, "Late matching"), and a run as fast
/// as possible is over in under a second.
fs::path demo_waiting_for_one_more_reader(const std::string& label) {
  std::string text = read_text(fs::path(QVSIM_SOURCE_DIR) / "scenarios/demo.yaml");
  const std::string anchor = "  lockstep_timeout_s: 10\n";
  const std::size_t at = text.find(anchor);
  EXPECT_NE(at, std::string::npos) << "scenarios/demo.yaml has no '" << anchor << "'";
  text.insert(at + anchor.size(), "  monitor_state_readers: 1\n");
  const std::string pace = "  real_time_factor: 0 ";
  const std::size_t rtf = text.find(pace);
  EXPECT_NE(rtf, std::string::npos) << "scenarios/demo.yaml has no '" << pace << "'";
  text.replace(rtf, pace.size(), "  real_time_factor: 4 ");
  const fs::path path = test_dir(label) / "demo_with_a_probe.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(SecureRun, TheIntruderDoesDisturbAnOpenRun) {
  // The control: the same intruder against an OPEN run gets in. The run's dynamics waits for the
  // intruder's truth reader before tick 0 (at most lockstep_timeout_s: then the run fails at
  // start-up, and so does this test); the intruder makes that reader only once its command writer
  // has matched the dynamics' command reader; the run is paced so that the reader's own side of
  // that match (Fast DDS: up to 1-2 s late, docs/performance.md "Late matching") comes while it
  // runs (demo_waiting_for_one_more_reader). The test then checks from the run's own files that
  // the intruder's commands reached the dynamics before it judges the disturbance.
  Intruder intruder(BackendKind::fastdds, 106, 1);  // the dynamics' command reader (no recorder)
  intruder.wait_until_publishing();
  const RunResult r = run_qvsim("open_intruded", "--dds fastdds --domain 106", "",
                                demo_waiting_for_one_more_reader("open_intruded_scenario"));
  intruder.stop();
  ASSERT_TRUE(r.summary.is_object()) << qvsim::testing::see(r.dir / "log.txt");
  ASSERT_GT(r.summary.at("sim_time_s").get<double>(), 0.0)
      << "the run did not start: " << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_GT(intruder.truth_heard(), 0u) << "the intruder heard nothing of an open run";
  ASSERT_GE(intruder.matched_readers(), 1u) << "the run's dynamics never matched the intruder's command writer";
  // From what the run recorded: the dynamics took more commands than the controller published.
  const Json dynamics = qvsim::core::read_json_file(r.dir / "dynamics.json");
  const Json controller = qvsim::core::read_json_file(r.dir / "controller.json");
  EXPECT_GT(dynamics.at("commands_accepted").get<std::uint64_t>(),
            controller.at("commands_published").get<std::uint64_t>())
      << "no command of the intruder reached the dynamics";
  EXPECT_NE(sha(r), reference_sha()) << "an open run was not disturbed by the intruder";
  std::printf("[measured] open intruded run: exit %d, %.2f sim s, %llu truth samples heard by the intruder\n",
              r.exit_code, r.summary.at("sim_time_s").get<double>(),
              static_cast<unsigned long long>(intruder.truth_heard()));
}

/// `starts` secure lockstep starts in a row (a 2 sim s demo each, four service processes, the
/// launcher's monitor): every one must complete. Judged from each run's summary.json: complete, and
/// every tick stepped. A start that fails is not retried; the failures are counted and listed.
void check_secure_starts(BackendKind backend, std::uint32_t domain, int starts) {
  constexpr double kStartDurationS = 2.0;
  const std::string vendor(qvsim::bus::backend_name(backend));
  const std::string flags =
      "--dds " + vendor + " --domain " + std::to_string(domain) + " --secure " + shell_quote(Keystore::dir().string());
  int failed = 0;
  std::string failures;
  double wall_s = 0;
  for (int i = 0; i < starts; ++i) {
    const RunResult r = run_qvsim("start_" + vendor + "_" + std::to_string(i), flags, "",
                                  fs::path(QVSIM_SOURCE_DIR) / "scenarios/demo.yaml", kStartDurationS);
    wall_s += r.wall_s;
    const bool ok = r.exit_code == 0 && r.summary.is_object() && r.summary.at("complete").get<bool>() &&
                    r.summary.at("ticks").get<long>() == std::lround(kStartDurationS / 0.01) + 1;
    if (ok) {
      fs::remove_all(r.dir);
    } else {
      ++failed;
      failures += "\nstart " + std::to_string(i + 1) + ": exit " + std::to_string(r.exit_code) + ", " +
                  qvsim::testing::see(r.dir / "log.txt");
    }
  }
  EXPECT_EQ(failed, 0) << failed << " of " << starts << " secure " << vendor << " starts failed" << failures;
  std::printf("[measured] %d secure lockstep starts on %s in a row: %d failed, %.1f s wall each on average\n", starts,
              vendor.c_str(), failed, wall_s / starts);
}

// The CI-bounded form of SlowSecureStartUp: 5 starts per vendor.
TEST(SecureStartUp, FiveFastddsStartsInARowAllComplete) { check_secure_starts(BackendKind::fastdds, 136, 5); }
TEST(SecureStartUp, FiveCycloneStartsInARowAllComplete) { check_secure_starts(BackendKind::cyclone, 137, 5); }
TEST(SlowSecureStartUp, ThirtyFastddsStartsInARowAllComplete) { check_secure_starts(BackendKind::fastdds, 144, 30); }
TEST(SlowSecureStartUp, ThirtyCycloneStartsInARowAllComplete) { check_secure_starts(BackendKind::cyclone, 145, 30); }

TEST(SecureRun, MixedVendorsAreRefusedBeforeAnythingStarts) {
  const RunResult r =
      run_qvsim("mixed", "--dds dynamics=cyclone --domain 107 --secure " + shell_quote(Keystore::dir().string()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(read_text(r.dir / "log.txt")
                .find("Fast DDS 2.9.1 and Cyclone 0.10.2 cannot complete the security handshake with each other "
                      "(docs/dds.md)"),
            std::string::npos)
      << read_text(r.dir / "log.txt");
  EXPECT_FALSE(fs::exists(r.dir / "summary.json"));
  const RunResult recorder =
      run_qvsim("mixed_recorder", "--dds recorder=cyclone --domain 107 --secure " + shell_quote(Keystore::dir().string()));
  EXPECT_EQ(recorder.exit_code, 2);
}

/// `qvsim replay FILE flags` into `log`; its exit code.
int replay(const fs::path& file, const std::string& flags, const fs::path& log) {
  return qvsim::testing::sh("timeout 60 " + shell_quote(QVSIM_BINARY) + " replay " + shell_quote(file.string()) + " " +
                            flags + " >" + shell_quote(log.string()) + " 2>&1");
}

TEST(SecureRun, ReplayPublishesAsItsIdentityOnlyWhatTheGrantAllowsAndOnlyToAuthenticatedReaders) {
  // A recording of an open in-process run: its vector measurements are what a secure estimator
  // must receive from `qvsim replay --secure DIR --identity sensors`.
  const fs::path dir = test_dir("replay");
  const fs::path recorded = dir / "source";
  ASSERT_EQ(qvsim::testing::sh(shell_quote(QVSIM_BINARY) + " run " +
                               shell_quote(std::string(QVSIM_SOURCE_DIR) + "/scenarios/demo.yaml") +
                               " --duration 5 --dds inproc --out " + shell_quote(recorded.string()) + " >" +
                               shell_quote((dir / "run.txt").string()) + " 2>&1"),
            0)
      << read_text(dir / "run.txt");
  const fs::path file = recorded / "run.mcap";
  const qvsim::mcap::FileContents contents = qvsim::mcap::read_file(file);
  std::size_t vectors = 0;
  for (const qvsim::mcap::Message& m : contents.messages) {
    vectors += contents.channels.at(m.channel_id).topic == "qvsim/measurement/vector" ? 1 : 0;
  }
  ASSERT_GT(vectors, 5u);

  // The same domain: a secure reader with the estimator's identity, and an open one.
  constexpr std::uint32_t kDomain = 115;
  qvsim::bus::BusConfig secure;
  secure.backend = BackendKind::fastdds;
  secure.domain_id = kDomain;
  secure.service = "estimator";
  secure.qos_set = qvsim::bus::QosSet::lockstep;  // the recording's set, which the replay uses
  secure.security = qvsim::bus::SecurityConfig{Keystore::dir().string(), "estimator"};
  qvsim::bus::BusConfig open = secure;
  open.service = "intruder";
  open.security.reset();
  std::atomic<std::size_t> heard_secure{0};
  std::atomic<std::size_t> heard_open{0};
  const qvsim::bus::Bus secure_bus(secure);
  const qvsim::bus::Bus open_bus(open);
  auto secure_in = secure_bus.reader<qvsim::messages::VectorMeasurement>(
      {[&](const qvsim::messages::VectorMeasurement&) { ++heard_secure; }, {}});
  auto open_in = open_bus.reader<qvsim::messages::VectorMeasurement>(
      {[&](const qvsim::messages::VectorMeasurement&) { ++heard_open; }, {}});

  const std::string keys = " --secure " + shell_quote(Keystore::dir().string());
  const std::string common = " --rate 0 --dds fastdds --domain " + std::to_string(kDomain);
  ASSERT_EQ(replay(file, "--topics measurements --wait-readers 1" + common + keys + " --identity sensors",
                   dir / "replay.txt"),
            0)
      << read_text(dir / "replay.txt");
  const auto give_up = std::chrono::steady_clock::now() + 5s;  // reliable: the last ones in flight
  while (heard_secure < vectors && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(heard_secure, vectors);
  EXPECT_EQ(heard_open, 0u) << "an open participant heard a secure replay";

  // Least privilege holds for a replay too: the sensors may not command.
  EXPECT_NE(replay(file, "--topics command" + common + keys + " --identity sensors", dir / "command.txt"), 0);
  EXPECT_NE(read_text(dir / "command.txt").find("cannot create a writer for qvsim/command"), std::string::npos)
      << read_text(dir / "command.txt");
  // A replay has no identity of its own.
  EXPECT_EQ(replay(file, "--topics measurements" + common + keys, dir / "no_identity.txt"), 2);
  EXPECT_NE(read_text(dir / "no_identity.txt").find("--secure DIR needs --identity NAME"), std::string::npos)
      << read_text(dir / "no_identity.txt");
  if (!HasFailure()) {
    fs::remove_all(dir);
  }
}

/// tshark's count of frames of `capture` matching `filter`.
long count_frames(const fs::path& capture, const std::string& filter) {
  const fs::path out = capture.parent_path() / "count.txt";
  qvsim::testing::sh("tshark -r " + shell_quote(capture.string()) + " -Y " + shell_quote(filter) + " 2>/dev/null | wc -l >" +
            shell_quote(out.string()));
  return std::stol("0" + read_text(out));
}

TEST(SecureRun, CaptureShowsOnlyProtectedSubmessages) {
  // A packet capture needs root (a network namespace, a raw socket): without it the proof cannot
  // be made here. As root it is promised: tshark is one of tools/install-deps.sh's packages, and
  // its absence fails the test.
  if (::geteuid() != 0) {
    GTEST_SKIP() << "needs root (network namespace, capture)";
  }
  ASSERT_EQ(qvsim::testing::sh("command -v tshark >/dev/null 2>&1"), 0) << "tshark is missing (tools/install-deps.sh)";
  const std::string script = shell_quote(std::string(QVSIM_SOURCE_DIR) + "/deploy/capture/capture.sh");
  const fs::path dir = test_dir("capture");
  const fs::path secure_pcap = dir / "secure.pcapng";
  const fs::path open_pcap = dir / "open.pcapng";
  const RunResult secure = run_qvsim("capture_secure",
                                     "--dds fastdds --domain 108 --secure " + shell_quote(Keystore::dir().string()),
                                     script + " " + shell_quote(secure_pcap.string()) + " -- ");
  ASSERT_EQ(secure.exit_code, 0) << qvsim::testing::see(secure.dir / "log.txt");
  const RunResult open = run_qvsim("capture_open", "--dds fastdds --domain 109",
                                   script + " " + shell_quote(open_pcap.string()) + " -- ");
  ASSERT_EQ(open.exit_code, 0) << qvsim::testing::see(open.dir / "log.txt");

  // DATA submessages (0x15) of user writers (entity kinds below 0xc0; built-in ones are 0xc2/0xc3).
  const std::string user_data = "rtps.sm.id == 0x15 && rtps.sm.wrEntityId.entityKind < 0xc0";
  // Topic names in discovery (SEDP). Not "frame contains": the authentication handshake carries
  // each participant's signed permissions document in clear (DDS Security spec), which names topics.
  const std::string topic_names = "rtps.param.topicName contains \"qvsim/\"";
  const std::string protected_sm = "rtps.sm.id == 0x33 || rtps.sm.id == 0x30 || rtps.sm.id == 0x31";
  // The control: an open run's wire shows its samples and topic names.
  EXPECT_GT(count_frames(open_pcap, user_data), 1000);
  EXPECT_GT(count_frames(open_pcap, topic_names), 0);
  EXPECT_EQ(count_frames(open_pcap, protected_sm), 0);
  const long secure_protected = count_frames(secure_pcap, protected_sm);
  EXPECT_GT(secure_protected, 1000);
  EXPECT_EQ(count_frames(secure_pcap, user_data), 0) << "user DATA in clear on a secure run";
  EXPECT_EQ(count_frames(secure_pcap, topic_names), 0) << "a qvsim topic name readable on a secure run's wire";
  std::printf("[measured] capture of %.0f sim s, Fast DDS: secure %ld frames with SRTPS/SEC submessages, %ld clear "
              "user DATA; open %ld frames with user DATA\n",
              kDurationS, secure_protected, count_frames(secure_pcap, user_data), count_frames(open_pcap, user_data));
  fs::remove_all(dir);
}

}  // namespace
