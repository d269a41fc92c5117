// report_data: a synthetic recording (report_test_support.hpp) read back with every message
// accounted for — kept, not decodable, invalid or on a foreign topic — plus its metadata; a cut
// file is an error in strict mode and its valid prefix in tolerant mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "report/data.hpp"
#include "../support/report_recordings.hpp"

namespace qvsim::report {
namespace {

using report_test::Synthetic;
using report_test::TempDir;

const ChannelTally& channel(const Recording& r, const std::string& topic) {
  for (const auto& [id, c] : r.channels) {
    if (c.topic == topic) {
      return c;
    }
  }
  throw std::runtime_error("no channel " + topic);
}

class ReportData : public ::testing::Test {
 protected:
  void SetUp() override {
    spec_.scenario_yaml = "seed: 1\n";
    report_test::write_synthetic(file_, spec_);
  }
  TempDir dir_;
  Synthetic spec_;
  std::filesystem::path file_ = dir_ / "run.mcap";
};

TEST_F(ReportData, EveryMessageIsKeptOrAccountedFor) {
  const Recording r = load_recording(file_, mcap::ReadMode::strict);
  EXPECT_TRUE(r.status.complete);
  ASSERT_TRUE(r.statistics.has_value());
  EXPECT_EQ(r.messages, r.statistics->message_count);
  EXPECT_GT(r.chunks, 1u);

  EXPECT_EQ(r.truth.size(), spec_.truth_count());
  EXPECT_EQ(r.estimates.size(), spec_.estimate_ticks() + 1);  // with the duplicate of one tick
  EXPECT_EQ(r.commands.size(), spec_.estimate_ticks());
  EXPECT_EQ(r.vectors.size(), 2 * spec_.measurement_ticks() + 1);
  EXPECT_EQ(r.events.size(), 3u);
  EXPECT_EQ(r.faults.size(), 1u);
  EXPECT_EQ(r.gyros.size(), 1u);
  EXPECT_TRUE(r.statuses.empty());

  const ChannelTally& gyro = channel(r, "qvsim/measurement/gyro");
  EXPECT_EQ(gyro.messages, 2u);
  EXPECT_EQ(gyro.kept, 1u);
  EXPECT_EQ(gyro.decode_failures, 1u);
  const ChannelTally& events = channel(r, "qvsim/event");
  EXPECT_EQ(events.messages, 4u);
  EXPECT_EQ(events.invalid, 1u);
  EXPECT_EQ(events.schema_name, "qvsim::Event");
  const ChannelTally& foreign = channel(r, "other/telemetry");
  EXPECT_FALSE(foreign.id.has_value());
  EXPECT_EQ(foreign.messages, 2u);
  EXPECT_EQ(foreign.kept + foreign.decode_failures + foreign.invalid, 0u);

  ASSERT_EQ(r.rejected_count, 2u);
  ASSERT_EQ(r.rejected.size(), 2u);
  const auto rejected = [&](const std::string& topic) {
    return std::find_if(r.rejected.begin(), r.rejected.end(), [&](const Rejected& x) { return x.topic == topic; });
  };
  ASSERT_NE(rejected("qvsim/measurement/gyro"), r.rejected.end());
  EXPECT_NE(rejected("qvsim/measurement/gyro")->reason.find("does not decode"), std::string::npos);
  ASSERT_NE(rejected("qvsim/event"), r.rejected.end());
  EXPECT_NE(rejected("qvsim/event")->reason.find("bad_text"), std::string::npos);

  // Each channel's latencies are the MCAP log − publish times: the state's are 1..n µs.
  const ChannelTally& state = channel(r, "qvsim/state");
  ASSERT_EQ(state.latency_ms.size(), spec_.truth_count());
  EXPECT_NEAR(*std::min_element(state.latency_ms.begin(), state.latency_ms.end()), 1e-3, 1e-12);
  EXPECT_NEAR(*std::max_element(state.latency_ms.begin(), state.latency_ms.end()),
              1e-3 * static_cast<double>(spec_.truth_count()), 1e-12);
  // A kept sample is the one that was written.
  EXPECT_EQ(r.truth[250].sample.header.tick, 250u);
  EXPECT_NEAR(physics::angle_between(r.truth[250].sample.q_BN, spec_.truth_q(250)), 0.0, 1e-12);

  EXPECT_EQ(r.scenario_yaml().value_or(""), "seed: 1\n");
  ASSERT_TRUE(r.metadata_named("qvsim.recorder").has_value());
  EXPECT_EQ(r.metadata_named("qvsim.recorder")->at("qvsim/state.lost"), "0");
  EXPECT_FALSE(r.metadata_named("qvsim.nothing").has_value());
}

TEST_F(ReportData, ProgressReachesTheEndOfTheFile) {
  std::uint64_t last = 0;
  std::uint64_t total = 0;
  load_recording(file_, mcap::ReadMode::strict, [&](std::uint64_t done, std::uint64_t size) {
    EXPECT_GE(done, last);
    last = done;
    total = size;
  });
  EXPECT_EQ(total, std::filesystem::file_size(file_));
  EXPECT_EQ(last, total);
}

TEST_F(ReportData, StrictModeRejectsACutFileWithTheOffset) {
  const auto size = std::filesystem::file_size(file_);
  const std::filesystem::path cut = dir_ / "cut.mcap";
  report_test::copy_prefix(file_, cut, size / 2);
  try {
    load_recording(cut, mcap::ReadMode::strict);
    FAIL() << "a cut file was accepted";
  } catch (const mcap::McapError& e) {
    EXPECT_LE(e.offset(), size / 2);
    EXPECT_FALSE(e.reason().empty());
  }
}

TEST_F(ReportData, TolerantModeKeepsTheValidPrefix) {
  const auto size = std::filesystem::file_size(file_);
  const std::filesystem::path cut = dir_ / "cut.mcap";
  report_test::copy_prefix(file_, cut, size / 2);
  const Recording r = load_recording(cut, mcap::ReadMode::tolerant);
  EXPECT_FALSE(r.status.complete);
  ASSERT_TRUE(r.status.stop.has_value());
  EXPECT_LE(r.status.valid_bytes, size / 2);
  EXPECT_GT(r.truth.size(), 0u);
  EXPECT_LT(r.truth.size(), spec_.truth_count());
  // Truth comes in tick order, so the prefix holds ticks 0..n−1 and nothing later.
  EXPECT_EQ(r.truth.back().sample.header.tick, r.truth.size() - 1);
  EXPECT_FALSE(r.statistics.has_value());
}

TEST(ReportDataFiles, NotMcapIsAnErrorInBothModes) {
  TempDir dir;
  const std::filesystem::path file = dir / "notes.mcap";
  {
    std::ofstream out(file);
    out << "this is not an MCAP file";
  }
  EXPECT_THROW(load_recording(file, mcap::ReadMode::strict), mcap::McapError);
  EXPECT_THROW(load_recording(file, mcap::ReadMode::tolerant), mcap::McapError);
  EXPECT_THROW(load_recording(dir / "missing.mcap", mcap::ReadMode::strict), std::system_error);
}

}  // namespace
}  // namespace qvsim::report
