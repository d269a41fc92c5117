// bus/cdr_codec: every topic type round-trips with every field equal; the bytes of one type are
// checked against a little-endian XCDR1 encoder written here from the IDL and the CDR rules
// (alignment relative to the body start, strings as u32 length with the NUL, then the bytes), so
// the format is pinned independently of fastddsgen; malformed streams decode to nothing.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>

#include "bus/cdr_codec.hpp"
#include "support/samples.hpp"

namespace qvsim::bus {
namespace {

using testing::same;
using testing::valid_sample;

template <class T>
class CdrCodecRoundTrip : public ::testing::Test {};
TYPED_TEST_SUITE(CdrCodecRoundTrip, testing::AllTopicTypes);

TYPED_TEST(CdrCodecRoundTrip, EveryFieldSurvives) {
  const TypeParam sent = valid_sample<TypeParam>(11);
  const CdrBytes cdr = encode_cdr(sent);
  ASSERT_GE(cdr.size(), 4u);
  EXPECT_EQ(cdr[0], 0x00);  // CDR_LE encapsulation, options 0
  EXPECT_EQ(cdr[1], 0x01);
  EXPECT_EQ(cdr[2], 0x00);
  EXPECT_EQ(cdr[3], 0x00);
  const auto got = decode_cdr<TypeParam>(cdr);
  ASSERT_TRUE(got.has_value());
  EXPECT_TRUE(same(*got, sent));

  const auto any = decode_cdr(TopicOf<TypeParam>::id, cdr);
  ASSERT_TRUE(any.has_value());
  ASSERT_TRUE(std::holds_alternative<TypeParam>(*any));
  EXPECT_EQ(header_of(*any).seq, sent.header.seq);
}

TYPED_TEST(CdrCodecRoundTrip, EveryTruncationIsRejected) {
  const CdrBytes cdr = encode_cdr(valid_sample<TypeParam>(3));
  // The last bytes may be alignment padding a decoder does not need; everything up to the last
  // member's end must be present.
  std::size_t rejected = 0;
  for (std::size_t n = 0; n + 8 <= cdr.size(); ++n) {
    const std::span<const std::uint8_t> prefix(cdr.data(), n);
    if (!decode_cdr<TypeParam>(prefix).has_value()) {
      ++rejected;
    }
  }
  EXPECT_EQ(rejected, cdr.size() - 7) << "a truncated stream decoded";
}

// The codec does not validate, so every member of FaultCommand can hold a distinct value at once:
// a swap of two members of one type (probability, delay_s, restart_after_s; topic, peer) shows.
TEST(CdrCodec, FaultCommandKeepsEveryMemberApart) {
  messages::FaultCommand sent = valid_sample<messages::FaultCommand>(1);
  sent.topic = "qvsim/measurement/vector";
  sent.peer = "estimator";
  sent.probability = 0.125;
  sent.delay_s = 0.5;
  sent.restart_after_s = 3.0;
  const auto got = decode_cdr<messages::FaultCommand>(encode_cdr(sent));
  ASSERT_TRUE(got.has_value());
  EXPECT_TRUE(same(*got, sent));
}

TEST(CdrCodec, UnknownEncapsulationIsRejected) {
  CdrBytes cdr = encode_cdr(valid_sample<messages::Event>(2));
  cdr[1] = 0x07;  // not CDR_BE/CDR_LE (e.g. PL_CDR2 would be 0x0a / 0x0b)
  EXPECT_FALSE(decode_cdr<messages::Event>(cdr).has_value());
  cdr[1] = 0x01;
  cdr[0] = 0x01;
  EXPECT_FALSE(decode_cdr<messages::Event>(cdr).has_value());
}

TEST(CdrCodec, TypeNamesAreTheIdlScopedNames) {
  EXPECT_EQ(type_name(TopicId::state), "qvsim::TruthState");
  EXPECT_EQ(type_name(TopicId::vector_measurement), "qvsim::VectorMeasurement");
  EXPECT_EQ(type_name(TopicId::gyro_measurement), "qvsim::GyroMeasurement");
  EXPECT_EQ(type_name(TopicId::command), "qvsim::ActuatorCommand");
  EXPECT_EQ(type_name(TopicId::estimate), "qvsim::AttitudeEstimate");
  EXPECT_EQ(type_name(TopicId::status), "qvsim::ServiceStatus");
  EXPECT_EQ(type_name(TopicId::event), "qvsim::Event");
  EXPECT_EQ(type_name(TopicId::fault), "qvsim::FaultCommand");
}

/// A minimal little-endian XCDR1 writer: body offsets count from after the encapsulation.
class HandEncoder final {
 public:
  HandEncoder() { bytes_ = {0x00, 0x01, 0x00, 0x00}; }
  template <class V>
  void put(V v) {
    align(sizeof(V));
    std::uint8_t raw[sizeof(V)];
    std::memcpy(raw, &v, sizeof(V));
    bytes_.insert(bytes_.end(), raw, raw + sizeof(V));
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  const CdrBytes& bytes() const { return bytes_; }

 private:
  void align(std::size_t n) {
    while ((bytes_.size() - 4) % n != 0) {
      bytes_.push_back(0);
    }
  }
  CdrBytes bytes_;
};

TEST(CdrCodec, VectorMeasurementBytesFollowTheIdlLayout) {
  static_assert(std::endian::native == std::endian::little);
  const auto m = valid_sample<messages::VectorMeasurement>(5);
  HandEncoder e;
  e.put(m.header.seq);
  e.put(m.header.tick);
  e.put(m.header.sim_time_s);
  e.put(m.header.wall_time_ns);
  e.put_string(m.header.source);
  e.put(m.sensor_id);
  for (int i = 0; i < 3; ++i) e.put(m.b_B[i]);
  for (int i = 0; i < 3; ++i) e.put(m.r_N[i]);
  e.put(m.sigma);

  const CdrBytes ours = encode_cdr(m);
  ASSERT_GE(ours.size(), e.bytes().size());
  EXPECT_EQ(CdrBytes(ours.begin(), ours.begin() + static_cast<std::ptrdiff_t>(e.bytes().size())), e.bytes());
  for (std::size_t i = e.bytes().size(); i < ours.size(); ++i) {
    EXPECT_EQ(ours[i], 0) << "trailing bytes beyond the last member must be padding";
  }
  // And the hand-made stream decodes to the sample.
  const auto back = decode_cdr<messages::VectorMeasurement>(e.bytes());
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(same(*back, m));
}

}  // namespace
}  // namespace qvsim::bus
