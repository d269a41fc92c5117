// Recording through the real processes (docs/recording.md):
//  * `qvsim run` leaves DIR/run.mcap that Foxglove's own libraries (@mcap/core, omgidl-parser,
//    omgidl-serialization, run by Node from tests/mcap/node/decode_recording.mjs) decode in full
//    with the embedded schemas; their counts and field values are checked against the run's
//    summary.json, recorder.json and our own decoder;
//  * kill -9 of qvsim-recorder mid-run: the file opens, holds every sample published up to one
//    flush period before the kill, and `qvsim mcap recover` makes it a complete file;
//  * replaying the measurements of a recording into a fresh estimator reproduces the recorded
//    estimates exactly (lockstep: outputs depend on the inputs, not on when they arrive).
// Network rule: every participant binds to loopback (the default); domains 225–229 are this file's.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "bus/bus.hpp"
#include "bus/cdr_codec.hpp"
#include "core/json_file.hpp"
#include "mcap/mcap_reader.hpp"
#include "../support/shell.hpp"

namespace {

namespace fs = std::filesystem;
using namespace qvsim;
using core::Json;

fs::path fresh_dir(const std::string& label) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_recording_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path bin(const char* name) { return fs::path(QVSIM_BINARY).parent_path() / name; }

int run_qvsim(const fs::path& dir, const std::string& dds, int domain, double duration_s) {
  return shell("timeout -k 5 120 '" + std::string(QVSIM_BINARY) + "' run '" + QVSIM_SOURCE_DIR +
               "/scenarios/demo.yaml' --duration " + std::to_string(duration_s) + " --dds " + dds + " --domain " +
               std::to_string(domain) + " --out '" + dir.string() + "' --timeout 100 >'" + (dir / "log.txt").string() +
               "' 2>&1");
}

/// Every message of one topic in a recording, decoded with our codec, in file order.
template <class T>
std::vector<T> decoded(const mcap::FileContents& file) {
  std::vector<T> out;
  for (const mcap::Message& m : file.messages) {
    if (file.channels.at(m.channel_id).topic == bus::topic_name(bus::TopicOf<T>::id)) {
      const auto s = bus::decode_cdr<T>(m.data);
      EXPECT_TRUE(s.has_value());
      if (s) {
        out.push_back(*s);
      }
    }
  }
  return out;
}

struct NodeFacts final {
  int exit_code = -1;
  std::map<std::string, std::uint64_t> counts;  // topic -> messages
  std::map<std::string, Json> last;             // topic -> last message (JSON)
  std::map<std::string, double> sums;           // "topic field" -> sum
  std::uint64_t decode_errors = 0;
};

NodeFacts decode_with_foxglove(const fs::path& file) {
  NodeFacts f;
  const std::string cmd = std::string("'") + QVSIM_NODE_EXECUTABLE + "' '" + QVSIM_MCAP_NODE_DIR +
                          "/decode_recording.mjs' '" + file.string() + "'";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    return f;
  }
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) {
    out.append(buf, n);
  }
  const int status = ::pclose(pipe);
  f.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string kind, topic;
    words >> kind >> topic;
    if (kind == "channel") {
      std::string schema;
      words >> schema >> f.counts[topic];
    } else if (kind == "last") {
      std::string json;
      std::getline(words, json);
      f.last[topic] = Json::parse(json);
    } else if (kind == "sum") {
      std::string field;
      double value = 0;
      words >> field >> value;
      f.sums[topic + " " + field] = value;
    } else if (kind == "decode_errors") {
      f.decode_errors = std::stoull(topic);
    }
  }
  return f;
}

/// An unsigned 64-bit field of the decoder's JSON, which writes those as decimal strings (a
/// JavaScript number holds 53 bits); throws unless the string is all digits.
std::uint64_t u64(const Json& field) {
  const std::string& text = field.get_ref<const std::string&>();
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) {
    throw std::runtime_error("not an unsigned 64-bit decimal: '" + text + "'");
  }
  return value;
}

std::string node_skip_reason() {
  if (std::string(QVSIM_NODE_EXECUTABLE).empty()) {
    return "node was not found when CMake configured the build";
  }
  if (!fs::exists(fs::path(QVSIM_MCAP_NODE_DIR) / "node_modules" / "@foxglove" / "omgidl-serialization")) {
    return std::string("@foxglove/omgidl-serialization is not installed: run `npm ci` in ") + QVSIM_MCAP_NODE_DIR;
  }
  return "";
}

TEST(QvsimRecording, ARunsRecordingDecodesInFullWithFoxglovesLibraries) {
  if (const std::string why = node_skip_reason(); !why.empty()) {
    if (qvsim::testing::tooling_promised()) {
      FAIL() << why << " (CI=true: tools/test.sh installs it)";
    }
    GTEST_SKIP() << why;
  }
  const fs::path dir = fresh_dir("demo");
  ASSERT_EQ(run_qvsim(dir, "fastdds", 225, 40.0), 0) << qvsim::testing::see(dir / "log.txt");
  const Json summary = core::read_json_file(dir / "summary.json");
  const Json recorder = core::read_json_file(dir / "recorder.json");
  EXPECT_EQ(summary.at("recording").at("lost").get<std::uint64_t>(), 0u);

  const NodeFacts node = decode_with_foxglove(dir / "run.mcap");
  ASSERT_EQ(node.exit_code, 0);
  EXPECT_EQ(node.decode_errors, 0u);
  ASSERT_EQ(node.counts.size(), bus::kTopicCount);
  for (const auto& [topic, count] : node.counts) {
    EXPECT_EQ(count, recorder.at("topics").at(topic).at("messages").get<std::uint64_t>()) << topic;
  }
  // Against the run's own figures: one state per state_publish_every_ticks (and the last tick),
  // the last tick, the estimator's updates.
  const auto ticks = summary.at("ticks").get<std::uint64_t>();
  const auto every = YAML::LoadFile(std::string(QVSIM_SOURCE_DIR) + "/scenarios/demo.yaml")["dynamics"]
                                   ["state_publish_every_ticks"]
                                       .as<std::uint64_t>(1);
  const std::uint64_t last = ticks - 1;
  EXPECT_EQ(node.counts.at("qvsim/state"), last / every + 1 + (last % every != 0 ? 1 : 0));
  EXPECT_EQ(u64(node.last.at("qvsim/state").at("header").at("tick")), last);
  EXPECT_EQ(u64(node.last.at("qvsim/estimate").at("updates")), summary.at("estimator_updates").get<std::uint64_t>());
  EXPECT_EQ(node.last.at("qvsim/state").at("header").at("source").get<std::string>(), "dynamics");

  // Field values against our own decoder of the same bytes.
  const mcap::FileContents file = mcap::read_file(dir / "run.mcap");
  double energy = 0, q_w = 0, torque_x = 0, b_x = 0, p00 = 0;
  for (const auto& s : decoded<messages::TruthState>(file)) {
    energy += s.energy_J;
    q_w += s.q_BN.w();
  }
  for (const auto& c : decoded<messages::ActuatorCommand>(file)) {
    torque_x += c.torque_B[0];
  }
  for (const auto& m : decoded<messages::VectorMeasurement>(file)) {
    b_x += m.b_B[0];
  }
  for (const auto& e : decoded<messages::AttitudeEstimate>(file)) {
    p00 += e.covariance(0, 0);
  }
  const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
  EXPECT_TRUE(near(node.sums.at("qvsim/state energy_J"), energy));
  EXPECT_TRUE(near(node.sums.at("qvsim/state q_BN[3]"), q_w));
  EXPECT_TRUE(near(node.sums.at("qvsim/command torque_B[0]"), torque_x));
  EXPECT_TRUE(near(node.sums.at("qvsim/measurement/vector b_B[0]"), b_x));
  EXPECT_TRUE(near(node.sums.at("qvsim/estimate covariance[0]"), p00));
}

TEST(QvsimRecording, KillNineLeavesAFileReadableUpToTheLastFlush) {
  const fs::path dir = fresh_dir("kill9");
  const fs::path scenario = dir / "scenario.yaml";
  ASSERT_EQ(shell("cp '" + std::string(QVSIM_SOURCE_DIR) + "/scenarios/demo.yaml' '" + scenario.string() + "'"), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string recorder = bin("qvsim-recorder").string();
    ::execl(recorder.c_str(), recorder.c_str(), "--scenario", scenario.c_str(), "--dds", "fastdds", "--domain", "226",
            "--out", dir.c_str(), "--log-level", "warn", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!fs::exists(dir / "recorder.ready") && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(dir / "recorder.ready"));

  bus::BusConfig config;
  config.backend = bus::BackendKind::fastdds;
  config.domain_id = 226;
  config.service = "dynamics";
  config.qos_set = bus::QosSet::lockstep;  // the demo is lockstep: reliable, as the recorder reads it
  const bus::Bus bus(config);
  auto writer = bus.writer<messages::TruthState>();
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::seconds(10)));
  // 200 Hz for 2.5 s; the recorder dies at 2.5 s without closing anything.
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t published = 0;
  std::uint64_t published_before_last_flush = 0;
  while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(2500)) {
    messages::TruthState s;
    s.header.tick = published;
    s.header.sim_time_s = 0.01 * static_cast<double>(published);
    s.q_BN = Eigen::Vector4d(0, 0, 0, 1);
    ASSERT_TRUE(writer.write(s));
    ++published;
    if (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(1300)) {
      published_before_last_flush = published;  // ≥ 1.2 s before the kill: flushed (1 s period)
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  const fs::path file = dir / "run.mcap";
  mcap::FileContents cut;
  ASSERT_NO_THROW(cut = mcap::read_file(file, mcap::ReadMode::tolerant));
  EXPECT_FALSE(cut.status.complete);
  const auto states = decoded<messages::TruthState>(cut);
  std::printf("kill -9 after %llu samples: %zu readable (%llu were published >= 1.2 s before the kill), %llu of "
              "%llu bytes valid\n",
              static_cast<unsigned long long>(published), states.size(),
              static_cast<unsigned long long>(published_before_last_flush),
              static_cast<unsigned long long>(cut.status.valid_bytes),
              static_cast<unsigned long long>(cut.status.file_size));
  EXPECT_GE(states.size(), published_before_last_flush) << "published " << published;
  EXPECT_LE(states.size(), published);
  for (std::size_t i = 0; i < states.size(); ++i) {
    EXPECT_EQ(states[i].header.tick, i);  // in order, no hole
  }
  // Strict readers refuse it; recover makes a complete file with the same messages, and exits 1
  // because it dropped the cut tail.
  EXPECT_THROW((void)mcap::read_file(file, mcap::ReadMode::strict), mcap::McapError);
  ASSERT_EQ(shell("'" + std::string(QVSIM_BINARY) + "' mcap recover '" + file.string() + "' --out '" +
                  (dir / "fixed.mcap").string() + "' >/dev/null"),
            cut.status.unreadable_bytes() == 0 ? 0 : 1);
  const mcap::FileContents fixed = mcap::read_file(dir / "fixed.mcap", mcap::ReadMode::strict);
  EXPECT_TRUE(fixed.status.complete);
  EXPECT_EQ(fixed.messages, cut.messages);
}

TEST(QvsimRecording, ReplayedMeasurementsReproduceTheRecordedEstimates) {
  const fs::path first = fresh_dir("replay_source");
  ASSERT_EQ(run_qvsim(first, "inproc", 227, 20.0), 0) << qvsim::testing::see(first / "log.txt");
  const fs::path again = fresh_dir("replay_again");
  // A fresh estimator and a recorder of its output, then the replay of the measurements only. The
  // run's scenario.yaml is the file as given: its --duration comes as the services' own flag.
  const std::string common = " --scenario '" + (first / "scenario.yaml").string() +
                             "' --duration-s 20 --dds fastdds --domain 228 --out '" + again.string() +
                             "' --log-level warn";
  const std::string start_estimator = "'" + bin("qvsim-estimator").string() + "'" + common + " & echo $! >'" +
                                      (again / "estimator.pid").string() + "'";
  const std::string start_recorder = "'" + bin("qvsim-recorder").string() + "'" + common +
                                     " --expect-writers estimate & echo $! >'" + (again / "recorder.pid").string() + "'";
  ASSERT_EQ(shell(start_recorder), 0);
  ASSERT_EQ(shell(start_estimator), 0);
  // The replay takes milliseconds and the estimator leaves right after its last estimate: the
  // recorder must have matched the estimate writer before (it writes recorder.matched then).
  ASSERT_EQ(shell("timeout 30 sh -c 'while [ ! -f \"" + (again / "recorder.matched").string() +
                  "\" ]; do sleep 0.05; done'"),
            0);
  ASSERT_EQ(shell("timeout 60 '" + std::string(QVSIM_BINARY) + "' replay '" + (first / "run.mcap").string() +
                  "' --topics measurements --rate 0 --dds fastdds --domain 228 --wait-readers 2 >'" +
                  (again / "replay.txt").string() + "' 2>&1"),
            0);
  // The estimator ends after its last output tick; then stop the recorder.
  ASSERT_EQ(shell("timeout 60 sh -c 'while kill -0 $(cat \"" + (again / "estimator.pid").string() +
                  "\") 2>/dev/null; do sleep 0.1; done'"),
            0);
  ASSERT_EQ(shell("kill -INT $(cat '" + (again / "recorder.pid").string() + "'); timeout 30 sh -c 'while kill -0 $(cat \"" +
                  (again / "recorder.pid").string() + "\") 2>/dev/null; do sleep 0.1; done'"),
            0);

  const auto recorded = decoded<messages::AttitudeEstimate>(mcap::read_file(first / "run.mcap"));
  const auto replayed = decoded<messages::AttitudeEstimate>(mcap::read_file(again / "run.mcap"));
  ASSERT_FALSE(recorded.empty());
  ASSERT_EQ(replayed.size(), recorded.size());
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    const auto& a = recorded[i];
    const auto& b = replayed[i];
    EXPECT_EQ(a.header.tick, b.header.tick);
    EXPECT_EQ(a.header.seq, b.header.seq);
    EXPECT_EQ(a.header.sim_time_s, b.header.sim_time_s);
    EXPECT_EQ(a.q_BN, b.q_BN) << "estimate " << i;  // bit for bit
    EXPECT_EQ(a.omega_BN_B, b.omega_BN_B);
    EXPECT_EQ(a.covariance, b.covariance);
    EXPECT_EQ(a.updates, b.updates);
    EXPECT_EQ(a.last_nis, b.last_nis);
  }
}

}  // namespace
