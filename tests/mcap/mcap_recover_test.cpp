#include "mcap/mcap_recover.hpp"

#include <gtest/gtest.h>

#include <random>

#include "mcap_test_support.hpp"

namespace qvsim::mcap {
namespace {

using test::TempDir;

std::vector<Message> first_n(const std::vector<Message>& all, std::size_t n) {
  return {all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n)};
}

TEST(McapRecover, TruncationAtEveryByteRecoversExactlyTheCompleteChunks) {
  TempDir dir;
  const auto path = dir / "small.mcap";
  const test::Sample s = test::write_sample(path, test::fast_options(300), 30);
  const Bytes bytes = test::read_bytes(path);

  // Expected from the original file's index: chunk extents and their message counts.
  McapReader full(path);
  const Summary summary = full.read_summary().value();
  std::vector<std::pair<std::uint64_t, std::size_t>> chunk_ends;
  std::size_t so_far = 0;
  for (const ChunkIndex& ci : summary.chunk_indexes) {
    so_far += full.read_chunk_messages(ci).size();
    chunk_ends.emplace_back(ci.chunk_start_offset + ci.chunk_length, so_far);
  }
  const std::uint64_t first_chunk = summary.chunk_indexes.front().chunk_start_offset;
  // Where a cut file's valid prefix can end: after the magic, or after any complete top-level
  // record except the Footer (which needs the trailing magic too).
  std::vector<std::uint64_t> boundaries = {kMagic.size()};
  for (McapReader scan(path); std::optional<RecordAt> rec = scan.next();) {
    if (!rec->in_chunk && opcode_of(rec->record) != static_cast<std::uint8_t>(Opcode::footer)) {
      boundaries.push_back(rec->offset + rec->length);
    }
  }

  const auto cut_path = dir / "cut.mcap";
  const auto out_path = dir / "recovered.mcap";
  for (std::uint64_t cut = 0; cut <= bytes.size(); ++cut) {
    test::write_bytes(cut_path, std::span<const std::uint8_t>(bytes).first(cut));
    std::size_t expected = 0;
    std::size_t chunks = 0;
    for (const auto& [end, n] : chunk_ends) {
      if (end <= cut) {
        expected = n;
        ++chunks;
      }
    }
    std::filesystem::remove(out_path);
    const RecoverResult r = recover(cut_path, out_path, test::fast_options(1 << 20));
    ASSERT_EQ(r.messages_kept, expected) << "cut " << cut;
    EXPECT_EQ(r.chunks_kept, chunks) << "cut " << cut;
    EXPECT_EQ(r.input_complete, cut == bytes.size());
    std::uint64_t valid = 0;
    for (const std::uint64_t end : boundaries) {
      if (end <= cut) {
        valid = end;
      }
    }
    EXPECT_EQ(r.bytes_dropped, cut == bytes.size() ? 0 : cut - valid) << "cut " << cut;

    const FileContents got = read_file(out_path, ReadMode::strict);  // a valid, complete file
    ASSERT_TRUE(got.status.complete) << "cut " << cut;
    ASSERT_EQ(got.messages, first_n(s.messages, expected)) << "cut " << cut;
    ASSERT_TRUE(got.statistics.has_value());
    EXPECT_EQ(got.statistics->message_count, expected);
    EXPECT_EQ(got.chunk_count, chunks) << "input chunk boundaries kept";
    if (cut >= first_chunk) {  // schemas, channels and metadata all precede the first chunk
      EXPECT_EQ(got.schemas.size(), 3u);
      EXPECT_EQ(got.channels.size(), 3u);
      EXPECT_EQ(got.metadata, s.metadata);
    }
  }
}

TEST(McapRecover, CompleteFileComesBackIdentical) {
  TempDir dir;
  const test::Sample s = test::write_sample(dir / "in.mcap", test::fast_options(2000), 500);
  const RecoverResult r = recover(dir / "in.mcap", dir / "out.mcap", test::fast_options(4000));
  EXPECT_TRUE(r.input_complete);
  EXPECT_EQ(r.bytes_dropped, 0u);
  EXPECT_FALSE(r.stop.has_value());
  EXPECT_EQ(r.messages_kept, 500u);
  EXPECT_EQ(r.schemas_kept, 3u);
  EXPECT_EQ(r.channels_kept, 3u);
  EXPECT_EQ(r.metadata_kept, 2u);
  const FileContents in = read_file(dir / "in.mcap");
  const FileContents out = read_file(dir / "out.mcap");
  EXPECT_EQ(out.schemas, in.schemas);
  EXPECT_EQ(out.channels, in.channels);
  EXPECT_EQ(out.metadata, in.metadata);
  EXPECT_EQ(out.messages, in.messages);
  EXPECT_EQ(out.statistics, in.statistics);
  EXPECT_EQ(out.chunk_count, in.chunk_count);
  EXPECT_EQ(out.header->library, "qvsim_mcap; recovered by qvsim_mcap");
}

TEST(McapRecover, GarbageAfterACutIsDropped) {
  TempDir dir;
  const test::Sample s = test::write_sample(dir / "in.mcap", test::fast_options(1000), 300);
  const std::uint64_t third_length = McapReader(dir / "in.mcap").read_summary()->chunk_indexes.at(2).chunk_length;
  const ChunkIndex third = test::write_cut_in_chunk(dir / "in.mcap", dir / "bad.mcap", 2, third_length / 2);
  Bytes b = test::read_bytes(dir / "bad.mcap");
  const std::uint64_t valid = third.chunk_start_offset;
  std::mt19937 rng(5);
  for (int i = 0; i < 5000; ++i) {
    b.push_back(static_cast<std::uint8_t>(rng()));
  }
  test::write_bytes(dir / "bad.mcap", b);

  const RecoverResult r = recover(dir / "bad.mcap", dir / "out.mcap", test::fast_options(1 << 20));
  const std::size_t expected = test::messages_before_chunk(dir / "in.mcap", 2);
  EXPECT_EQ(r.messages_kept, expected);
  EXPECT_EQ(r.bytes_dropped, b.size() - valid);
  ASSERT_TRUE(r.stop.has_value());
  EXPECT_EQ(r.stop->offset(), valid);
  EXPECT_EQ(read_file(dir / "out.mcap").messages, first_n(s.messages, expected));
}

// A compressed recording cut inside its third chunk: the first two come back, into a file
// compressed as asked (or not).
TEST(McapRecover, RecoversACompressedFileCutShort) {
  for (Compression in_c : {Compression::zstd, Compression::lz4}) {
    for (Compression out_c : {Compression::none, Compression::zstd}) {
      TempDir dir;
      WriterOptions o = test::fast_options(1000);
      o.compression = in_c;
      const test::Sample s = test::write_sample(dir / "in.mcap", o, 300);
      const ChunkIndex third = test::write_cut_in_chunk(dir / "in.mcap", dir / "cut.mcap", 2, 40);
      WriterOptions out_options = test::fast_options(1 << 20);
      out_options.compression = out_c;
      const RecoverResult r = recover(dir / "cut.mcap", dir / "out.mcap", out_options);
      EXPECT_EQ(r.input_chunks, (std::map<std::string, std::uint64_t>{{std::string(compression_name(in_c)), 2}}));
      EXPECT_EQ(r.output_compression, out_c);
      const std::size_t expected = test::messages_before_chunk(dir / "in.mcap", 2);
      EXPECT_EQ(r.messages_kept, expected);
      EXPECT_EQ(r.chunks_kept, 2u);
      EXPECT_EQ(r.stop->offset(), third.chunk_start_offset);
      const FileContents got = read_file(dir / "out.mcap");
      EXPECT_EQ(got.messages, first_n(s.messages, expected));
      const auto out_summary = McapReader(dir / "out.mcap").read_summary();  // held: the loop reads into it
      ASSERT_TRUE(out_summary.has_value());
      for (const ChunkIndex& ci : out_summary->chunk_indexes) {
        EXPECT_EQ(ci.compression, compression_name(out_c));
      }
    }
  }
}

TEST(McapRecover, RefusesToOverwriteItsInput) {
  TempDir dir;
  test::write_sample(dir / "in.mcap", test::fast_options(1000), 10);
  EXPECT_THROW(recover(dir / "in.mcap", dir / "in.mcap"), std::invalid_argument);
  EXPECT_EQ(read_file(dir / "in.mcap").messages.size(), 10u);
}

// Two channels on one topic (two publishers, or another tool's file) come back as two channels,
// each with its own messages; a private record cannot be kept and is counted as dropped.
TEST(McapRecover, KeepsTwoChannelsOnOneTopicAndCountsWhatItDrops) {
  TempDir dir;
  const Message a{1, 0, 10, 10, {1}};
  const Message b{2, 0, 11, 11, {2, 2}};
  const Message c{1, 1, 12, 12, {3, 3, 3}};
  test::FileBuilder()
      .record(Schema{1, "m::A", "omgidl", {'x'}})
      .record(Channel{1, 1, "/shared", "cdr", {{"publisher", "one"}}})
      .record(Channel{2, 1, "/shared", "cdr", {{"publisher", "two"}}})
      .chunk({a, b, OpaqueRecord{0x81, {5}}, c})
      .record(OpaqueRecord{0x81, {6}})
      .write(dir / "in.mcap");
  const RecoverResult r = recover(dir / "in.mcap", dir / "out.mcap", test::fast_options(1000));
  EXPECT_TRUE(r.input_complete);
  EXPECT_EQ(r.channels_kept, 2u);
  EXPECT_EQ(r.messages_kept, 3u);
  EXPECT_EQ(r.records_dropped, (std::map<std::uint8_t, std::uint64_t>{{0x81, 2}}));
  EXPECT_FALSE(r.kept_everything());
  const FileContents out = read_file(dir / "out.mcap");
  ASSERT_EQ(out.channels.size(), 2u);
  EXPECT_EQ(out.channels.at(1).metadata.at("publisher"), "one");
  EXPECT_EQ(out.channels.at(2).metadata.at("publisher"), "two");
  EXPECT_EQ(out.channels.at(2).topic, "/shared");
  EXPECT_EQ(out.messages, (std::vector<Message>{a, b, c}));
  EXPECT_TRUE(out.status.skipped_records.empty());
}

// Attachments and metadata come back; a complete input loses nothing, a cut one says so.
TEST(McapRecover, KeepsAttachmentsAndMetadata) {
  TempDir dir;
  Attachment att{7, 8, "notes.txt", "text/plain", {'h', 'i'}, 0};
  test::Sample s;
  {
    McapWriter w(dir / "in.mcap", test::fast_options(1000));
    s = test::register_sample(w);
    w.write_attachment(att);
    for (std::uint64_t i = 0; i < 300; ++i) {
      const Message m = test::sample_message(i);
      w.write_message(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
    }
    w.close();
  }
  att.crc = attachment_crc(att);
  const RecoverResult whole = recover(dir / "in.mcap", dir / "whole.mcap", test::fast_options(1000));
  EXPECT_TRUE(whole.kept_everything());
  EXPECT_EQ(whole.attachments_kept, 1u);
  EXPECT_EQ(whole.metadata_kept, s.metadata.size());
  const FileContents out = read_file(dir / "whole.mcap");
  EXPECT_EQ(out.attachments, std::vector<Attachment>{att});
  EXPECT_EQ(out.metadata, s.metadata);
  EXPECT_EQ(out.statistics->attachment_count, 1u);
  EXPECT_EQ(McapReader(dir / "whole.mcap").read_summary()->attachment_indexes.size(), 1u);

  Bytes b = test::read_bytes(dir / "in.mcap");
  b.resize(b.size() - 100);  // into the summary: the data section is all there, the file is not complete
  test::write_bytes(dir / "cut.mcap", b);
  const RecoverResult cut = recover(dir / "cut.mcap", dir / "fixed.mcap", test::fast_options(1000));
  EXPECT_FALSE(cut.kept_everything());
  EXPECT_GT(cut.bytes_dropped, 0u);
  EXPECT_EQ(cut.attachments_kept, 1u);
  EXPECT_EQ(cut.messages_kept, 300u);
  EXPECT_EQ(read_file(dir / "fixed.mcap").attachments, std::vector<Attachment>{att});
}

// A file that ends right after a complete chunk (a kill between two writes) lost only its index
// and summary: nothing of it is dropped.
TEST(McapRecover, ACutAtARecordBoundaryDropsNothing) {
  TempDir dir;
  const test::Sample s = test::write_sample(dir / "in.mcap", test::fast_options(1000), 300);
  test::write_cut_in_chunk(dir / "in.mcap", dir / "cut.mcap", 2, 0);
  const RecoverResult r = recover(dir / "cut.mcap", dir / "out.mcap", test::fast_options(1 << 20));
  EXPECT_FALSE(r.input_complete);
  EXPECT_EQ(r.bytes_dropped, 0u);
  EXPECT_TRUE(r.kept_everything());
  EXPECT_EQ(read_file(dir / "out.mcap").messages,
            first_n(s.messages, test::messages_before_chunk(dir / "in.mcap", 2)));
}

}  // namespace
}  // namespace qvsim::mcap
