// The in-process backend end to end through the typed API: every topic round-trips with every
// field equal, writers stamp headers, readers keep their QoS depth, transient_local replays, and
// callback mode delivers on the writer's thread.
#include "bus/inproc/inproc_backend.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

#include <gtest/gtest.h>

#include "bus/bus.hpp"
#include "support/samples.hpp"

namespace qvsim::bus {
namespace {

using namespace std::chrono_literals;
using testing::same;
using testing::valid_sample;

BusConfig inproc(std::uint32_t domain, std::string service = "test") {
  BusConfig config;
  config.backend = BackendKind::inproc;
  config.domain_id = domain;
  config.service = std::move(service);
  return config;
}

template <class T>
class InprocRoundTrip : public ::testing::Test {};
TYPED_TEST_SUITE(InprocRoundTrip, testing::AllTopicTypes);

TYPED_TEST(InprocRoundTrip, EveryFieldArrivesUnchanged) {
  using T = TypeParam;
  const Bus writer_bus(inproc(180 + index_of(TopicOf<T>::id), "writer"));
  const Bus reader_bus(inproc(180 + index_of(TopicOf<T>::id), "reader"));
  auto reader = reader_bus.reader<T>();
  auto writer = writer_bus.writer<T>();
  EXPECT_EQ(writer.stats().matched_readers, 1u);
  EXPECT_EQ(reader.stats().matched_writers, 1u);

  const T sent = valid_sample<T>(3);
  ASSERT_TRUE(writer.write_raw(sent));
  ASSERT_TRUE(reader.wait(0ms));  // synchronous delivery: already there
  const std::vector<T> got = reader.take();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(same(got[0], sent));
  EXPECT_EQ(reader.stats().accepted, 1u);
  EXPECT_EQ(writer.stats().published, 1u);
}

TYPED_TEST(InprocRoundTrip, OtherDomainsSeeNothing) {
  using T = TypeParam;
  const Bus a(inproc(190));
  const Bus b(inproc(191));
  auto reader = b.reader<T>();
  auto writer = a.writer<T>();
  EXPECT_EQ(writer.stats().matched_readers, 0u);
  ASSERT_TRUE(writer.write_raw(valid_sample<T>(1)));
  EXPECT_FALSE(reader.wait(1ms));
}

TEST(InprocBackend, WriteStampsTheHeader) {
  const Bus bus(inproc(200, "controller"));
  auto reader = bus.reader<messages::ActuatorCommand>();
  auto writer = bus.writer<messages::ActuatorCommand>();
  messages::ActuatorCommand c = valid_sample<messages::ActuatorCommand>(1);
  c.header.seq = 0;  // stamped by the writer
  c.header.source.clear();
  c.header.wall_time_ns = 0;
  const auto before = std::chrono::system_clock::now();
  ASSERT_TRUE(writer.write(c));
  ASSERT_TRUE(writer.write(c));
  const auto after = std::chrono::system_clock::now();
  const std::vector<messages::ActuatorCommand> got = reader.take();
  ASSERT_EQ(got.size(), 2u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].header.seq, i + 1);
    EXPECT_EQ(got[i].header.source, "controller");
    EXPECT_GE(got[i].header.wall_time_ns,
              std::chrono::duration_cast<std::chrono::nanoseconds>(before.time_since_epoch()).count());
    EXPECT_LE(got[i].header.wall_time_ns,
              std::chrono::duration_cast<std::chrono::nanoseconds>(after.time_since_epoch()).count());
    EXPECT_EQ(got[i].header.tick, c.header.tick);  // the caller's fields stay
    EXPECT_EQ(got[i].apply_tick, c.apply_tick);
  }
}

TEST(InprocBackend, WriteRefusesAnInvalidSampleAndKeepsTheSequenceGapless) {
  const Bus bus(inproc(201));
  auto reader = bus.reader<messages::TruthState>();
  auto writer = bus.writer<messages::TruthState>();
  messages::TruthState bad = valid_sample<messages::TruthState>(1);
  bad.omega_BN_B.x() = std::nan("");
  EXPECT_FALSE(writer.write(bad));
  EXPECT_TRUE(writer.write(valid_sample<messages::TruthState>(2)));
  const WriterStats stats = writer.stats();
  EXPECT_EQ(stats.refused[static_cast<std::size_t>(messages::Reason::non_finite)], 1u);
  EXPECT_EQ(stats.refused_total(), 1u);
  EXPECT_EQ(stats.published, 1u);
  const auto got = reader.take();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].header.seq, 1u);  // the refused sample used no sequence number
  EXPECT_EQ(reader.stats().rejected_total(), 0u);
}

TEST(InprocBackend, KeepLastDropsTheOldestAndCountsIt) {
  // realtime: qvsim/measurement/gyro is keep_last 16.
  const Bus bus(inproc(202));
  ASSERT_EQ(bus.qos()[TopicId::gyro_measurement].depth, 16);
  auto reader = bus.reader<messages::GyroMeasurement>();
  auto writer = bus.writer<messages::GyroMeasurement>();
  for (std::uint64_t i = 1; i <= 20; ++i) {
    auto m = valid_sample<messages::GyroMeasurement>(i);
    m.header.seq = i;
    ASSERT_TRUE(writer.write_raw(m));
  }
  const auto got = reader.take();
  ASSERT_EQ(got.size(), 16u);
  EXPECT_EQ(got.front().header.seq, 5u);
  EXPECT_EQ(got.back().header.seq, 20u);
  EXPECT_EQ(reader.stats().queue_overflow, 4u);
  EXPECT_EQ(reader.stats().accepted, 20u);
}

TEST(InprocBackend, KeepAllKeepsEverythingUpToItsLimit) {
  const Bus bus(inproc(203));
  const std::int32_t limit = bus.qos()[TopicId::fault].max_samples;
  ASSERT_EQ(bus.qos()[TopicId::fault].history, History::keep_all);
  auto reader = bus.reader<messages::FaultCommand>();
  auto writer = bus.writer<messages::FaultCommand>();
  for (std::int32_t i = 0; i < limit + 3; ++i) {
    auto f = valid_sample<messages::FaultCommand>(1);
    f.fault_id = static_cast<std::uint64_t>(i);
    ASSERT_TRUE(writer.write_raw(f));
  }
  const auto got = reader.take();
  ASSERT_EQ(got.size(), static_cast<std::size_t>(limit));
  EXPECT_EQ(got.back().fault_id, static_cast<std::uint64_t>(limit - 1));  // the newest were dropped
  EXPECT_EQ(reader.stats().queue_overflow, 3u);
}

// A service restarted into a lockstep run (--rejoin-tick) joins late: the durable truth history
// (keep-all, up to max_samples) reaches it before the loop moves on. Queued, that history fills
// the keep-all queue and the overflow drops the newest sample, the rejoin tick's own truth: the
// restarted sensors then had nothing to sample and the estimator's barrier timed out (1 of 8
// Cyclone campaign runs). With from_tick the history is skipped before the queue.
TEST(InprocBackend, ARejoiningReaderSkipsTheDurableHistoryBeforeItsTick) {
  BusConfig config = inproc(205);
  config.qos_set = QosSet::lockstep;
  const Bus bus(config);
  const TopicQos& qos = bus.qos()[TopicId::state];
  ASSERT_EQ(qos.history, History::keep_all);
  ASSERT_EQ(qos.durability, Durability::transient_local);
  const auto limit = static_cast<std::uint64_t>(qos.max_samples);
  auto writer = bus.writer<messages::TruthState>();
  const auto truth_at = [](std::uint64_t tick) {
    auto t = valid_sample<messages::TruthState>(tick);
    t.header.tick = tick;
    t.header.sim_time_s = 0.01 * static_cast<double>(tick);
    return t;
  };
  for (std::uint64_t k = 1; k <= limit; ++k) {  // the history before the rejoin tick
    ASSERT_TRUE(writer.write_raw(truth_at(k)));
  }
  const std::uint64_t rejoin = limit + 1;
  auto queued = bus.reader<messages::TruthState>();
  auto rejoining = bus.reader<messages::TruthState>({.on_sample = {}, .on_reject = {}, .from_tick = rejoin});
  ASSERT_TRUE(writer.write_raw(truth_at(rejoin)));

  const auto got = rejoining.take();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got.front().header.tick, rejoin);
  EXPECT_EQ(rejoining.stats().history_skipped, limit);
  EXPECT_EQ(rejoining.stats().accepted, 1u);
  EXPECT_EQ(rejoining.stats().queue_overflow, 0u);
  // Without from_tick: the whole history queued, and the rejoin tick's truth lost.
  const auto all = queued.take();
  ASSERT_EQ(all.size(), limit);
  EXPECT_EQ(all.back().header.tick, limit);
  EXPECT_EQ(queued.stats().queue_overflow, 1u);
}

TEST(InprocBackend, TransientLocalReplaysTheLastStatusToALateReader) {
  const Bus bus(inproc(204));
  ASSERT_EQ(bus.qos()[TopicId::status].durability, Durability::transient_local);
  ASSERT_EQ(bus.qos()[TopicId::event].durability, Durability::volatile_only);
  auto status_writer = bus.writer<messages::ServiceStatus>();
  auto event_writer = bus.writer<messages::Event>();
  for (std::uint64_t i = 1; i <= 3; ++i) {
    ASSERT_TRUE(status_writer.write_raw(valid_sample<messages::ServiceStatus>(i)));
    ASSERT_TRUE(event_writer.write_raw(valid_sample<messages::Event>(i)));
  }
  auto status_reader = bus.reader<messages::ServiceStatus>();
  auto event_reader = bus.reader<messages::Event>();
  const auto status = status_reader.take();
  ASSERT_EQ(status.size(), 1u);  // depth 1: the last one
  EXPECT_TRUE(same(status[0], valid_sample<messages::ServiceStatus>(3)));
  EXPECT_TRUE(event_reader.take().empty());
}

TEST(InprocBackend, CallbackRunsOnTheWritersThreadAndMayPublish) {
  const Bus bus(inproc(205));
  auto estimates = bus.writer<messages::AttitudeEstimate>();
  auto estimate_reader = bus.reader<messages::AttitudeEstimate>();
  const std::thread::id writer_thread = std::this_thread::get_id();
  std::thread::id callback_thread;
  ReaderOptions<messages::TruthState> options;
  options.on_sample = [&](const messages::TruthState& s) {
    callback_thread = std::this_thread::get_id();
    auto e = valid_sample<messages::AttitudeEstimate>(1);
    e.q_BN = s.q_BN;
    estimates.write_raw(e);  // publishing from inside a delivery
  };
  auto state_reader = bus.reader<messages::TruthState>(options);
  auto state_writer = bus.writer<messages::TruthState>();
  const auto state = valid_sample<messages::TruthState>(4);
  ASSERT_TRUE(state_writer.write_raw(state));
  EXPECT_EQ(callback_thread, writer_thread);
  EXPECT_TRUE(state_reader.take().empty());  // callback mode queues nothing
  const auto got = estimate_reader.take();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].q_BN.coeffs() == state.q_BN.coeffs());
}

TEST(InprocBackend, AReaderGoneStopsCountingAsAMatch) {
  const Bus bus(inproc(206));
  auto writer = bus.writer<messages::Event>();
  {
    auto reader = bus.reader<messages::Event>();
    EXPECT_EQ(writer.stats().matched_readers, 1u);
  }
  EXPECT_EQ(writer.stats().matched_readers, 0u);
  EXPECT_TRUE(writer.write_raw(valid_sample<messages::Event>(1)));
}

TEST(InprocBackend, EndpointsOutliveTheirBus) {
  std::optional<Writer<messages::Event>> writer;
  std::optional<Reader<messages::Event>> reader;
  {
    const Bus bus(inproc(207));
    writer.emplace(bus.writer<messages::Event>());
    reader.emplace(bus.reader<messages::Event>());
  }
  ASSERT_TRUE(writer->write_raw(valid_sample<messages::Event>(1)));
  EXPECT_EQ(reader->take().size(), 1u);
}

TEST(InprocBackend, WaitTimesOut) {
  const Bus bus(inproc(208));
  auto reader = bus.reader<messages::Event>();
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(reader.wait(30ms));
  EXPECT_GE(std::chrono::steady_clock::now() - start, 30ms);
}

}  // namespace
}  // namespace qvsim::bus
