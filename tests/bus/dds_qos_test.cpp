// The QoS table in action across both vendors: a reliable keep-all command stream arrives
// complete and in order, lockstep makes the state stream lossless too, deadlines and liveliness
// are monitored where the vendor offers it. Every participant is loopback-bound; each test has
// its own domain id.
#include <chrono>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "support/dds_fixture.hpp"
#include "support/samples.hpp"

namespace qvsim::bus {
namespace {

using namespace std::chrono_literals;
using testing::valid_sample;

struct Direction {
  BackendKind from;
  BackendKind to;
  std::uint32_t index;
};

std::string name(const ::testing::TestParamInfo<Direction>& info) {
  return std::string(backend_name(info.param.from)) + "_to_" + std::string(backend_name(info.param.to));
}

const Direction kAllDirections[] = {{BackendKind::fastdds, BackendKind::cyclone, 0},
                                    {BackendKind::cyclone, BackendKind::fastdds, 1},
                                    {BackendKind::fastdds, BackendKind::fastdds, 2},
                                    {BackendKind::cyclone, BackendKind::cyclone, 3}};

/// Writes n samples through write() (stamped seq 1..n, tick i), waits until the reader has
/// acknowledged them, and checks the reader got exactly those, in order.
template <class T>
void expect_complete_stream(const BusConfig& writer_config, const BusConfig& reader_config, std::size_t n) {
  const Bus out(writer_config);
  const Bus in(reader_config);
  auto reader = in.reader<T>();
  auto writer = out.writer<T>();
  ASSERT_TRUE(writer.wait_for_readers(1, testing::kMatchTimeout));
  ASSERT_TRUE(reader.wait_for_writers(1, testing::kMatchTimeout));
  for (std::size_t i = 0; i < n; ++i) {
    T sample = valid_sample<T>(i);
    sample.header.tick = i;
    if constexpr (std::is_same_v<T, messages::ActuatorCommand>) {
      sample.apply_tick = i + 1;
    }
    ASSERT_TRUE(writer.write(sample)) << "write " << i;
  }
  // Writer::wait_acknowledged (the dynamics' flush at a fault hold): true once the reader has
  // acknowledged every sample, which it then holds.
  EXPECT_TRUE(writer.wait_acknowledged(10000ms));
  const std::vector<T> got = testing::collect(reader, n, 10000ms);
  ASSERT_EQ(got.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(got[i].header.seq, i + 1);
    EXPECT_EQ(got[i].header.tick, i);
  }
  std::this_thread::sleep_for(50ms);
  EXPECT_TRUE(reader.take().empty());  // no duplicates
  const ReaderStats stats = reader.stats();
  EXPECT_EQ(stats.accepted, n);
  EXPECT_EQ(stats.rejected_total(), 0u);
  EXPECT_EQ(stats.queue_overflow, 0u);
  EXPECT_EQ(writer.stats().published, n);
}

class DdsQos : public ::testing::TestWithParam<Direction> {};
INSTANTIATE_TEST_SUITE_P(Directions, DdsQos, ::testing::ValuesIn(kAllDirections), name);

TEST_P(DdsQos, ReliableKeepAllCommandStreamArrivesComplete) {
  const Direction d = GetParam();
  const std::uint32_t domain = 50 + d.index;
  expect_complete_stream<messages::ActuatorCommand>(testing::dds_config(d.from, domain, "controller"),
                                                    testing::dds_config(d.to, domain, "dynamics"), 500);
}

TEST_P(DdsQos, LockstepStateStreamArrivesComplete) {
  const Direction d = GetParam();
  const std::uint32_t domain = 54 + d.index;
  BusConfig writer = testing::dds_config(d.from, domain, "dynamics");
  BusConfig reader = testing::dds_config(d.to, domain, "sensors");
  writer.qos_set = reader.qos_set = QosSet::lockstep;
  expect_complete_stream<messages::TruthState>(writer, reader, 500);
}

/// The shipped table with the lockstep state's max_samples at 5: a late joiner's share is small.
std::string small_durable_state_qos_file() {
  std::string text(built_in_qos_yaml());
  const std::string from = "    qvsim/state:\n      {reliability: reliable, history: keep_all, max_samples: 1000,";
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "the lockstep state entry moved";
  if (at != std::string::npos) {
    text.replace(at, from.size(), "    qvsim/state:\n      {reliability: reliable, history: keep_all, max_samples: 5,");
  }
  const std::string path = ::testing::TempDir() + "qvsim_qos_small_durable_" +
                           std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

/// A Cyclone lockstep writer keeps the newest max_samples for a reader that joins later (its
/// durability service is keep-last of the topic's capacity), and keeps writing past them with no
/// reader: before, a keep-all durability service kept every sample of a run (docs/dds.md).
TEST(DdsQosDurability, CycloneLateJoinerGetsTheNewestMaxSamples) {
  for (const BackendKind to : {BackendKind::cyclone, BackendKind::fastdds}) {
    const std::uint32_t domain = to == BackendKind::cyclone ? 66 : 67;
    BusConfig writer_config = testing::dds_config(BackendKind::cyclone, domain, "dynamics");
    BusConfig reader_config = testing::dds_config(to, domain, "sensors");
    writer_config.qos_set = reader_config.qos_set = QosSet::lockstep;
    writer_config.qos_file = reader_config.qos_file = small_durable_state_qos_file();
    const Bus out(writer_config);
    auto writer = out.writer<messages::TruthState>();
    for (std::uint64_t k = 0; k < 8; ++k) {
      messages::TruthState s = valid_sample<messages::TruthState>(k);
      s.header.tick = k;
      ASSERT_TRUE(writer.write(s)) << "write of tick " << k << " with no reader";
    }
    const Bus in(reader_config);
    auto reader = in.reader<messages::TruthState>();
    const std::vector<messages::TruthState> got = testing::collect(reader, 5, 10000ms);
    ASSERT_EQ(got.size(), 5u) << backend_name(to);
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].header.tick, 3 + i) << backend_name(to);
    }
    std::this_thread::sleep_for(200ms);
    EXPECT_TRUE(reader.take().empty()) << backend_name(to) << ": more than the newest 5";
  }
}

/// The shipped table with short deadlines and leases, so the monitors fire within a test.
std::string fast_monitor_qos_file() {
  std::string text(built_in_qos_yaml());
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"deadline_ms: 1000", "deadline_ms: 50"},
        std::pair<std::string, std::string>{"liveliness_lease_ms: 3000", "liveliness_lease_ms: 300"}}) {
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
      text.replace(at, from.size(), to);
    }
  }
  const std::string path = ::testing::TempDir() + "qvsim_qos_fast_monitors_" +
                           std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

TEST_P(DdsQos, MissedEstimateDeadlinesAreCountedOnBothEnds) {
  const Direction d = GetParam();
  const std::uint32_t domain = 58 + d.index;
  BusConfig writer_config = testing::dds_config(d.from, domain, "estimator");
  BusConfig reader_config = testing::dds_config(d.to, domain, "controller");
  writer_config.qos_file = reader_config.qos_file = fast_monitor_qos_file();
  const Bus out(writer_config);
  const Bus in(reader_config);
  ASSERT_EQ(in.qos()[TopicId::estimate].deadline, 50ms);
  auto reader = in.reader<messages::AttitudeEstimate>();
  auto writer = out.writer<messages::AttitudeEstimate>();
  ASSERT_TRUE(writer.wait_for_readers(1, testing::kMatchTimeout));
  ASSERT_TRUE(reader.wait_for_writers(1, testing::kMatchTimeout));
  // A deadline monitor counts a miss per period without a sample, so every count is bounded by
  // the periods that fit into the gaps the test measures around its writes (a loaded machine
  // stretches them), plus one for a period already running. The bound counts periods of 40 ms,
  // a quarter short: Fast DDS re-arms its timer with the rest of the period truncated to whole
  // ms and read a moment after the miss, so its misses come every 49 ms or less (4 within
  // 200 ms, measured). On an idle machine writes every ~10 ms leave no room for a miss; the
  // silence must then bring misses on both ends, and the test waits for them instead of
  // assuming how many a fixed sleep brings.
  using Clock = std::chrono::steady_clock;
  const auto periods = [](Clock::duration gap) { return static_cast<std::uint64_t>(gap / 40ms); };
  std::uint64_t gap_periods = 0;  // from each write to the next sample's arrival
  Clock::time_point last_write;
  for (int i = 0; i < 5; ++i) {  // on time: every 10 ms (keep_last 1, so take each one)
    const Clock::time_point write_from = Clock::now();
    ASSERT_TRUE(writer.write(valid_sample<messages::AttitudeEstimate>(1)));
    ASSERT_EQ(testing::collect(reader, 1, 2000ms).size(), 1u);
    if (i > 0) {
      gap_periods += periods(Clock::now() - last_write);
    }
    last_write = write_from;
    std::this_thread::sleep_for(10ms);
  }
  const auto misses_bound = [&](Clock::time_point by) { return 1 + gap_periods + periods(by - last_write); };
  const std::uint64_t reader_misses_on_time = reader.stats().deadline_missed;
  const std::uint64_t writer_misses_on_time = writer.stats().deadline_missed;
  EXPECT_LE(reader_misses_on_time, misses_bound(Clock::now()));
  EXPECT_LE(writer_misses_on_time, misses_bound(Clock::now()));

  // Silence: at least 400 ms of it (about 8 periods, long enough for the upper bound to catch a
  // monitor that counts too often) and at least 4 more misses on each end, within a generous bound.
  const Clock::time_point give_up = Clock::now() + 10s;
  while ((Clock::now() - last_write < 400ms || reader.stats().deadline_missed < reader_misses_on_time + 4 ||
          writer.stats().deadline_missed < writer_misses_on_time + 4) &&
         Clock::now() < give_up) {
    std::this_thread::sleep_for(5ms);
  }
  const ReaderStats r = reader.stats();
  const WriterStats w = writer.stats();
  const Clock::time_point silent_by = Clock::now();
  EXPECT_GE(r.deadline_missed, reader_misses_on_time + 4);
  EXPECT_GE(w.deadline_missed, writer_misses_on_time + 4);
  EXPECT_LE(r.deadline_missed, misses_bound(silent_by));
  EXPECT_LE(w.deadline_missed, misses_bound(silent_by));
}

TEST_P(DdsQos, StatusWriterLivelinessIsMonitored) {
  const Direction d = GetParam();
  const std::uint32_t domain = 62 + d.index;
  BusConfig writer_config = testing::dds_config(d.from, domain, "sensors");
  BusConfig reader_config = testing::dds_config(d.to, domain, "supervisor");
  writer_config.qos_file = reader_config.qos_file = fast_monitor_qos_file();
  const Bus in(reader_config);
  auto reader = in.reader<messages::ServiceStatus>();
  std::uint64_t changes_while_alive = 0;
  {
    const Bus out(writer_config);
    auto writer = out.writer<messages::ServiceStatus>();
    ASSERT_TRUE(writer.wait_for_readers(1, testing::kMatchTimeout));
    ASSERT_TRUE(writer.write(valid_sample<messages::ServiceStatus>(1)));
    ASSERT_EQ(testing::collect(reader, 1, 2000ms).size(), 1u);
    // Both vendors update the status that writers_alive reads before they call the listener that
    // counts liveliness_changes: wait for both events, not for the first one seen.
    const auto alive_by = std::chrono::steady_clock::now() + 2s;
    while ((reader.stats().writers_alive < 1 || reader.stats().liveliness_changes < 1) &&
           std::chrono::steady_clock::now() < alive_by) {
      std::this_thread::sleep_for(5ms);
    }
    EXPECT_EQ(reader.stats().writers_alive, 1);
    changes_while_alive = reader.stats().liveliness_changes;
    EXPECT_GE(changes_while_alive, 1u);
  }  // the writer and its participant go away
  const auto gone_by = std::chrono::steady_clock::now() + 3s;
  while ((reader.stats().writers_alive > 0 || reader.stats().liveliness_changes <= changes_while_alive) &&
         std::chrono::steady_clock::now() < gone_by) {
    std::this_thread::sleep_for(5ms);
  }
  const ReaderStats r = reader.stats();
  EXPECT_EQ(r.writers_alive, 0);
  EXPECT_GT(r.liveliness_changes, changes_while_alive);
}

}  // namespace
}  // namespace qvsim::bus
