#include "mcap/mcap_reader.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <random>

#include "mcap_test_support.hpp"

namespace qvsim::mcap {
namespace {

using test::TempDir;

void le(Bytes& b, std::uint64_t v, int width) {
  for (int i = 0; i < width; ++i) {
    b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
}

Bytes file_start() {
  Bytes b(kMagic.begin(), kMagic.end());
  append_record(b, Header{"", "hand-made"});
  return b;
}

// Why a strict read refuses `path` ("accepted" if it does not).
std::string refusal(const std::filesystem::path& path) {
  try {
    read_file(path, ReadMode::strict);
  } catch (const McapError& e) {
    return e.reason();
  }
  return "accepted";
}

WriterOptions compressed_options(std::uint64_t chunk_size_bytes, Compression c) {
  WriterOptions o = test::fast_options(chunk_size_bytes);
  o.compression = c;
  return o;
}

// A small multi-chunk recording, written once per test.
struct SmallFile final {
  explicit SmallFile(Compression c = Compression::none) : sample(test::write_sample(path, compressed_options(300, c), 30)) {}
  TempDir dir;
  std::filesystem::path path = dir / "small.mcap";
  test::Sample sample;
  Bytes bytes = test::read_bytes(path);
};

// The tests that hold for every chunk compression the writer can use.
class McapReaderEachCompression : public testing::TestWithParam<Compression> {};
INSTANTIATE_TEST_SUITE_P(Compressions, McapReaderEachCompression,
                         testing::Values(Compression::none, Compression::zstd, Compression::lz4),
                         [](const testing::TestParamInfo<Compression>& p) {
                           return std::string(compression_config_name(p.param));
                         });

TEST(McapReader, LinearScanVisitsEveryRecordInFileOrder) {
  const SmallFile f;
  McapReader reader(f.path);
  std::uint64_t next_top = kMagic.size();
  std::uint64_t chunk_end = 0;
  std::uint64_t next_inner = 0;
  std::map<std::uint8_t, int> counts;
  bool first = true;
  while (std::optional<RecordAt> r = reader.next()) {
    const std::uint8_t op = opcode_of(r->record);
    ++counts[op];
    if (first) {
      EXPECT_EQ(op, 0x01);
      first = false;
    }
    if (r->in_chunk) {
      EXPECT_EQ(r->offset, next_inner);  // chunk records back to back
      next_inner += r->length;
      EXPECT_LE(next_inner, chunk_end);
      continue;
    }
    EXPECT_EQ(r->offset, next_top);  // top-level records back to back from the magic on
    EXPECT_EQ(f.bytes[r->offset], op);
    next_top += r->length;
    if (op == 0x06) {
      chunk_end = next_top;
      next_inner = r->offset + kRecordPrefixBytes + 40;  // uncompressed: 40 bytes of fixed fields
    }
  }
  EXPECT_EQ(next_top + kMagic.size(), f.bytes.size());
  EXPECT_TRUE(reader.status().complete);
  EXPECT_EQ(counts[0x05], 30);  // every message
  EXPECT_EQ(counts[0x03], 6);   // 3 schemas in the data section, 3 in the summary
  EXPECT_EQ(counts[0x04], 6);
  EXPECT_EQ(counts[0x0C], 2);
  EXPECT_EQ(counts[0x0D], 2);
  EXPECT_EQ(counts[0x06], counts[0x08]);  // one chunk index per chunk
  EXPECT_GE(counts[0x06], 4);
  EXPECT_EQ(counts[0x0F], 1);
  EXPECT_EQ(counts[0x0B], 1);
  EXPECT_EQ(counts[0x02], 1);
}

// Cuts the file at every byte offset. Expected results come from the file's own index (chunk
// extents, read by random access) and the sample the test wrote, not from the linear scan.
TEST_P(McapReaderEachCompression, TruncationAtEveryByteGivesTheCompleteChunksPrefix) {
  const SmallFile f(GetParam());
  McapReader full(f.path);
  const Summary summary = full.read_summary().value();
  std::vector<std::pair<std::uint64_t, std::size_t>> chunk_ends;  // (end offset, messages so far)
  std::size_t so_far = 0;
  for (const ChunkIndex& ci : summary.chunk_indexes) {
    so_far += full.read_chunk_messages(ci).size();
    chunk_ends.emplace_back(ci.chunk_start_offset + ci.chunk_length, so_far);
  }
  ASSERT_EQ(so_far, f.sample.messages.size());

  const auto cut_path = f.dir / "cut.mcap";
  for (std::uint64_t cut = 0; cut <= f.bytes.size(); ++cut) {
    test::write_bytes(cut_path, std::span<const std::uint8_t>(f.bytes).first(cut));
    std::size_t expected = 0;
    for (const auto& [end, n] : chunk_ends) {
      if (end <= cut) {
        expected = n;
      }
    }
    const FileContents got = read_file(cut_path, ReadMode::tolerant);
    ASSERT_EQ(got.messages.size(), expected) << "cut " << cut;
    for (std::size_t i = 0; i < expected; ++i) {
      ASSERT_EQ(got.messages[i], f.sample.messages[i]) << "cut " << cut;
    }
    EXPECT_EQ(got.status.file_size, cut);
    EXPECT_LE(got.status.valid_bytes, cut);
    if (expected > 0) {
      EXPECT_GE(got.status.valid_bytes, chunk_ends[0].first) << "cut " << cut;
      EXPECT_EQ(got.schemas.size(), 3u);
      EXPECT_EQ(got.channels.size(), 3u);
      EXPECT_EQ(got.metadata, f.sample.metadata);
    }
    const bool whole = cut == f.bytes.size();
    EXPECT_EQ(got.status.complete, whole) << "cut " << cut;
    EXPECT_EQ(got.status.stop.has_value(), !whole) << "cut " << cut;
    if (!whole) {
      EXPECT_THROW(read_file(cut_path, ReadMode::strict), McapError) << "cut " << cut;
      EXPECT_FALSE(McapReader(cut_path, ReadMode::tolerant).read_summary().has_value()) << "cut " << cut;
    }
  }
}

// Every single-byte corruption anywhere in the file is caught by the structure checks or one of
// the CRCs (chunk, data section, summary) in strict mode. In tolerant mode the reader never
// throws past the magic, and every message it returns is one that was written, intact and in
// order (a subsequence: a chunk opcode corrupted into an unknown one is skipped as an unknown
// record, which the spec tells readers to do; the data section CRC then ends the scan).
TEST_P(McapReaderEachCompression, EverySingleByteCorruptionIsDetected) {
  const SmallFile f(GetParam());
  const auto bad = f.dir / "bad.mcap";
  for (std::size_t at = 0; at < f.bytes.size(); ++at) {
    Bytes b = f.bytes;
    b[at] ^= 0x5A;
    test::write_bytes(bad, b);
    EXPECT_THROW(read_file(bad, ReadMode::strict), McapError) << "byte " << at;
    if (at < kMagic.size()) {
      continue;
    }
    FileContents got;
    ASSERT_NO_THROW(got = read_file(bad, ReadMode::tolerant)) << "byte " << at;
    std::size_t next = 0;
    for (const Message& m : got.messages) {
      while (next < f.sample.messages.size() && !(f.sample.messages[next] == m)) {
        ++next;
      }
      ASSERT_LT(next, f.sample.messages.size()) << "byte " << at << ": a message that was never written";
      ++next;
    }
  }
}

// Compressed, the same records come back, in the same order, as from the uncompressed file;
// those of a chunk carry the Chunk's offset (they have none of their own in the file).
TEST(McapReader, CompressedChunksReadLikeUncompressedOnes) {
  const SmallFile plain;
  const FileContents expected = read_file(plain.path);
  for (Compression c : {Compression::zstd, Compression::lz4}) {
    const SmallFile f(c);
    McapReader reader(f.path);
    std::uint64_t chunk_at = 0;
    std::size_t inner = 0;
    while (std::optional<RecordAt> r = reader.next()) {
      if (r->in_chunk) {
        EXPECT_TRUE(r->compressed);
        EXPECT_EQ(r->offset, chunk_at);
        ++inner;
      } else if (const auto* chunk = std::get_if<Chunk>(&r->record)) {
        EXPECT_EQ(chunk->compression, compression_name(c));
        EXPECT_LT(chunk->records.size(), chunk->uncompressed_size);  // the sample's payloads compress
        chunk_at = r->offset;
      }
    }
    EXPECT_EQ(inner, 30u);
    const FileContents got = read_file(f.path);
    EXPECT_EQ(got.messages, expected.messages);
    EXPECT_EQ(got.schemas, expected.schemas);
    EXPECT_EQ(got.channels, expected.channels);
    EXPECT_EQ(got.metadata, expected.metadata);
    EXPECT_EQ(got.chunk_count, expected.chunk_count);
    EXPECT_EQ(got.statistics, expected.statistics);
    const Summary summary = reader.read_summary().value();
    std::vector<Message> indexed;
    for (const ChunkIndex& ci : summary.chunk_indexes) {
      EXPECT_EQ(ci.compression, compression_name(c));
      const std::vector<Message> m = reader.read_chunk_messages(ci);
      indexed.insert(indexed.end(), m.begin(), m.end());
    }
    EXPECT_EQ(indexed, expected.messages);
  }
}

// Hand-made compressed chunks: the CRC is of the uncompressed records, a problem inside them is
// placed at the Chunk and says where in the records it lies, a wrong size is refused.
TEST(McapReader, CompressedChunkProblemsAreCaught) {
  TempDir dir;
  const auto path = dir / "c.mcap";
  auto reason_of = [&](const Bytes& b) -> std::pair<std::uint64_t, std::string> {
    test::write_bytes(path, b);
    try {
      read_file(path, ReadMode::strict);
    } catch (const McapError& e) {
      return {e.offset(), e.reason()};
    }
    return {0, "accepted"};
  };
  Bytes records;
  append_record(records, Schema{1, "a", "omgidl", {'x'}});
  append_record(records, Channel{1, 1, "/a", "cdr", {}});
  const std::uint64_t message_at = records.size();
  append_record(records, Message{1, 0, 10, 9, {1, 2, 3}});
  for (Compression c : {Compression::zstd, Compression::lz4}) {
    const std::string name(compression_name(c));
    const Bytes packed = compress_records(c, records);
    Bytes b = file_start();
    const std::uint64_t chunk_at = b.size();
    append_record(b, Chunk{10, 10, records.size(), crc32(records), name, packed});
    append_record(b, DataEnd{0});
    append_record(b, Footer{0, 0, 0});
    b.insert(b.end(), kMagic.begin(), kMagic.end());
    EXPECT_EQ(reason_of(b).second, "accepted") << name;

    b = file_start();
    append_record(b, Chunk{10, 10, records.size(), crc32(records) ^ 1u, name, packed});
    EXPECT_EQ(reason_of(b), std::pair(chunk_at, std::string("chunk CRC mismatch (uncompressed records damaged)")));

    b = file_start();
    append_record(b, Chunk{10, 10, records.size() + 1, 0, name, packed});
    EXPECT_NE(reason_of(b).second.find("not the declared uncompressed_size"), std::string::npos) << name;

    b = file_start();
    append_record(b, Chunk{11, 12, records.size(), 0, name, packed});  // the message's log time 10 is outside
    const auto [at, reason] = reason_of(b);
    EXPECT_EQ(at, chunk_at);
    EXPECT_NE(reason.find("in the chunk's " + name + "-compressed records, at uncompressed byte " +
                          std::to_string(message_at) + ": message log time 10 outside"),
              std::string::npos)
        << reason;
  }
}

TEST(McapReader, RandomBytesFailCleanly) {
  TempDir dir;
  const auto path = dir / "noise.mcap";
  std::mt19937_64 rng(2024);
  for (int trial = 0; trial < 300; ++trial) {
    Bytes b = trial % 2 == 0 ? Bytes(kMagic.begin(), kMagic.end()) : Bytes{};
    b.resize(b.size() + rng() % 3000);
    for (std::size_t i = trial % 2 == 0 ? kMagic.size() : 0; i < b.size(); ++i) {
      b[i] = static_cast<std::uint8_t>(rng());
    }
    test::write_bytes(path, b);
    EXPECT_THROW(read_file(path, ReadMode::strict), McapError) << "trial " << trial;
    if (trial % 2 == 0) {
      EXPECT_NO_THROW(read_file(path, ReadMode::tolerant)) << "trial " << trial;
    }
  }
}

TEST(McapReader, NotAnMcapFileAndEmptyFile) {
  TempDir dir;
  test::write_bytes(dir / "text.mcap", Bytes{'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'});
  try {
    McapReader r(dir / "text.mcap", ReadMode::tolerant);
    FAIL() << "accepted a text file";
  } catch (const McapError& e) {
    EXPECT_EQ(e.offset(), 0u);
    EXPECT_NE(e.reason().find("not an MCAP file"), std::string::npos);
  }
  test::write_bytes(dir / "empty.mcap", Bytes{});
  EXPECT_THROW(read_file(dir / "empty.mcap", ReadMode::strict), McapError);
  const FileContents got = read_file(dir / "empty.mcap", ReadMode::tolerant);
  EXPECT_FALSE(got.header.has_value());
  EXPECT_EQ(got.status.valid_bytes, 0u);
  EXPECT_THROW(McapReader(dir / "missing.mcap"), std::system_error);
}

TEST(McapReader, HugeRecordLengthIsRejectedBeforeAnyAllocation) {
  TempDir dir;
  Bytes b = file_start();
  const std::uint64_t at = b.size();
  b.push_back(0x05);
  le(b, std::numeric_limits<std::uint64_t>::max(), 8);
  b.resize(b.size() + 30, 0xAB);
  test::write_bytes(dir / "huge.mcap", b);
  try {
    read_file(dir / "huge.mcap", ReadMode::strict);
    FAIL() << "no error";
  } catch (const McapError& e) {
    EXPECT_EQ(e.offset(), at);
    EXPECT_NE(e.reason().find("18446744073709551615"), std::string::npos) << e.reason();
  }
  const FileContents got = read_file(dir / "huge.mcap", ReadMode::tolerant);
  EXPECT_EQ(got.status.valid_bytes, at);
  EXPECT_EQ(got.status.unreadable_bytes(), 39u);
  EXPECT_EQ(got.status.stop->offset(), at);
}

// A chunk whose CRC is right but whose inner record claims more bytes than the chunk holds.
TEST(McapReader, HostileLengthInsideAChunkIsRejected) {
  TempDir dir;
  Bytes records;
  records.push_back(0x05);
  le(records, 1ULL << 62, 8);
  records.resize(records.size() + 22, 0);
  Bytes b = file_start();
  const std::uint64_t chunk_at = b.size();
  append_record(b, Chunk{0, 0, records.size(), crc32(records), "", records});
  test::write_bytes(dir / "inner.mcap", b);
  try {
    read_file(dir / "inner.mcap", ReadMode::strict);
    FAIL() << "no error";
  } catch (const McapError& e) {
    EXPECT_EQ(e.offset(), chunk_at + kRecordPrefixBytes + 40);
    EXPECT_NE(e.reason().find("enclosing"), std::string::npos) << e.reason();
  }
}

TEST(McapReader, ZeroFilledTailAfterPowerLossStopsAtTheLastRecord) {
  const SmallFile f;
  McapReader full(f.path);
  const ChunkIndex second = full.read_summary().value().chunk_indexes.at(1);
  const std::uint64_t keep = second.chunk_start_offset + second.chunk_length + second.message_index_length;
  Bytes b(f.bytes.begin(), f.bytes.begin() + static_cast<std::ptrdiff_t>(keep));
  b.resize(b.size() + 4096, 0);  // extent allocated, data never written
  test::write_bytes(f.dir / "zeros.mcap", b);
  const FileContents got = read_file(f.dir / "zeros.mcap", ReadMode::tolerant);
  EXPECT_EQ(got.status.valid_bytes, keep);
  EXPECT_EQ(got.status.unreadable_bytes(), 4096u);
  EXPECT_NE(got.status.stop->reason().find("0x00"), std::string::npos);
  EXPECT_EQ(got.messages.size(), full.read_chunk_messages(full.read_summary()->chunk_indexes[0]).size() +
                                     full.read_chunk_messages(second).size());
}

TEST(McapReader, ReadsAFileWithoutChunksOrSummary) {
  TempDir dir;
  Bytes b = file_start();
  append_record(b, Schema{1, "m::A", "omgidl", {'x'}});
  append_record(b, Channel{1, 1, "/a", "cdr", {}});
  append_record(b, Message{1, 0, 10, 9, {1, 2, 3}});
  append_record(b, Metadata{"versions", {{"qvsim", "0.1.0"}}});
  append_record(b, DataEnd{0});
  append_record(b, Footer{0, 0, 0});
  b.insert(b.end(), kMagic.begin(), kMagic.end());
  test::write_bytes(dir / "plain.mcap", b);
  const FileContents got = read_file(dir / "plain.mcap", ReadMode::strict);
  EXPECT_TRUE(got.status.complete);
  ASSERT_EQ(got.messages.size(), 1u);
  EXPECT_EQ(got.messages[0], (Message{1, 0, 10, 9, {1, 2, 3}}));
  EXPECT_EQ(got.metadata.size(), 1u);
  EXPECT_FALSE(McapReader(dir / "plain.mcap").read_summary().has_value());
}

TEST(McapReader, SummaryOffsetPastTheFooterIsRejected) {
  // Regression: a Summary Offset whose group_start lies past the Footer made the unsigned
  // footer_at − group_start wrap around, so any group_length passed the bounds check.
  TempDir dir;
  const auto path = dir / "offset.mcap";
  Bytes b = file_start();
  append_record(b, DataEnd{0});
  const std::uint64_t summary_start = b.size();
  append_record(b, SummaryOffset{0x03, std::uint64_t{1} << 40, 16});
  append_record(b, Footer{summary_start, summary_start, 0});
  b.insert(b.end(), kMagic.begin(), kMagic.end());
  test::write_bytes(path, b);
  EXPECT_TRUE(read_file(path).status.complete) << "structurally a complete file";
  const McapReader reader(path);
  try {
    reader.read_summary();
    ADD_FAILURE() << "a summary offset past the footer was accepted";
  } catch (const McapError& e) {
    EXPECT_NE(e.reason().find("summary offset points outside the summary"), std::string::npos) << e.reason();
  }
}

TEST(McapReader, RejectsWhatTheSpecForbids) {
  TempDir dir;
  const auto path = dir / "x.mcap";
  auto reason_of = [&](const Bytes& b) {
    test::write_bytes(path, b);
    return refusal(path);
  };
  Bytes b = file_start();
  append_record(b, Message{4, 0, 1, 1, {}});
  EXPECT_NE(reason_of(b).find("no earlier Channel"), std::string::npos);

  b = file_start();
  append_record(b, Channel{1, 2, "/a", "cdr", {}});
  EXPECT_NE(reason_of(b).find("no earlier Schema"), std::string::npos);

  b = file_start();
  append_record(b, Chunk{0, 0, 3, 0, "brotli", {1, 2, 3}});
  EXPECT_NE(reason_of(b).find("'brotli': not a compression this reader knows"), std::string::npos);

  b = file_start();
  Bytes records;
  append_record(records, Schema{1, "a", "omgidl", {}});
  append_record(b, Chunk{0, 0, records.size(), crc32(records) ^ 1u, "", records});
  EXPECT_NE(reason_of(b).find("CRC"), std::string::npos);

  b = file_start();
  append_record(b, Schema{1, "a", "omgidl", {}});
  append_record(b, Schema{1, "b", "omgidl", {}});
  EXPECT_NE(reason_of(b).find("redefined"), std::string::npos);

  b = file_start();
  append_record(b, Statistics{});
  EXPECT_NE(reason_of(b).find("not allowed in the data section"), std::string::npos);

  b = Bytes(kMagic.begin(), kMagic.end());
  append_record(b, Metadata{"m", {}});
  EXPECT_NE(reason_of(b).find("not a Header"), std::string::npos);

  b = file_start();
  append_record(b, DataEnd{0x12345678});
  EXPECT_NE(reason_of(b).find("data section CRC"), std::string::npos);

  b = file_start();
  append_record(b, DataEnd{0});
  append_record(b, Footer{0, 0, 0});
  b.insert(b.end(), kMagic.begin(), kMagic.end());
  b.push_back(0);
  EXPECT_NE(reason_of(b).find("after the trailing magic"), std::string::npos);
}

// The spec reserves opcodes 0x01-0x7F for the format and leaves 0x80-0xFF to applications;
// readers skip the ones they do not know. Outside chunks, inside uncompressed and compressed
// chunks, and in the summary section: skipped, counted by opcode, the rest read as usual.
TEST(McapReader, SkipsUnknownAndPrivateOpcodesInAndOutsideChunks) {
  TempDir dir;
  const auto path = dir / "private.mcap";
  for (Compression c : {Compression::none, Compression::zstd, Compression::lz4}) {
    SCOPED_TRACE(std::string(compression_config_name(c)));
    const Message m1{1, 0, 10, 9, {1, 2, 3}};
    const Message m2{1, 1, 20, 19, {4, 5}};
    test::FileBuilder f;
    f.record(Schema{1, "m::A", "omgidl", {'x'}})
        .record(OpaqueRecord{0x80, {9, 9}})
        .record(Channel{1, 1, "/a", "cdr", {}})
        .chunk({OpaqueRecord{0x42, {}}, m1, OpaqueRecord{0xFF, {1, 2, 3, 4}}}, c)
        .record(OpaqueRecord{0x7F, {7}})
        .chunk({m2}, c);
    f.write(path);
    const FileContents got = read_file(path);
    EXPECT_TRUE(got.status.complete);
    EXPECT_EQ(got.messages, (std::vector<Message>{m1, m2}));
    EXPECT_EQ(got.status.skipped_records,
              (std::map<std::uint8_t, std::uint64_t>{{0x42, 1}, {0x7F, 1}, {0x80, 1}, {0xFF, 1}}));
  }
  // In the summary section too (between DataEnd and Footer).
  Bytes b = file_start();
  append_record(b, DataEnd{0});
  const std::uint64_t summary_start = b.size();
  append_record(b, OpaqueRecord{0x90, {1}});
  append_record(b, Statistics{});
  append_record(b, Footer{summary_start, 0, 0});
  b.insert(b.end(), kMagic.begin(), kMagic.end());
  test::write_bytes(path, b);
  const FileContents got = read_file(path);
  EXPECT_TRUE(got.status.complete);
  EXPECT_EQ(got.status.skipped_records, (std::map<std::uint8_t, std::uint64_t>{{0x90, 1}}));
  EXPECT_TRUE(McapReader(path).read_summary()->statistics.has_value());
}

// Skipping is for opcodes the reader does not know: a known record out of place in a chunk is
// still an error.
TEST(McapReader, AKnownRecordOutOfPlaceInAChunkIsStillRefused) {
  TempDir dir;
  const auto path = dir / "x.mcap";
  test::FileBuilder().chunk({Metadata{"m", {}}}).write(path);
  EXPECT_NE(refusal(path).find("record 0x0C is not allowed inside a chunk"), std::string::npos) << refusal(path);
}

// Attachments: written with their CRC and indexed in the summary; read back field for field; a
// damaged one is refused, one without a CRC (0) accepted.
TEST(McapReader, ReadsAttachmentsAndChecksTheirCrc) {
  TempDir dir;
  const auto path = dir / "att.mcap";
  const Attachment a{5, 6, "calibration.yaml", "application/yaml", {'k', ':', ' ', '1'}, 0};
  {
    McapWriter w(path, test::fast_options(1000));
    w.write_attachment(a);
    w.close();
  }
  const FileContents got = read_file(path);
  ASSERT_EQ(got.attachments.size(), 1u);
  Attachment expected = a;
  expected.crc = attachment_crc(a);
  EXPECT_NE(expected.crc, 0u);
  EXPECT_EQ(got.attachments[0], expected);
  ASSERT_TRUE(got.statistics.has_value());
  EXPECT_EQ(got.statistics->attachment_count, 1u);
  const Summary summary = McapReader(path).read_summary().value();
  ASSERT_EQ(summary.attachment_indexes.size(), 1u);
  const AttachmentIndex& ai = summary.attachment_indexes[0];
  EXPECT_EQ(ai.name, a.name);
  EXPECT_EQ(ai.media_type, a.media_type);
  EXPECT_EQ(ai.data_size, a.data.size());
  EXPECT_EQ(ai.log_time_ns, 5u);
  EXPECT_EQ(ai.create_time_ns, 6u);
  Bytes at = test::read_bytes(path);
  EXPECT_EQ(at[ai.offset], 0x09);
  EXPECT_EQ(ai.length, kRecordPrefixBytes + 8 + 8 + 4 + a.name.size() + 4 + a.media_type.size() + 8 + a.data.size() + 4);

  // One data byte changed (in a hand-built file without a data section CRC: the attachment's
  // own CRC must catch it).
  test::FileBuilder damaged;
  Attachment bad = expected;
  bad.data[0] ^= 1u;
  damaged.record(bad);
  damaged.write(path);
  EXPECT_NE(refusal(path).find("attachment calibration.yaml: CRC mismatch"), std::string::npos) << refusal(path);
  bad.crc = 0;
  test::FileBuilder().record(bad).write(path);
  EXPECT_EQ(read_file(path).attachments, std::vector<Attachment>{bad});
}

}  // namespace
}  // namespace qvsim::mcap
