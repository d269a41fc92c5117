// `qvsim replay` of a split recording, run as the real binary over Fast DDS (loopback: run the
// tests in a network namespace, as tools/test.sh does): the test's own raw readers receive every
// recorded sample of every part exactly once, in the recorded order.
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../mcap/mcap_test_support.hpp"
#include "bus/bus.hpp"
#include "bus/cdr_codec.hpp"
#include "mcap/split_parts.hpp"

namespace qvsim {
namespace {

namespace fs = std::filesystem;

messages::Header header(std::uint64_t seq, const char* source) {
  messages::Header h;
  h.seq = seq;
  h.tick = seq;
  h.sim_time_s = 0.01 * static_cast<double>(seq);
  h.wall_time_ns = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(seq) * 10'000'000;
  h.source = source;
  return h;
}

/// A lockstep recording (every topic reliable, so that the replay's readers miss nothing) of
/// `states` truth samples and one event per 10 of them, split into parts of about 20 kB.
std::vector<fs::path> write_split_recording(const fs::path& file, std::uint64_t states) {
  mcap::WriterOptions o = mcap::test::fast_options(4000);
  o.split_size_bytes = 20'000;
  mcap::McapWriter w(file, o);
  w.write_metadata("qvsim.versions", {{"qos_set", "lockstep"}});
  const auto channel = [&](bus::TopicId id) {
    return w.add_channel(std::string(bus::topic_name(id)),
                         w.add_omgidl_schema(std::string(bus::type_name(id)), "// not read by the replay\n"));
  };
  const mcap::ChannelId state = channel(bus::TopicId::state);
  const mcap::ChannelId event = channel(bus::TopicId::event);
  for (std::uint64_t k = 1; k <= states; ++k) {
    messages::TruthState x;
    x.header = header(k, "dynamics");
    x.energy_J = static_cast<double>(k);
    const auto log = static_cast<std::uint64_t>(x.header.wall_time_ns) + 1000;
    w.write_message(state, static_cast<std::uint32_t>(k), log, log - 1000, bus::encode_cdr(x));
    if (k % 10 == 0) {
      messages::Event e;
      e.header = header(k / 10, "estimator");
      e.text = "event " + std::to_string(k / 10);
      w.write_message(event, static_cast<std::uint32_t>(k / 10), log + 1, log, bus::encode_cdr(e));
    }
  }
  w.close();
  return w.paths();
}

std::vector<std::uint64_t> one_to(std::uint64_t n) {
  std::vector<std::uint64_t> v(n);
  std::iota(v.begin(), v.end(), 1);
  return v;
}

TEST(QvsimReplay, PublishesEveryPartOfASplitRecordingOnceInOrder) {
  mcap::test::TempDir dir;
  const fs::path file = dir / "run.mcap";
  constexpr std::uint64_t kStates = 600;
  const std::vector<fs::path> parts = write_split_recording(file, kStates);
  ASSERT_GE(parts.size(), 3u);
  ASSERT_EQ(mcap::recording_parts(file), parts);

  bus::BusConfig config;
  config.backend = bus::BackendKind::fastdds;
  config.service = "replay_test";
  config.domain_id = 57;
  config.qos_set = bus::QosSet::lockstep;
  const bus::Bus bus(config);
  std::mutex mutex;
  std::vector<std::uint64_t> states, events;  // header.seq as received
  const auto collect = [&](std::vector<std::uint64_t>& into, auto decoded) {
    std::lock_guard lock(mutex);
    into.push_back(decoded ? decoded->header.seq : 0);
  };
  const bus::RawReader state_reader(bus.raw_reader(bus::TopicId::state, [&](std::span<const std::uint8_t> cdr) {
    collect(states, bus::decode_cdr<messages::TruthState>(cdr));
  }));
  const bus::RawReader event_reader(bus.raw_reader(bus::TopicId::event, [&](std::span<const std::uint8_t> cdr) {
    collect(events, bus::decode_cdr<messages::Event>(cdr));
  }));

  const fs::path log = dir / "replay.log";
  const std::string cmd = std::string("timeout 60 '") + QVSIM_BINARY + "' replay '" + file.string() +
                          "' --rate 0 --wait-readers 1 --dds fastdds --domain 57 >'" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  const mcap::Bytes log_bytes = mcap::test::read_bytes(log);
  const std::string output(log_bytes.begin(), log_bytes.end());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  EXPECT_NE(output.find("and " + std::to_string(parts.size() - 1) + " split parts after it"), std::string::npos)
      << output;

  // The replay waited for our readers and its reliable writers delivered before it left; what is
  // still in flight arrives within a moment (the deadline only bounds a failure).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard lock(mutex);
      if (states.size() >= kStates && events.size() >= kStates / 10) {
        break;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::lock_guard lock(mutex);
  EXPECT_EQ(states, one_to(kStates));
  EXPECT_EQ(events, one_to(kStates / 10));
}

}  // namespace
}  // namespace qvsim
