// RecorderService on the in-process bus: what reaches the bus is in the file, decodable with the
// embedded layout; loss accounting is exact when samples are dropped on purpose (gaps in header.seq
// written with Writer::write_raw); metadata and schemas as docs/recording.md promises.
#include <gtest/gtest.h>

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "bus/cdr_codec.hpp"
#include "bus/idl_schema.hpp"
#include "mcap/mcap_reader.hpp"
#include "recorder/recorder_service.hpp"

namespace qvsim::services {
namespace {

namespace fs = std::filesystem;

std::shared_ptr<spdlog::logger> quiet_logger() {
  return std::make_shared<spdlog::logger>("recorder", std::make_shared<spdlog::sinks::null_sink_mt>());
}

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_recorder_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

bus::BusConfig inproc(std::uint32_t domain, std::string service, bus::QosSet set = bus::QosSet::lockstep) {
  bus::BusConfig c;
  c.backend = bus::BackendKind::inproc;
  c.domain_id = domain;
  c.service = std::move(service);
  c.qos_set = set;
  return c;
}

messages::TruthState state_at(std::uint64_t tick) {
  messages::TruthState s;
  s.header.tick = tick;
  s.header.sim_time_s = 0.1 * static_cast<double>(tick);
  s.q_BN = Eigen::Vector4d(0.0, 0.0, std::sin(0.01 * static_cast<double>(tick)), std::cos(0.01 * static_cast<double>(tick)));
  s.omega_BN_B = Eigen::Vector3d(0.0, 0.0, 0.2);
  s.energy_J = 0.04;
  return s;
}

struct Recorded final {
  RecorderSummary summary;
  mcap::FileContents file;
};

/// Starts a recorder, runs `publish`, stops the recorder and reads the file back (strict).
template <class Publish>
Recorded record(std::uint32_t domain, const fs::path& file, Publish publish, bus::QosSet set = bus::QosSet::lockstep,
                mcap::Compression compression = mcap::Compression::none) {
  const bus::Bus bus(inproc(domain, "recorder", set));
  RecorderOptions options;
  options.file = file;
  options.writer.compression = compression;
  options.scenario_path = "test.yaml";
  options.scenario_yaml = "seed: 7\n";
  options.drain_quiet = std::chrono::milliseconds(50);
  RecorderService recorder(bus, quiet_logger(), options);
  std::stop_source stop;
  RecorderSummary summary;
  std::jthread thread([&] { summary = recorder.run(stop.get_token()); });
  publish();
  stop.request_stop();
  thread.join();
  return Recorded{summary, mcap::read_file(file, mcap::ReadMode::strict)};
}

TEST(RecorderService, EverySampleIsInTheFileAndDecodes) {
  const fs::path file = temp_file("all.mcap");
  std::vector<messages::TruthState> sent;
  std::vector<std::int64_t> stamps;
  const Recorded r = record(1, file, [&] {
    const bus::Bus bus(inproc(1, "dynamics"));
    auto writer = bus.writer<messages::TruthState>();
    auto events = bus.writer<messages::Event>();
    for (std::uint64_t k = 0; k < 50; ++k) {
      ASSERT_TRUE(writer.write(state_at(k)));
    }
    messages::Event e;
    e.text = "run complete";
    e.header.sim_time_s = 5.0;
    ASSERT_TRUE(events.write(e));
  });
  ASSERT_TRUE(r.summary.ok) << r.summary.error;
  EXPECT_TRUE(r.file.status.complete);

  // Schemas and channels: one per topic, omgidl with the whole IDL, cdr messages.
  ASSERT_EQ(r.file.channels.size(), bus::kTopicCount);
  for (const auto& [id, channel] : r.file.channels) {
    const auto topic = bus::topic_from_name(channel.topic);
    ASSERT_TRUE(topic.has_value()) << channel.topic;
    EXPECT_EQ(channel.message_encoding, "cdr");
    const mcap::Schema& schema = r.file.schemas.at(channel.schema_id);
    EXPECT_EQ(schema.encoding, "omgidl");
    EXPECT_EQ(schema.name, bus::type_name(*topic));
    EXPECT_EQ(std::string(schema.data.begin(), schema.data.end()), bus::idl_schema_text());
  }

  std::map<std::string, std::vector<const mcap::Message*>> by_topic;
  for (const mcap::Message& m : r.file.messages) {
    by_topic[r.file.channels.at(m.channel_id).topic].push_back(&m);
  }
  ASSERT_EQ(by_topic["qvsim/state"].size(), 50u);
  ASSERT_EQ(by_topic["qvsim/event"].size(), 1u);
  for (std::size_t k = 0; k < 50; ++k) {
    const mcap::Message& m = *by_topic["qvsim/state"][k];
    const auto s = bus::decode_cdr<messages::TruthState>(m.data);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->header.tick, k);
    EXPECT_EQ(s->header.seq, k + 1);
    EXPECT_EQ(m.sequence, k + 1);
    EXPECT_EQ(m.publish_time_ns, static_cast<std::uint64_t>(s->header.wall_time_ns));
    EXPECT_GE(m.log_time_ns, m.publish_time_ns);
    EXPECT_EQ(s->q_BN, state_at(k).q_BN);
  }
  EXPECT_EQ(r.summary.topics.at("qvsim/state").messages, 50u);
  EXPECT_EQ(r.summary.topics.at("qvsim/state").lost, 0u);
  EXPECT_EQ(r.summary.topics.at("qvsim/state").writers, 1u);
  EXPECT_EQ(r.summary.lost, 0u);

  std::map<std::string, mcap::KeyValues> metadata;
  for (const auto& m : r.file.metadata) {
    metadata[m.name] = m.metadata;
  }
  EXPECT_EQ(metadata["qvsim.scenario"]["yaml"], "seed: 7\n");
  EXPECT_EQ(metadata["qvsim.versions"]["fastdds"], "2.9.1");
  EXPECT_EQ(metadata["qvsim.versions"]["cyclonedds"], "0.10.2");
  EXPECT_NE(metadata["qvsim.recorder"]["qvsim/state"].find("messages=50 lost=0"), std::string::npos);
}

// Compressed as asked: every chunk of the file, and the samples the same as uncompressed.
TEST(RecorderService, CompressesEachChunkAsAsked) {
  for (const mcap::Compression c : {mcap::Compression::zstd, mcap::Compression::lz4}) {
    const std::string name(mcap::compression_name(c));
    const fs::path file = temp_file(name + ".mcap");
    const Recorded r = record(
        9, file,
        [&] {
          const bus::Bus bus(inproc(9, "dynamics"));
          auto writer = bus.writer<messages::TruthState>();
          for (std::uint64_t k = 0; k < 300; ++k) {
            ASSERT_TRUE(writer.write(state_at(k)));
          }
        },
        bus::QosSet::lockstep, c);
    ASSERT_TRUE(r.summary.ok) << r.summary.error;
    const mcap::Summary summary = mcap::McapReader(file).read_summary().value();
    ASSERT_FALSE(summary.chunk_indexes.empty());
    for (const mcap::ChunkIndex& ci : summary.chunk_indexes) {
      EXPECT_EQ(ci.compression, name);
      EXPECT_LT(ci.compressed_size, ci.uncompressed_size);
    }
    std::uint64_t tick = 0;
    for (const mcap::Message& m : r.file.messages) {
      if (r.file.channels.at(m.channel_id).topic == "qvsim/state") {
        const auto s = bus::decode_cdr<messages::TruthState>(m.data);
        ASSERT_TRUE(s.has_value());
        EXPECT_EQ(s->header.tick, tick);
        EXPECT_EQ(s->q_BN, state_at(tick).q_BN);
        ++tick;
      }
    }
    EXPECT_EQ(tick, 300u) << name;
    EXPECT_EQ(r.summary.lost, 0u);
  }
}

/// seqs 1..30 with 4, 10..14 and 29 dropped, then 12 arrives late and 7 twice.
void publish_with_gaps(std::uint32_t domain) {
  const bus::Bus bus(inproc(domain, "sensors"));
  auto writer = bus.writer<messages::TruthState>();
  std::vector<std::uint64_t> seqs;
  for (std::uint64_t s = 1; s <= 30; ++s) {
    if (s != 4 && (s < 10 || s > 14) && s != 29) {
      seqs.push_back(s);
    }
  }
  seqs.push_back(12);
  seqs.push_back(7);
  for (const std::uint64_t s : seqs) {
    messages::TruthState x = state_at(s);
    x.header.seq = s;
    x.header.source = "sensors";
    x.header.wall_time_ns = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(s);
    ASSERT_TRUE(writer.write_raw(x));
  }
}

TEST(RecorderService, LossAccountingIsExactWhenSamplesAreDroppedOnPurpose) {
  // Lockstep QoS: qvsim/state is reliable keep_all, so every gap is a loss.
  const Recorded r = record(2, temp_file("loss.mcap"), [] { publish_with_gaps(2); });
  ASSERT_TRUE(r.summary.ok);
  const TopicRecord& t = r.summary.topics.at("qvsim/state");
  EXPECT_EQ(t.messages, 30u - 7u + 2u);  // what crossed the bus, duplicate included
  EXPECT_EQ(t.lost, 6u);                 // 4, 10, 11, 13, 14, 29
  EXPECT_EQ(t.missing_allowed, 0u);
  EXPECT_EQ(t.late, 1u);
  EXPECT_EQ(t.duplicates, 1u);
  EXPECT_EQ(r.summary.lost, 6u);
  EXPECT_EQ(r.file.messages.size(), t.messages);
}

TEST(RecorderService, GapsThatTheTopicsQosAllowsAreCountedApart) {
  // Real-time QoS: qvsim/state is best effort keep_last 1, which does not promise every sample.
  const Recorded r = record(4, temp_file("allowed.mcap"), [] { publish_with_gaps(4); }, bus::QosSet::realtime);
  const TopicRecord& t = r.summary.topics.at("qvsim/state");
  EXPECT_EQ(t.lost, 0u);
  EXPECT_EQ(t.missing_allowed, 6u);
  EXPECT_EQ(r.summary.lost, 0u);
  EXPECT_EQ(r.summary.missing_allowed, 6u);
}

TEST(RecorderService, TracksABoundedNumberOfSourcesPerTopicAndStillRecordsTheRest) {
  // A participant on an open bus claiming ever new source names must not grow the trackers: 100
  // sources with 3 samples each (seq 2 missing in every one).
  constexpr std::uint32_t kSources = 100;
  const Recorded r = record(5, temp_file("sources.mcap"), [] {
    const bus::Bus bus(inproc(5, "intruder"));
    auto writer = bus.writer<messages::TruthState>();
    for (std::uint32_t i = 0; i < kSources; ++i) {
      for (const std::uint64_t seq : {1, 3, 4}) {
        messages::TruthState x = state_at(seq);
        x.header.seq = seq;
        x.header.source = "src" + std::to_string(i);
        ASSERT_TRUE(writer.write_raw(x));
      }
    }
  });
  ASSERT_TRUE(r.summary.ok);
  const TopicRecord& t = r.summary.topics.at("qvsim/state");
  constexpr std::uint32_t kTracked = RecorderService::kMaxTrackedWriters;
  static_assert(kTracked < kSources);
  EXPECT_EQ(t.messages, 3u * kSources);  // every sample is in the file
  EXPECT_EQ(r.file.messages.size(), 3u * kSources);
  EXPECT_EQ(t.writers, kTracked);
  EXPECT_EQ(r.summary.writers.size(), kTracked);
  EXPECT_EQ(t.untracked, 3u * (kSources - kTracked));
  EXPECT_EQ(t.lost, kTracked);  // seq 2 of each tracked source
}

TEST(RecorderService, FlushesChunksWhileTrafficStops) {
  const fs::path file = temp_file("idle.mcap");
  const bus::Bus bus(inproc(3, "recorder"));
  RecorderOptions options;
  options.file = file;
  options.writer.flush_period = std::chrono::milliseconds(200);
  RecorderService recorder(bus, quiet_logger(), options);
  std::stop_source stop;
  std::jthread thread([&] { (void)recorder.run(stop.get_token()); });
  {
    const bus::Bus pub(inproc(3, "dynamics"));
    auto writer = pub.writer<messages::TruthState>();
    ASSERT_TRUE(writer.write(state_at(0)));
  }
  // No more traffic: the chunk must still reach the file, after flush_period and the wake period;
  // wait for it with a generous bound, as a loaded machine may run the recorder's timer late.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  mcap::FileContents prefix = mcap::read_file(file, mcap::ReadMode::tolerant);
  while (prefix.messages.empty() && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    prefix = mcap::read_file(file, mcap::ReadMode::tolerant);
  }
  EXPECT_EQ(prefix.messages.size(), 1u);
  stop.request_stop();
}

}  // namespace
}  // namespace qvsim::services
