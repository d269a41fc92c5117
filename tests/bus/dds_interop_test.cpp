// Per topic, a sample round-trips Fast→Cyclone, Cyclone→Fast, Fast→Fast and Cyclone→Cyclone with
// every field equal. Both vendors run in this one process, every participant bound to loopback
// (the BusConfig default), each test on its own domain id.
#include <gtest/gtest.h>

#include "support/dds_fixture.hpp"
#include "support/samples.hpp"

namespace qvsim::bus {
namespace {

using testing::same;
using testing::valid_sample;

template <class T>
class DdsRoundTrip : public ::testing::Test {
 protected:
  void round_trip(BackendKind from, BackendKind to, std::uint32_t direction) {
    const std::uint32_t domain = 10 + 4 * static_cast<std::uint32_t>(index_of(TopicOf<T>::id)) + direction;
    const Bus out(testing::dds_config(from, domain, "writer"));
    const Bus in(testing::dds_config(to, domain, "reader"));
    auto reader = in.reader<T>();
    auto writer = out.writer<T>();
    ASSERT_TRUE(writer.wait_for_readers(1, testing::kMatchTimeout));
    ASSERT_TRUE(reader.wait_for_writers(1, testing::kMatchTimeout));

    const T sent = valid_sample<T>(7);
    const std::vector<T> got = testing::send_until_received(writer, reader, sent);
    ASSERT_FALSE(got.empty()) << "nothing arrived on " << topic_name(TopicOf<T>::id);
    for (const T& sample : got) {
      EXPECT_TRUE(same(sample, sent));
    }
    EXPECT_EQ(reader.stats().rejected_total(), 0u);
  }
};
TYPED_TEST_SUITE(DdsRoundTrip, testing::AllTopicTypes);

TYPED_TEST(DdsRoundTrip, FastToCyclone) { this->round_trip(BackendKind::fastdds, BackendKind::cyclone, 0); }
TYPED_TEST(DdsRoundTrip, CycloneToFast) { this->round_trip(BackendKind::cyclone, BackendKind::fastdds, 1); }
TYPED_TEST(DdsRoundTrip, FastToFast) { this->round_trip(BackendKind::fastdds, BackendKind::fastdds, 2); }
TYPED_TEST(DdsRoundTrip, CycloneToCyclone) { this->round_trip(BackendKind::cyclone, BackendKind::cyclone, 3); }

}  // namespace
}  // namespace qvsim::bus
