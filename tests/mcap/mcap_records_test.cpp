#include "mcap/mcap_records.hpp"

#include "mcap/crc32.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <vector>

namespace qvsim::mcap {
namespace {

// Little-endian bytes of v, written out by hand in the expectations below.
void le(Bytes& b, std::uint64_t v, int width) {
  for (int i = 0; i < width; ++i) {
    b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
}

Bytes encode(const Record& r) {
  Bytes b;
  append_record(b, r);
  return b;
}

Record decode_whole(const Bytes& b) {
  return decode_record(b[0], std::span<const std::uint8_t>(b).subspan(kRecordPrefixBytes), kRecordPrefixBytes);
}

// The byte layouts below are transcribed from the field tables of the MCAP specification.
TEST(McapRecords, HeaderLayoutFollowsSpec) {
  const Bytes expected = {0x01, 13, 0, 0, 0, 0, 0, 0, 0,   // opcode, uint64 content length
                          4,    0,  0, 0, 'r', 'o', 's', '2',  // profile
                          1,    0,  0, 0, 'x'};               // library
  EXPECT_EQ(encode(Header{"ros2", "x"}), expected);
}

TEST(McapRecords, MessageLayoutFollowsSpec) {
  Bytes expected = {0x05};
  le(expected, 2 + 4 + 8 + 8 + 3, 8);
  le(expected, 0x0102, 2);
  le(expected, 0x03040506, 4);
  le(expected, 0x1122334455667788ULL, 8);
  le(expected, 0x99AABBCCDDEEFF00ULL, 8);
  expected.insert(expected.end(), {0xDE, 0x00, 0xAD});
  const Message m{0x0102, 0x03040506, 0x1122334455667788ULL, 0x99AABBCCDDEEFF00ULL, {0xDE, 0x00, 0xAD}};
  EXPECT_EQ(encode(m), expected);
  Bytes fast;
  append_message(fast, m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
  EXPECT_EQ(fast, expected);
}

TEST(McapRecords, ChannelAndFooterLayoutsFollowSpec) {
  Bytes channel = {0x04};
  le(channel, 2 + 2 + (4 + 2) + (4 + 3) + (4 + (4 + 1) + (4 + 2)), 8);
  le(channel, 7, 2);
  le(channel, 3, 2);
  le(channel, 2, 4);
  channel.insert(channel.end(), {'/', 'a'});
  le(channel, 3, 4);
  channel.insert(channel.end(), {'c', 'd', 'r'});
  le(channel, 4 + 1 + 4 + 2, 4);  // map byte length
  le(channel, 1, 4);
  channel.push_back('k');
  le(channel, 2, 4);
  channel.insert(channel.end(), {'v', 'v'});
  EXPECT_EQ(encode(Channel{7, 3, "/a", "cdr", {{"k", "vv"}}}), channel);

  Bytes footer = {0x02};
  le(footer, 20, 8);
  le(footer, 0x0102030405060708ULL, 8);
  le(footer, 0x1112131415161718ULL, 8);
  le(footer, 0xCAFEBABE, 4);
  EXPECT_EQ(encode(Footer{0x0102030405060708ULL, 0x1112131415161718ULL, 0xCAFEBABE}), footer);
}

std::vector<Record> one_of_each() {
  ChunkIndex ci{10, 20, 300, 400, {{1, 700}, {2, 750}}, 90, "", 350, 350};
  Statistics st{12, 2, 3, 0, 1, 4, 10, 99, {{1, 5}, {2, 7}, {3, 0}}};
  return {Header{"", "qvsim_mcap"},
          Footer{100, 200, 0xDEADBEEF},
          Schema{1, "qvsim::msg::T", "omgidl", {'m', 'o', 'd', 0, 0xFF}},
          Channel{2, 1, "/t", "cdr", {{"a", "1"}, {"b", ""}}},
          Message{2, 9, 1000, 999, {1, 2, 3, 0, 255}},
          Chunk{5, 6, 3, 0x1234, "", {9, 8, 7}},
          MessageIndex{2, {{5, 0}, {6, 31}}},
          ci,
          Attachment{3, 4, "cal.yaml", "application/yaml", {'a', 0, 1}, 0x5566},
          AttachmentIndex{120, 60, 3, 4, 3, "cal.yaml", "application/yaml"},
          st,
          Metadata{"scenario", {{"text", "seed: 1\n"}}},
          MetadataIndex{64, 40, "scenario"},
          SummaryOffset{0x08, 500, 120},
          DataEnd{0x01020304},
          OpaqueRecord{0x81, {1, 2, 3}}};
}

TEST(McapRecords, EveryRecordTypeRoundTrips) {
  for (const Record& r : one_of_each()) {
    const Bytes b = encode(r);
    ASSERT_GE(b.size(), kRecordPrefixBytes);
    EXPECT_EQ(b[0], opcode_of(r));
    std::uint64_t length = 0;
    for (int i = 0; i < 8; ++i) {
      length |= static_cast<std::uint64_t>(b[1 + i]) << (8 * i);
    }
    EXPECT_EQ(length, b.size() - kRecordPrefixBytes) << "opcode " << int{b[0]};
    EXPECT_EQ(decode_whole(b), r) << "opcode " << int{b[0]};
  }
}

TEST(McapRecords, TrailingUnknownFieldsAreIgnored) {
  Bytes b = encode(Header{"p", "l"});
  b.insert(b.end(), {0xAB, 0xCD});  // a field a later spec version might add
  b[1] = static_cast<std::uint8_t>(b[1] + 2);
  EXPECT_EQ(decode_whole(b), Record(Header{"p", "l"}));
}

// Every proper prefix of a record's content is missing a field (Message: its 22 fixed bytes),
// and must be rejected with an McapError pointing inside the content, never read past it.
TEST(McapRecords, EveryTruncatedContentFailsCleanly) {
  constexpr std::uint64_t kBase = 1000;
  for (const Record& r : one_of_each()) {
    const Bytes b = encode(r);
    const std::uint8_t opcode = b[0];
    if (opcode == 0x81) {
      continue;  // opaque: any content is valid
    }
    const std::span<const std::uint8_t> content = std::span<const std::uint8_t>(b).subspan(kRecordPrefixBytes);
    const std::size_t must_fail_below = opcode == 0x05 ? 22 : content.size();
    for (std::size_t k = 0; k < must_fail_below; ++k) {
      try {
        decode_record(opcode, content.first(k), kBase);
        ADD_FAILURE() << "opcode " << int{opcode} << " decoded from " << k << " of " << content.size() << " bytes";
      } catch (const McapError& e) {
        EXPECT_GE(e.offset(), kBase);
        EXPECT_LE(e.offset(), kBase + k);
      }
    }
  }
}

TEST(McapRecords, HugeLengthFieldsFailWithOffsetAndReason) {
  // Schema whose name claims 4 GiB: the error names the field and sits right after its length.
  Bytes schema;
  le(schema, 1, 2);
  le(schema, 0xFFFFFFFFu, 4);
  schema.insert(schema.end(), {'a', 'b'});
  try {
    decode_record(0x03, schema, 500);
    FAIL() << "no error";
  } catch (const McapError& e) {
    EXPECT_EQ(e.offset(), 500u + 6u);
    EXPECT_NE(e.reason().find("Schema.name"), std::string::npos) << e.reason();
    EXPECT_NE(e.reason().find("4294967295"), std::string::npos) << e.reason();
    EXPECT_NE(std::string(e.what()).find("506"), std::string::npos) << e.what();
  }

  // Chunk records claiming 2^64 - 1 bytes.
  Bytes chunk;
  le(chunk, 0, 8);
  le(chunk, 0, 8);
  le(chunk, 0, 8);
  le(chunk, 0, 4);
  le(chunk, 0, 4);
  le(chunk, std::numeric_limits<std::uint64_t>::max(), 8);
  EXPECT_THROW(decode_record(0x06, chunk, 0), McapError);

  // Statistics whose channel count map claims more than is there.
  Bytes stats(8 + 2 + 4 * 4 + 8 + 8, 0);
  le(stats, 1000, 4);
  EXPECT_THROW(decode_record(0x0B, stats, 0), McapError);
}

TEST(McapRecords, MalformedArraysAndMapsAreRejected) {
  Bytes index;  // Message Index entries must be whole 16-byte (log time, offset) pairs
  le(index, 1, 2);
  le(index, 17, 4);
  index.resize(index.size() + 17, 0);
  EXPECT_THROW(decode_record(0x07, index, 0), McapError);

  Bytes metadata;  // duplicate key
  le(metadata, 1, 4);
  metadata.push_back('m');
  le(metadata, 2 * (4 + 1 + 4 + 1), 4);
  for (int i = 0; i < 2; ++i) {
    le(metadata, 1, 4);
    metadata.push_back('k');
    le(metadata, 1, 4);
    metadata.push_back('v');
  }
  EXPECT_THROW(decode_record(0x0C, metadata, 0), McapError);
}

TEST(McapRecords, OpcodeZeroIsInvalidUnknownOpcodesAreOpaque) {
  EXPECT_THROW(decode_record(0x00, Bytes{}, 9), McapError);
  EXPECT_EQ(decode_record(0x42, Bytes{1, 2}, 9), Record(OpaqueRecord{0x42, {1, 2}}));
  EXPECT_EQ(decode_record(0x7F, Bytes{3}, 9), Record(OpaqueRecord{0x7F, {3}}));
}

// The Attachment layout of the spec, built by hand: log_time, create_time, name, media_type,
// uint64-length-prefixed data, then the CRC-32 of all of those bytes.
TEST(McapRecords, AttachmentFollowsTheSpecLayout) {
  Bytes b;
  le(b, 5, 8);
  le(b, 6, 8);
  le(b, 1, 4);
  b.push_back('n');
  le(b, 2, 4);
  b.push_back('t');
  b.push_back('/');
  le(b, 3, 8);
  b.insert(b.end(), {1, 2, 3});
  const std::uint32_t crc = crc32(b);
  le(b, crc, 4);
  const Attachment a{5, 6, "n", "t/", {1, 2, 3}, crc};
  EXPECT_EQ(decode_record(0x09, b, 0), Record(a));
  EXPECT_EQ(attachment_crc(a), crc);
  const Bytes encoded = encode(a);
  EXPECT_EQ(Bytes(encoded.begin() + kRecordPrefixBytes, encoded.end()), b);
  b.pop_back();  // the CRC cut short
  EXPECT_THROW(decode_record(0x09, b, 0), McapError);
}

}  // namespace
}  // namespace qvsim::mcap
