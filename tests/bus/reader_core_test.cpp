// Every reader validates what it takes: invalid samples injected on each topic are rejected,
// counted by reason, reported to on_reject, and never handed out (in-process backend; the DDS
// backends share this code and dds_rejection_test checks them end to end).
#include "bus/reader_core.hpp"

#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "bus/bus.hpp"
#include "support/samples.hpp"

namespace qvsim::bus {
namespace {

using testing::bad_samples;
using testing::same;
using testing::valid_sample;

template <class T>
class ReaderRejects : public ::testing::Test {};
TYPED_TEST_SUITE(ReaderRejects, testing::AllTopicTypes);

BusConfig inproc(std::uint32_t domain) {
  BusConfig config;
  config.domain_id = domain;
  return config;
}

TYPED_TEST(ReaderRejects, EveryInjectedBadSampleIsCountedByReasonAndNeverTaken) {
  using T = TypeParam;
  const Bus bus(inproc(100 + index_of(TopicOf<T>::id)));
  std::vector<messages::Verdict> reported;
  ReaderOptions<T> options;
  options.on_reject = [&](const messages::Verdict& v) { reported.push_back(v); };
  // Two readers of the topic: one in queue mode, one in callback mode.
  auto queued = bus.reader<T>();
  std::vector<T> delivered;
  options.on_sample = [&](const T& s) { delivered.push_back(s); };
  auto called = bus.reader<T>(options);
  auto writer = bus.writer<T>();

  const auto bad = bad_samples<T>();
  ASSERT_GE(bad.size(), 5u);  // the header defects plus the topic's own
  std::map<messages::Reason, std::uint64_t> expected;
  for (const auto& b : bad) {
    ASSERT_EQ(messages::validate(b.sample).reason, b.reason) << b.label;  // the list is what it claims
    ASSERT_TRUE(writer.write_raw(b.sample));
    ++expected[b.reason];
  }
  const T good = valid_sample<T>(5);
  ASSERT_TRUE(writer.write_raw(good));

  for (const auto* stats : {&queued, &called}) {
    const ReaderStats s = stats->stats();
    EXPECT_EQ(s.accepted, 1u);
    EXPECT_EQ(s.rejected_total(), bad.size());
    for (std::size_t r = 0; r < messages::kReasonCount; ++r) {
      const auto it = expected.find(static_cast<messages::Reason>(r));
      EXPECT_EQ(s.rejected[r], it == expected.end() ? 0u : it->second)
          << messages::reason_name(static_cast<messages::Reason>(r));
    }
    EXPECT_EQ(s.last_rejection.reason, bad.back().reason);
  }
  const std::vector<T> taken = queued.take();
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_TRUE(same(taken[0], good));
  ASSERT_EQ(delivered.size(), 1u);
  EXPECT_TRUE(same(delivered[0], good));
  ASSERT_EQ(reported.size(), bad.size());  // on_reject of the callback reader saw every one
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_EQ(reported[i].reason, bad[i].reason) << bad[i].label;
  }
}

TEST(ReaderCore, LimitsOfTheBusApply) {
  BusConfig config = inproc(120);
  config.limits.max_rate_rad_s = 0.01;
  const Bus bus(config);
  auto reader = bus.reader<messages::GyroMeasurement>();
  auto writer = bus.writer<messages::GyroMeasurement>();
  ASSERT_TRUE(writer.write_raw(valid_sample<messages::GyroMeasurement>(1)));  // |ω| ≈ 0.7 rad/s
  EXPECT_TRUE(reader.take().empty());
  EXPECT_EQ(reader.stats().rejected[static_cast<std::size_t>(messages::Reason::out_of_range)], 1u);
}

TEST(ReaderCore, DestroyedReaderGetsNothingMore) {
  const Bus bus(inproc(121));
  auto writer = bus.writer<messages::Event>();
  int calls = 0;
  {
    ReaderOptions<messages::Event> options;
    options.on_sample = [&](const messages::Event&) { ++calls; };
    auto reader = bus.reader<messages::Event>(options);
    ASSERT_TRUE(writer.write_raw(valid_sample<messages::Event>(1)));
  }
  ASSERT_TRUE(writer.write_raw(valid_sample<messages::Event>(2)));
  EXPECT_EQ(calls, 1);
}

}  // namespace
}  // namespace qvsim::bus
