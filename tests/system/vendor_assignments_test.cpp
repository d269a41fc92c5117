// Every assignment of {fastdds, cyclone} to the four services (16 of them), each a short lockstep
// demo run through the real `qvsim run` with the recorder on:
//   - the loop closes and the run completes;
//   - the launcher's monitor matched every estimate (the monitor and the recorder run on the vendor
//     the launcher picks, stated in summary.json);
//   - the recording is complete: per topic, run.mcap holds as many state, estimate, command and
//     measurement samples as the recording of the in-process run (read from the file, not from
//     what the launcher says);
//   - the truth is the in-process run's, bit for bit (lockstep: the vendors move the same samples).
// A Fast DDS monitor and recorder, created before a Cyclone writer's participant, used to be
// discovered by that writer only after a short run had ended: the monitor then heard no estimate
// and the recording lacked whole topics (docs/dds.md, "Matching is one-sided").
// Network rule: every participant on loopback (the default); each assignment its own domain.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "../support/shell.hpp"
#include "core/json_file.hpp"
#include "mcap/mcap_reader.hpp"

namespace {

namespace fs = std::filesystem;
using qvsim::core::Json;

constexpr double kDurationS = 20.0;
constexpr int kRunTimeoutS = 60;
constexpr std::array<const char*, 4> kServices = {"dynamics", "sensors", "estimator", "controller"};
/// Domains 116..131: one per assignment (free elsewhere in tests/ and bench/).
constexpr int kFirstDomain = 116;

struct RunResult final {
  int exit_code = -1;
  Json summary;  // null when the run wrote none
  fs::path dir;
};

RunResult qvsim_run(const std::string& label, const std::string& dds, int domain) {
  RunResult r;
  r.dir = fs::temp_directory_path() / ("qvsim_assignments_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  const std::string cmd = "timeout -k 5 " + std::to_string(kRunTimeoutS + 20) + " '" + QVSIM_BINARY + "' run '" +
                          QVSIM_SOURCE_DIR + "/scenarios/demo.yaml' --duration " + std::to_string(kDurationS) +
                          " --dds " + dds + " --domain " + std::to_string(domain) + " --out '" + r.dir.string() +
                          "' --timeout " + std::to_string(kRunTimeoutS) + " >'" + (r.dir / "log.txt").string() +
                          "' 2>&1";
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.summary = qvsim::core::read_json_file_if_present(r.dir / "summary.json").value_or(Json());
  return r;
}

/// Messages per topic in DIR/run.mcap (strict read: a damaged file fails the test).
std::map<std::string, std::size_t> recorded(const RunResult& r) {
  const qvsim::mcap::FileContents contents = qvsim::mcap::read_file(r.dir / "run.mcap");
  std::map<std::string, std::size_t> out;
  for (const qvsim::mcap::Message& m : contents.messages) {
    ++out[contents.channels.at(m.channel_id).topic];
  }
  return out;
}

/// The in-process run of the same scenario: the reference truth and recording.
const RunResult& reference() {
  static const RunResult run = [] {
    RunResult r = qvsim_run("inproc", "inproc", kFirstDomain);
    EXPECT_EQ(r.exit_code, 0) << qvsim::testing::see(r.dir / "log.txt");
    return r;
  }();
  return run;
}

/// Assignment i: bit s of i chooses service s's vendor (0 fastdds, 1 cyclone).
std::string assignment(int i) {
  std::string dds;
  for (std::size_t s = 0; s < kServices.size(); ++s) {
    dds += std::string(s ? "," : "") + kServices[s] + "=" + ((i >> s) & 1 ? "cyclone" : "fastdds");
  }
  return dds;
}

class VendorAssignment : public ::testing::TestWithParam<int> {};

TEST_P(VendorAssignment, ClosesTheLoopMatchesEveryEstimateRecordsEverythingAndMatchesInproc) {
  const RunResult& ref = reference();
  ASSERT_TRUE(ref.summary.is_object());
  const std::map<std::string, std::size_t> ref_topics = recorded(ref);
  const long estimates = ref.summary.at("estimates_matched").get<long>();
  ASSERT_EQ(estimates, std::lround(kDurationS / 0.1) + 1);  // demo: an estimate every 0.1 s, tick 0 included

  const std::string dds = assignment(GetParam());
  const RunResult r = qvsim_run("a" + std::to_string(GetParam()), dds, kFirstDomain + GetParam());
  ASSERT_EQ(r.exit_code, 0) << dds << "\n" << qvsim::testing::see(r.dir / "log.txt");
  ASSERT_TRUE(r.summary.is_object());
  EXPECT_TRUE(r.summary.at("complete").get<bool>());
  const int cyclone = __builtin_popcount(static_cast<unsigned>(GetParam()));
  EXPECT_EQ(r.summary.at("monitor_backend").get<std::string>(), cyclone > 2 ? "cyclone" : "fastdds");
  EXPECT_EQ(r.summary.at("estimates_matched").get<long>(), estimates) << dds << ": the monitor missed estimates";
  EXPECT_LT(r.summary.at("pointing_error_deg_final").get<double>(), 180.0);  // a number: the monitor heard the truth
  EXPECT_EQ(r.summary.at("truth_sha256").get<std::string>(), ref.summary.at("truth_sha256").get<std::string>()) << dds;
  EXPECT_EQ(r.summary.at("recording").at("lost").get<long>(), 0) << dds;

  const std::map<std::string, std::size_t> topics = recorded(r);
  for (const char* topic : {"qvsim/state", "qvsim/estimate", "qvsim/command", "qvsim/measurement/vector"}) {
    ASSERT_TRUE(ref_topics.contains(topic)) << topic;
    EXPECT_EQ(topics.contains(topic) ? topics.at(topic) : 0u, ref_topics.at(topic)) << dds << ": " << topic;
  }
  if (!HasFailure()) {
    fs::remove_all(r.dir);
  }
}

/// "dynamicsFastdds_sensorsCyclone_..." for assignment i.
std::string assignment_name(const ::testing::TestParamInfo<int>& param) {
  std::string name;
  for (std::size_t s = 0; s < kServices.size(); ++s) {
    name += std::string(s ? "_" : "") + kServices[s] + ((param.param >> s) & 1 ? "Cyclone" : "Fastdds");
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(All16, VendorAssignment, ::testing::Range(0, 16), assignment_name);

}  // namespace
