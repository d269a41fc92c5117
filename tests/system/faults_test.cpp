// Faults from the scenario's `faults:` list, executed by the real launcher (`qvsim run`) on the
// four service processes (loopback, Fast DDS, own domain ids 190..199), and what must hold after
// each (docs/services.md, "Faults"):
//  * kill the estimator at t = 30 s, restart after 2 s (real time): the restarted estimator starts
//    again by TRIAD and its estimate is within 1° of the truth within 30 s of sim time after the
//    restart; the launcher detected the fault and counts one restart;
//  * kill the dynamics (lockstep, checkpoints every 100 ticks): the restarted dynamics resumes
//    from its last checkpoint — the replayed ticks carry the same attitude as first published, no
//    tick is skipped, and the run ends where the same run without the fault ends (lockstep is
//    deterministic, so the reference is that run, made here);
//  * pause the sensors for 5 s (real time): the estimator coasts (its attitude σ grows while no
//    measurement comes) and reconverges after the resumption.
//  * delay the vector measurements by 0.2 s of wall clock (real time at 4×, gyro on): each
//    delayed measurement reaches the estimator after gyro samples of later ticks, so it is
//    replayed late (estimator counters.late_replayed), none is too old to use, and the estimate
//    still converges; the shim delayed exactly the measurements scheduled in the window;
//  * drop / duplicate / reorder on three topics at once: the recorder, an independent receiver,
//    counts each as its sequence tracker sees it (a gap, a repeat, a late seq) — the same numbers
//    the shims report;
//  * `qvsim fault --run DIR` against a running `qvsim run`: a pause of the sensors is executed
//    and detected by the launcher, and a drop is applied by the sensors' shim;
//  * with three emulated hosts (deploy/hosts/up.sh, prefix qvf6): 30% packet loss between the
//    controller's and the dynamics' hosts loses no command (reliable keep-all), and a partition
//    of the controller's host is detected within the participant lease and healed.
// The kills, pauses and the partition are judged from the recording too (report/fault_recovery.hpp,
// tests/support/fault_recovery_checks.hpp): the target's streams in run.mcap silent at least the
// downtime and back, and the loop's recovery there agreeing with the monitor's recovery_s.
// Domain ids 182..189 for the tests added with the shim (190..194 for the first four).
// The scenarios are scenarios/demo.yaml with the keys each test changes. Thresholds are the
// requirement's (1°), not figures from an earlier run. Each run is bounded by --timeout and by
// timeout(1) around the launcher (whose SIGKILL also ends the services: PDEATHSIG).
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "bus/cdr_codec.hpp"
#include "bus/topics.hpp"
#include "core/json_file.hpp"
#include "mcap/mcap_reader.hpp"
#include "report/data.hpp"
#include "report/fault_recovery.hpp"
#include "../support/fault_recovery_checks.hpp"
#include "../support/run_json.hpp"
#include "../support/shell.hpp"

namespace {

namespace fs = std::filesystem;
using qvsim::core::Json;
using qvsim::testing::number;

struct RunResult final {
  int exit_code = -1;
  Json summary;   // null when the run wrote none
  Json dynamics;  // null when the run wrote none
  fs::path dir;
};

/// Writes scenarios/demo.yaml with `edit` applied to DIR/input.yaml; the `qvsim run` command line
/// for it (`run_flags` instead of the loopback --dds fastdds), bounded by --timeout and timeout(1).
template <class Edit>
std::string prepare(RunResult& r, const std::string& label, int domain, int timeout_s, Edit edit,
                    const std::string& run_flags = "--dds fastdds") {
  r.dir = fs::temp_directory_path() / ("qvsim_faults_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  YAML::Node scenario = YAML::LoadFile(std::string(QVSIM_SOURCE_DIR) + "/scenarios/demo.yaml");
  edit(scenario);
  const fs::path file = r.dir / "input.yaml";
  {
    YAML::Emitter out;
    out.SetDoublePrecision(17);
    out << scenario;
    std::ofstream(file) << out.c_str() << "\n";
  }
  return "timeout -k 5 " + std::to_string(timeout_s + 20) + " '" + QVSIM_BINARY + "' run '" + file.string() + "' " +
         run_flags + " --domain " + std::to_string(domain) + " --out '" + (r.dir / "out").string() + "' --timeout " +
         std::to_string(timeout_s) + " >'" + (r.dir / "log.txt").string() + "' 2>&1";
}

void finish(RunResult& r, int status) {
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.summary = qvsim::core::read_json_file_if_present(r.dir / "out" / "summary.json").value_or(Json());
  r.dynamics = qvsim::core::read_json_file_if_present(r.dir / "out" / "dynamics.json").value_or(Json());
}

/// scenarios/demo.yaml with `edit` applied, run as processes.
template <class Edit>
RunResult run_scenario(const std::string& label, int domain, int timeout_s, Edit edit,
                       const std::string& run_flags = "--dds fastdds") {
  RunResult r;
  const std::string cmd = prepare(r, label, domain, timeout_s, edit, run_flags);
  finish(r, std::system(cmd.c_str()));
  return r;
}

/// A service's DIR/out/<name>.json.
Json service_json(const RunResult& r, const std::string& name) {
  return qvsim::core::read_json_file(r.dir / "out" / (name + ".json"));
}

/// A topic fault of the scenario.
void topic_fault(YAML::Node& s, const std::string& name, const std::string& type, const std::string& target,
                 const std::string& topic, double at_s, double duration_s, const char* key, double value) {
  YAML::Node f = s["faults"][name];
  f["type"] = type;
  f["target"] = target;
  f["topic"] = topic;
  f["at_s"] = at_s;
  f["duration_s"] = duration_s;
  f[key] = value;
}

/// Every fault of the run as its run.mcap shows it (report/fault_recovery.hpp).
std::vector<qvsim::report::FaultRecovery> recoveries_of(const RunResult& r) {
  return qvsim::report::fault_recoveries(
      qvsim::report::load_recording(r.dir / "out" / "run.mcap", qvsim::mcap::ReadMode::strict));
}

/// Real time at 4× the wall clock: the controller and the dynamics' stale-command rule act.
void real_time(YAML::Node& s, double duration_s) {
  s["duration_s"] = duration_s;
  s["dynamics"]["lockstep"] = false;
  s["dynamics"]["real_time_factor"] = 4;
}

void cleanup(const RunResult& r) {
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(r.dir);
  }
}

TEST(Faults, KilledEstimatorRestartsByTriadAndReconverges) {
  const RunResult r = run_scenario("kill_estimator", 190, 60, [](YAML::Node& s) {
    real_time(s, 70);
    s["faults"]["estimator_crash"]["type"] = "kill";
    s["faults"]["estimator_crash"]["target"] = "estimator";
    s["faults"]["estimator_crash"]["at_s"] = 30;
    s["faults"]["estimator_crash"]["restart_after_s"] = 2;
  });
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  const Json& f = r.summary.at("faults").at("estimator_crash");
  ASSERT_TRUE(f.is_object());
  EXPECT_TRUE(f.at("injected").get<bool>());
  // Injected once the launcher saw sim time 30 s: not before, and within 4 sim s (1 s of wall clock
  // at 4x) however loaded the machine.
  EXPECT_GE(number(f, "time_s"), 30.0);
  EXPECT_LT(number(f, "time_s"), 34.0);
  EXPECT_EQ(r.summary.at("services").at("estimator").at("restarts").get<int>(), 1);
  EXPECT_EQ(r.summary.at("services").at("estimator").at("exit_code").get<int>(), 0);
  EXPECT_GE(number(f, "back_after_s"), 2.0);
  // Seen by the launcher: the estimate stream went silent or the controller went to safe mode.
  EXPECT_GT(number(f, "detection_latency_s"), 0.0);
  EXPECT_LT(number(f, "detection_latency_s"), 2.0);
  // Requirement: within 1° within 30 s of sim time after the restart (and from then on).
  EXPECT_LE(number(f, "reconverged_sim_s"), 30.0);
  EXPECT_LT(number(r.summary, "attitude_error_deg_final"), 1.0);
  EXPECT_GT(number(f, "recovery_s"), 0.0);
  // From the recording: the estimates stop for at least the 2 s the estimator is dead and come
  // back, while the sim time goes on (real time); the loop is whole again when the monitor said.
  qvsim::testing::RecoveryCheck c;
  qvsim::testing::check_fault_recovery(recoveries_of(r), r.summary, "estimator_crash", 2.0, false, &c);
  ASSERT_EQ(c.recorded.streams.size(), 1u);
  EXPECT_GT(c.recorded.streams.front().sim_gap_s.value_or(0.0), 2.0) << "real time: the loop ran on meanwhile";
  cleanup(r);
}

TEST(Faults, KilledDynamicsResumesFromItsCheckpointWithoutAJump) {
  const auto lockstep = [](YAML::Node& s) {
    s["duration_s"] = 40;
    s["dynamics"]["checkpoint_every_ticks"] = 100;
    s["dynamics"]["lockstep_timeout_s"] = 20;  // the loader wants 2 × (1 s + 5 s restart allowance)
    s["dynamics"]["state_publish_every_ticks"] = 1;  // continuity is checked tick by tick
  };
  const RunResult r = run_scenario("kill_dynamics", 191, 60, [&](YAML::Node& s) {
    lockstep(s);
    s["faults"]["dynamics_crash"]["type"] = "kill";
    s["faults"]["dynamics_crash"]["target"] = "dynamics";
    s["faults"]["dynamics_crash"]["at_s"] = 15;
    s["faults"]["dynamics_crash"]["restart_after_s"] = 1;
  });
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  ASSERT_TRUE(r.summary.at("complete").get<bool>());
  EXPECT_EQ(r.summary.at("services").at("dynamics").at("restarts").get<int>(), 1);
  const Json& c = r.summary.at("truth_continuity");
  // Resumed from a checkpoint at or before the kill, not from the start.
  const long resumed = c.at("resumed_from_tick").get<long>();
  EXPECT_GE(resumed, 1400);
  EXPECT_EQ(resumed % 100, 0);
  EXPECT_EQ(r.summary.at("ticks").get<long>(), 4001);
  // Continuity, from the recording (every state either process published; the recorder's reader
  // is reliable, the monitor's best effort and lossy at this speed): the restarted process (its
  // seq starts again) re-publishes from its checkpoint ticks the first process had published —
  // so the checkpoint is at or before the kill — with the same attitude, and no tick of the run
  // is missing: no jump, no gap.
  std::map<std::uint64_t, qvsim::messages::TruthState> first;
  std::map<std::uint64_t, bool> seen;
  std::uint64_t last_seq = 0;
  bool restarted = false;
  long replayed = 0;
  double replay_max_angle = 0.0;
  const qvsim::mcap::FileContents file = qvsim::mcap::read_file(r.dir / "out" / "run.mcap");
  for (const qvsim::mcap::Message& m : file.messages) {
    if (file.channels.at(m.channel_id).topic != qvsim::bus::topic_name(qvsim::bus::TopicId::state)) {
      continue;
    }
    const auto state = qvsim::bus::decode_cdr<qvsim::messages::TruthState>(m.data);
    ASSERT_TRUE(state.has_value());
    restarted = restarted || state->header.seq <= last_seq;
    last_seq = state->header.seq;
    seen[state->header.tick] = true;
    if (!restarted) {
      first[state->header.tick] = *state;
    } else if (const auto it = first.find(state->header.tick); it != first.end()) {
      ++replayed;
      replay_max_angle = std::max(replay_max_angle, it->second.q_BN.angularDistance(state->q_BN));
    }
  }
  ASSERT_TRUE(restarted);
  ASSERT_FALSE(first.empty());
  const long first_last = static_cast<long>(first.rbegin()->first);
  EXPECT_LE(resumed, first_last + 1);  // a checkpoint from after the kill would leave a gap
  EXPECT_NEAR(static_cast<double>(replayed), static_cast<double>(first_last + 1 - resumed), 1.0);
  EXPECT_LT(replay_max_angle, 1e-9);
  EXPECT_EQ(seen.size(), 4001u);
  EXPECT_EQ(seen.rbegin()->first, 4000u);
  // The outage as the recording shows it: the dynamics' truth and status silent at least its 1 s,
  // back, no sim time skipped (its truth goes back to the checkpoint: a negative gap).
  qvsim::testing::RecoveryCheck check;
  qvsim::testing::check_fault_recovery(recoveries_of(r), r.summary, "dynamics_crash", 1.0, true, &check);
  for (const qvsim::report::StreamOutage& o : check.recorded.streams) {
    if (o.topic == "qvsim/state") {
      EXPECT_EQ(static_cast<long>(o.first_after->tick), resumed) << "the new process starts at its checkpoint";
    }
  }

  // The reference: the same run without the fault (lockstep: the same trajectory).
  const RunResult ref = run_scenario("kill_dynamics_ref", 192, 60, lockstep);
  ASSERT_EQ(ref.exit_code, 0) << qvsim::testing::see(ref.dir / "log.txt");
  const Json& q = r.dynamics.at("final").at("q_BN_xyzw");
  const Json& q_ref = ref.dynamics.at("final").at("q_BN_xyzw");
  double dot = 0.0;
  double norm = 0.0;
  double norm_ref = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    dot += q.at(i).get<double>() * q_ref.at(i).get<double>();
    norm += q.at(i).get<double>() * q.at(i).get<double>();
    norm_ref += q_ref.at(i).get<double>() * q_ref.at(i).get<double>();
  }
  // Normalised: a quaternion's norm drifts from 1 at round-off, and acos near 1 magnifies it.
  const double angle = 2.0 * std::acos(std::min(1.0, std::abs(dot) / std::sqrt(norm * norm_ref)));
  EXPECT_LT(angle, 1e-7) << "the resumed run ended elsewhere than the run without the fault";
  // The checkpoint carries the integrator's momenta and warm start and the digest's state: the
  // resumed run is the run without the fault, bit for bit.
  EXPECT_EQ(r.summary.at("truth_sha256").get<std::string>(), ref.summary.at("truth_sha256").get<std::string>());
  EXPECT_NEAR(r.dynamics.at("final").at("t_s").get<double>(), 40.0, 1e-9);
  cleanup(r);
  cleanup(ref);
}

TEST(Faults, PausedSensorsLetTheEstimatorCoastAndRecover) {
  const RunResult r = run_scenario("pause_sensors", 193, 60, [](YAML::Node& s) {
    real_time(s, 60);
    s["faults"]["sensors_stall"]["type"] = "pause";
    s["faults"]["sensors_stall"]["target"] = "sensors";
    s["faults"]["sensors_stall"]["at_s"] = 30;
    s["faults"]["sensors_stall"]["duration_s"] = 5;
  });
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  const Json& f = r.summary.at("faults").at("sensors_stall");
  ASSERT_TRUE(f.is_object());
  EXPECT_EQ(r.summary.at("services").at("sensors").at("restarts").get<int>(), 0);
  EXPECT_GE(number(f, "back_after_s"), 5.0);  // not before its 5 s; the launcher may resume it late
  EXPECT_LT(number(f, "back_after_s"), 7.0);
  // 5 s of wall clock at 4× is 20 s of sim time without measurements: the attitude σ grows.
  EXPECT_GT(number(f, "attitude_sigma_deg_max_during"), 2.0 * number(f, "attitude_sigma_deg_before"));
  EXPECT_GT(number(f, "detection_latency_s"), 0.0);
  EXPECT_LT(number(f, "detection_latency_s"), 2.0);
  EXPECT_LE(number(f, "reconverged_sim_s"), 20.0);
  EXPECT_LT(number(r.summary, "attitude_error_deg_final"), 1.0);
  // From the recording: the measurements stop for the 5 s and come back.
  qvsim::testing::check_fault_recovery(recoveries_of(r), r.summary, "sensors_stall", 5.0, false);
  cleanup(r);
}

TEST(Faults, LockstepScenarioRefusesAFaultLongerThanItsBounds) {
  const RunResult r = run_scenario("too_long", 194, 20, [](YAML::Node& s) {
    s["faults"]["long_stall"]["type"] = "pause";
    s["faults"]["long_stall"]["target"] = "controller";
    s["faults"]["long_stall"]["at_s"] = 1;
    s["faults"]["long_stall"]["duration_s"] = 8;  // lockstep_timeout_s 10 < 2 × 8
  });
  EXPECT_EQ(r.exit_code, 2) << qvsim::testing::see(r.dir / "log.txt");
  cleanup(r);
}

/// Three emulated hosts (deploy/hosts/up.sh 3 PREFIX) for the life of the object; needs root.
class Hosts final {
 public:
  explicit Hosts(std::string prefix) : prefix_(std::move(prefix)) {
    if (::geteuid() != 0) {
      return;  // root() is false: the test skips
    }
    // As root the feature is promised: a missing nft or a failing up.sh is the test's failure.
    const std::string log = ::testing::TempDir() + "qvsim_hosts_up_" + prefix_ + ".txt";
    setup_error_ = std::system("command -v nft >/dev/null") != 0 ? "nft not found (tools/install-deps.sh installs nftables)"
                   : std::system(("bash '" + script("up.sh") + "' 3 " + prefix_ + " >'" + log + "' 2>&1").c_str()) != 0
                       ? "deploy/hosts/up.sh 3 " + prefix_ + " failed: " + qvsim::testing::read_text(log)
                       : "";
    ok_ = setup_error_.empty();
  }
  /// Whether this process may make namespaces at all; when it may, ok() must hold.
  static bool root() { return ::geteuid() == 0; }
  const std::string& setup_error() const { return setup_error_; }
  ~Hosts() { std::system(("bash '" + script("down.sh") + "' " + prefix_ + " >/dev/null 2>&1").c_str()); }
  Hosts(const Hosts&) = delete;
  Hosts& operator=(const Hosts&) = delete;
  bool ok() const { return ok_; }
  /// qvsim run's flags for deploy/examples/three-hosts.yaml on these hosts.
  std::string run_flags() const {
    return "--deployment '" + std::string(QVSIM_SOURCE_DIR) + "/deploy/examples/three-hosts.yaml' --hosts-prefix " +
           prefix_;
  }
  /// No nft table of ours is left in any host.
  bool clean() const {
    for (int i = 1; i <= 3; ++i) {
      const std::string cmd = "ip netns exec " + prefix_ + "-h" + std::to_string(i) + " nft list tables | grep -q qvsim_fault";
      if (std::system(cmd.c_str()) == 0) {
        return false;
      }
    }
    return true;
  }

 private:
  static std::string script(const char* name) { return std::string(QVSIM_SOURCE_DIR) + "/deploy/hosts/" + name; }
  std::string prefix_;
  std::string setup_error_;
  bool ok_ = false;
};

TEST(Faults, DelayedMeasurementsAreReplayedLateAndTheEstimateStillConverges) {
  const RunResult r = run_scenario("delay", 182, 40, [](YAML::Node& s) {
    real_time(s, 40);
    s["sensors"]["gyro"]["enabled"] = true;  // the gyro keeps the filter's clock going meanwhile
    // 0.2 s of wall clock at 4x is 0.8 s of sim time: within estimator.max_lag_s = 2.
    topic_fault(s, "late_vectors", "delay", "sensors", "qvsim/measurement/vector", 10, 20, "delay_s", 0.2);
  });
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  const Json& f = r.summary.at("faults").at("late_vectors");
  ASSERT_TRUE(f.is_object());
  EXPECT_TRUE(f.at("armed").get<bool>());
  // Two vector sensors at 1 Hz, ticks [1000, 3000): 2 x 20 samples held back.
  EXPECT_EQ(f.at("shim").at("delayed").get<int>(), 40);
  const Json& est = f.at("receivers").at("estimator");
  std::cout << "[ measured ] delayed " << f.at("shim").at("delayed") << ", late_replayed " << est.at("late_replayed")
            << ", dropped_late " << est.at("dropped_late") << ", final error "
            << r.summary.at("attitude_error_deg_final") << " deg\n";
  EXPECT_GE(est.at("late_replayed").get<int>(), 36) << "each delayed measurement arrives behind later gyro samples";
  EXPECT_EQ(est.at("dropped_late").get<int>(), 0) << "0.8 s of sim time late is within max_lag_s";
  EXPECT_LT(number(r.summary, "attitude_error_deg_final"), 1.0);
  EXPECT_TRUE(r.summary.at("complete").get<bool>());
  cleanup(r);
}

TEST(Faults, DropDuplicateAndReorderShowInTheReceiversCounters) {
  const RunResult r = run_scenario("drop_dup_reorder", 183, 40, [](YAML::Node& s) {
    real_time(s, 40);
    topic_fault(s, "lossy_vectors", "drop", "sensors", "qvsim/measurement/vector", 5, 10, "probability", 0.5);
    topic_fault(s, "echoed_commands", "duplicate", "controller", "qvsim/command", 5, 10, "probability", 1.0);
    topic_fault(s, "shuffled_estimates", "reorder", "estimator", "qvsim/estimate", 15, 10, "probability", 0.5);
  });
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  const Json& faults = r.summary.at("faults");
  // Drop: 20 scheduled measurements in the window, about half gone; the recorder sees each as a
  // hole in the writer's sequence (lost or, for a best-effort topic, missing as its QoS allows).
  const Json& drop = faults.at("lossy_vectors");
  const int dropped = drop.at("shim").at("dropped").get<int>();
  EXPECT_GT(dropped, 2);
  EXPECT_LT(dropped, 18);
  const Json& rec_drop = drop.at("receivers").at("recorder");
  EXPECT_EQ(rec_drop.at("lost").get<int>() + rec_drop.at("missing_allowed").get<int>(), dropped);
  // Duplicate with p = 1: every command of the 10 s window twice (the controller runs at 10 Hz).
  const Json& dup = faults.at("echoed_commands");
  const int duplicated = dup.at("shim").at("duplicated").get<int>();
  EXPECT_NEAR(duplicated, 100, 3);
  EXPECT_EQ(dup.at("receivers").at("recorder").at("duplicates").get<int>(), duplicated);
  // Reorder: a held estimate arrives behind the next one, a late seq for the recorder.
  const Json& reo = faults.at("shuffled_estimates");
  const int reordered = reo.at("shim").at("reordered").get<int>();
  EXPECT_GT(reordered, 5);
  EXPECT_EQ(reo.at("receivers").at("recorder").at("late").get<int>(), reordered);
  EXPECT_EQ(reo.at("receivers").at("recorder").at("lost").get<int>(), 0);
  std::cout << "[ measured ] dropped " << dropped << " (recorder lost+missing "
            << rec_drop.at("lost").get<int>() + rec_drop.at("missing_allowed").get<int>()
            << "), duplicated " << duplicated << " (recorder " << dup.at("receivers").at("recorder").at("duplicates")
            << "), reordered " << reordered << " (recorder late " << reo.at("receivers").at("recorder").at("late")
            << ", controller out of order " << reo.at("receivers").at("controller").at("inputs_out_of_order") << ")\n";
  EXPECT_LT(number(r.summary, "attitude_error_deg_final"), 1.0);
  cleanup(r);
}

TEST(Faults, QvsimFaultAtRunTimePausesAServiceAndDropsItsSamples) {
  RunResult r;
  const std::string cmd = prepare(r, "runtime", 184, 50, [](YAML::Node& s) { real_time(s, 100); });
  std::thread launcher([&] { finish(r, std::system(cmd.c_str())); });
  const fs::path out = r.dir / "out";
  for (int i = 0; i < 200 && !fs::exists(out / "control.json"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // The services are up and running: the loop has stepped 2 s of sim time.
  const fs::path log = r.dir / "log.txt";
  using qvsim::testing::launcher_sim_time;
  using qvsim::testing::wait_until;
  const bool running = wait_until([&] { return launcher_sim_time(log) > 2.0; }, std::chrono::seconds(30));
  const std::string qvsim = std::string("'") + QVSIM_BINARY + "' fault --run '" + out.string() + "' ";
  const int pause = std::system(
      (qvsim + "pause --target sensors --duration-s 3 --id 8 --wait-s 0.5 >'" + (r.dir / "fault_pause.txt").string() +
       "' 2>&1")
          .c_str());
  // The pause is over, and the loop has run on for 4 s of sim time since.
  const bool resumed =
      wait_until([&] { return qvsim::testing::read_text(log).find("[qvsim run] sensors resumed (SIGCONT)") !=
                              std::string::npos; },
                 std::chrono::seconds(30)) &&
      wait_until([&, from = launcher_sim_time(log)] { return launcher_sim_time(log) > from + 4.0; },
                 std::chrono::seconds(30));
  const int drop = std::system((qvsim + "drop --target sensors --topic qvsim/measurement/vector --probability 1 "
                                        "--duration-s 8 --id 7 --wait-s 0.5 >'" +
                                (r.dir / "fault_drop.txt").string() + "' 2>&1")
                                   .c_str());
  const int bad = std::system((qvsim + "drop --target sensors --topic qvsim/measurement/vector --probability 2 "
                                       ">/dev/null 2>&1")
                                  .c_str());
  launcher.join();
  EXPECT_TRUE(running) << "the run did not step within 30 s: " << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_TRUE(resumed) << "the paused sensors were not resumed within 30 s: " << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_EQ(WEXITSTATUS(drop), 0) << qvsim::testing::see(r.dir / "fault_drop.txt");
  EXPECT_EQ(WEXITSTATUS(pause), 0) << qvsim::testing::see(r.dir / "fault_pause.txt");
  EXPECT_EQ(WEXITSTATUS(bad), 2) << "a probability of 2 is refused before anything is sent";
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_FALSE(fs::exists(out / "control.json")) << "removed at the end of the run";
  // The pause: executed by the launcher and seen by it as a fault (watchdog or safe mode).
  const Json& p = r.summary.at("faults").at("runtime-8-pause");
  ASSERT_TRUE(p.is_object()) << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_TRUE(p.at("runtime").get<bool>());
  EXPECT_GE(number(p, "back_after_s"), 3.0);  // not before its 3 s; the launcher may resume it late
  EXPECT_LT(number(p, "back_after_s"), 5.0);
  std::cout << "[ measured ] runtime pause: detected after " << p.at("detection_latency_s") << " s by "
            << p.at("detected_by") << ", back after " << p.at("back_after_s") << " s\n";
  EXPECT_GT(number(p, "detection_latency_s"), 0.0);
  EXPECT_LT(number(p, "detection_latency_s"), 2.0);
  qvsim::testing::check_fault_recovery(recoveries_of(r), r.summary, "runtime-8-pause", 3.0, false);
  // The drop: the 8 s of sim time from the first sample after its arrival, two sensors at 1 Hz
  // sampling at the same ticks: 16 (15 if the first sensor's sample of that tick just missed it).
  const Json sensors = service_json(r, "sensors");
  const Json& shim = sensors.at("fault_shim");
  EXPECT_GE(shim.at("topics").at("qvsim/measurement/vector").at("dropped").get<int>(), 15);
  EXPECT_LE(shim.at("topics").at("qvsim/measurement/vector").at("dropped").get<int>(), 16);
  cleanup(r);
}

TEST(Faults, LossBetweenHostsLosesNoCommand) {
  const Hosts hosts("qvf6a");
  if (!Hosts::root()) {
    GTEST_SKIP() << "needs root (network namespaces)";
  }
  ASSERT_TRUE(hosts.ok()) << hosts.setup_error();
  const RunResult r = run_scenario(
      "loss", 185, 40,
      [](YAML::Node& s) {
        real_time(s, 48);
        YAML::Node f = s["faults"]["wan"];
        f["type"] = "loss";
        f["target"] = "controller";  // host h3 in three-hosts.yaml
        f["peer"] = "dynamics";      // host h1, with the launcher and the recorder
        f["at_s"] = 8;
        f["duration_s"] = 6;  // wall clock: 24 s of sim time
        f["percent"] = 30;
      },
      hosts.run_flags());
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_TRUE(hosts.clean()) << "the nft tables are removed after the fault";
  const Json& f = r.summary.at("faults").at("wan");
  ASSERT_TRUE(f.is_object());
  EXPECT_FALSE(f.contains("skipped")) << f.dump();
  EXPECT_GE(number(f, "back_after_s"), 6.0);  // the rules stay their 6 s, and go soon after
  EXPECT_LT(number(f, "back_after_s"), 8.0);
  // The rules did drop packets: about 30% of what crossed between the two hosts.
  EXPECT_GT(f.at("dropped_packets").get<long>(), 50);
  // qvsim/command is reliable keep-all: the lost packets are sent again. The recorder (on h1,
  // behind the same loss) misses none, and the dynamics took every command the controller sent
  // but those in flight when the run ended.
  EXPECT_EQ(f.at("recorder_command").at("lost").get<long>(), 0);
  const long published = f.at("commands_published").get<long>();
  std::cout << "[ measured ] loss: nft dropped " << f.at("dropped_packets") << " packets; commands published "
            << published << ", accepted " << f.at("commands_accepted") << "; recorder lost "
            << f.at("recorder_command").at("lost") << "\n";
  EXPECT_GT(published, 400);
  EXPECT_GE(f.at("commands_accepted").get<long>(), published - 5);
  EXPECT_LT(number(r.summary, "attitude_error_deg_final"), 1.0);
  cleanup(r);
}

TEST(Faults, PartitionedHostIsDetectedWithinTheLeaseAndRejoins) {
  const Hosts hosts("qvf6b");
  if (!Hosts::root()) {
    GTEST_SKIP() << "needs root (network namespaces)";
  }
  ASSERT_TRUE(hosts.ok()) << hosts.setup_error();
  const RunResult r = run_scenario(
      "partition", 186, 45,
      [](YAML::Node& s) {
        real_time(s, 80);
        YAML::Node f = s["faults"]["cut"];
        f["type"] = "partition";
        f["target"] = "controller";  // host h3 cut off from h1 (launcher, dynamics) and h2
        f["at_s"] = 20;
        f["duration_s"] = 8;  // wall clock: longer than the participant lease
      },
      hosts.run_flags());
  ASSERT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_TRUE(hosts.clean());
  const Json& f = r.summary.at("faults").at("cut");
  ASSERT_TRUE(f.is_object());
  EXPECT_FALSE(f.contains("skipped")) << f.dump();
  EXPECT_GT(f.at("dropped_packets").get<long>(), 0);
  // Seen at once by its symptoms (commands stop: the dynamics zeroes the torques) ...
  EXPECT_LT(number(f, "detection_latency_s"), 2.0);
  std::cout << "[ measured ] partition: detected after " << f.at("detection_latency_s") << " s (" << f.at("detected_by")
            << "), liveliness lost after " << f.at("liveliness_lost_after_s") << " s, unmatched after "
            << f.at("unmatched_after_s") << " s; healed after " << f.at("back_after_s") << " s, rematched "
            << f.at("rematched_after_heal_s") << " s after the heal, recovered " << f.at("recovery_s")
            << " s after the cut\n";
  // ... and by DDS within the participant lease (bus::kParticipantLease = 5 s, from the last
  // packet before the cut; the vendors check leases on a timer: 1 s of slack, and 0.1 s polling).
  EXPECT_GT(number(f, "unmatched_after_s"), 2.5);
  EXPECT_LT(number(f, "unmatched_after_s"), 6.6);
  // Healed: the controller's status writer is matched and alive again, the loop runs again.
  EXPECT_GE(number(f, "back_after_s"), 8.0);  // healed not before its 8 s, and soon after
  EXPECT_LT(number(f, "back_after_s"), 10.0);
  EXPECT_LT(number(f, "rematched_after_heal_s"), 6.0);
  EXPECT_GT(number(f, "recovery_s"), number(f, "back_after_s"));
  EXPECT_LT(number(r.summary, "attitude_error_deg_final"), 1.0);
  EXPECT_EQ(r.summary.at("services").at("controller").at("exit_code").get<int>(), 0);
  // From the recording (the recorder is on h1, cut off from the controller too): the controller's
  // commands and status silent for the 8 s, back after the heal.
  qvsim::testing::check_fault_recovery(recoveries_of(r), r.summary, "cut", 8.0, false);
  cleanup(r);
}

}  // namespace
