// Bad samples injected on each topic through the DDS backends (Fast DDS writer → Cyclone reader
// and Cyclone writer → Fast DDS reader) are rejected and counted by reason, never handed out.
// Lockstep QoS makes every topic reliable, so the counts are exact.
#include <map>

#include <gtest/gtest.h>

#include "support/dds_fixture.hpp"
#include "support/samples.hpp"

namespace qvsim::bus {
namespace {

using testing::bad_samples;
using testing::same;
using testing::valid_sample;

template <class T>
class DdsRejection : public ::testing::Test {
 protected:
  void inject(BackendKind from, BackendKind to, std::uint32_t direction) {
    const std::uint32_t domain = 70 + 2 * static_cast<std::uint32_t>(index_of(TopicOf<T>::id)) + direction;
    BusConfig writer_config = testing::dds_config(from, domain, "injector");
    BusConfig reader_config = testing::dds_config(to, domain, "victim");
    writer_config.qos_set = reader_config.qos_set = QosSet::lockstep;
    const Bus out(writer_config);
    const Bus in(reader_config);
    auto reader = in.reader<T>();
    auto writer = out.writer<T>();
    ASSERT_TRUE(writer.wait_for_readers(1, testing::kMatchTimeout));
    ASSERT_TRUE(reader.wait_for_writers(1, testing::kMatchTimeout));

    std::map<messages::Reason, std::uint64_t> expected;
    std::size_t injected = 0;
    for (const auto& bad : bad_samples<T>()) {
      if (!bad.fits_wire) {
        continue;
      }
      ASSERT_TRUE(writer.write_raw(bad.sample)) << bad.label;
      ++expected[bad.reason];
      ++injected;
    }
    const T good = valid_sample<T>(9);
    ASSERT_TRUE(writer.write_raw(good));  // last: reliable and ordered, so all bad ones came first

    const std::vector<T> got = testing::collect(reader, 1, std::chrono::milliseconds(5000));
    ASSERT_EQ(got.size(), 1u);
    EXPECT_TRUE(same(got[0], good));
    const ReaderStats stats = reader.stats();
    EXPECT_EQ(stats.accepted, 1u);
    EXPECT_EQ(stats.rejected_total(), injected);
    for (const auto& [reason, count] : expected) {
      EXPECT_EQ(stats.rejected[static_cast<std::size_t>(reason)], count) << messages::reason_name(reason);
    }
  }
};
TYPED_TEST_SUITE(DdsRejection, testing::AllTopicTypes);

TYPED_TEST(DdsRejection, FastWriterToCycloneReader) { this->inject(BackendKind::fastdds, BackendKind::cyclone, 0); }
TYPED_TEST(DdsRejection, CycloneWriterToFastReader) { this->inject(BackendKind::cyclone, BackendKind::fastdds, 1); }

}  // namespace
}  // namespace qvsim::bus
