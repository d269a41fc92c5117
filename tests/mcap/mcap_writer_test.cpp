#include "mcap/mcap_writer.hpp"

#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zstd.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <thread>

#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_recover.hpp"
#include "mcap_test_support.hpp"

namespace qvsim::mcap {
namespace {

using test::fast_options;
using test::Sample;
using test::TempDir;

std::uint64_t le_at(const Bytes& b, std::size_t at, int width) {
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i) {
    v |= static_cast<std::uint64_t>(b[at + static_cast<std::size_t>(i)]) << (8 * i);
  }
  return v;
}

void expect_contents(const FileContents& got, const Sample& s) {
  ASSERT_EQ(got.schemas.size(), s.schemas.size());
  for (const Schema& schema : s.schemas) {
    EXPECT_EQ(got.schemas.at(schema.id), schema);
  }
  ASSERT_EQ(got.channels.size(), s.channels.size());
  for (const Channel& channel : s.channels) {
    EXPECT_EQ(got.channels.at(channel.id), channel);
  }
  EXPECT_EQ(got.metadata, s.metadata);
  ASSERT_EQ(got.messages.size(), s.messages.size());
  for (std::size_t i = 0; i < s.messages.size(); ++i) {
    ASSERT_EQ(got.messages[i], s.messages[i]) << "message " << i;
  }
}

// Statistics the test computes from what it wrote, to compare with the file's summary.
Statistics expected_statistics(const Sample& s, std::uint32_t chunk_count) {
  Statistics st;
  st.message_count = s.messages.size();
  st.schema_count = static_cast<std::uint16_t>(s.schemas.size());
  st.channel_count = static_cast<std::uint32_t>(s.channels.size());
  st.metadata_count = static_cast<std::uint32_t>(s.metadata.size());
  st.chunk_count = chunk_count;
  for (const Channel& c : s.channels) {
    st.channel_message_counts[c.id] = 0;
  }
  if (!s.messages.empty()) {
    st.message_start_time_ns = s.messages.front().log_time_ns;
    st.message_end_time_ns = s.messages.front().log_time_ns;
  }
  for (const Message& m : s.messages) {
    st.message_start_time_ns = std::min(st.message_start_time_ns, m.log_time_ns);
    st.message_end_time_ns = std::max(st.message_end_time_ns, m.log_time_ns);
    ++st.channel_message_counts[m.channel_id];
  }
  return st;
}

TEST(McapWriter, RoundTripEveryFieldAndSummary) {
  TempDir dir;
  const auto path = dir / "run.mcap";
  const Sample s = test::write_sample(path, fast_options(2000), 600);

  const FileContents got = read_file(path, ReadMode::strict);
  EXPECT_TRUE(got.status.complete);
  EXPECT_EQ(got.status.unreadable_bytes(), 0u);
  ASSERT_TRUE(got.header.has_value());
  EXPECT_EQ(got.header->library, "qvsim_mcap");
  expect_contents(got, s);
  EXPECT_GT(got.chunk_count, 5u);

  McapReader reader(path);
  const std::optional<Summary> summary = reader.read_summary();
  ASSERT_TRUE(summary.has_value());
  ASSERT_TRUE(summary->statistics.has_value());
  EXPECT_EQ(*summary->statistics, expected_statistics(s, static_cast<std::uint32_t>(got.chunk_count)));
  EXPECT_EQ(summary->statistics->channel_message_counts.at(1), 200u);
  EXPECT_EQ(summary->statistics->message_start_time_ns, test::kT0Ns);
  EXPECT_EQ(summary->statistics->message_end_time_ns, test::kT0Ns + 599 * 1'000'000);
  EXPECT_EQ(summary->schemas, got.schemas);
  EXPECT_EQ(summary->channels, got.channels);

  // Through the index: chunk by chunk, then metadata by metadata index.
  ASSERT_EQ(summary->chunk_indexes.size(), got.chunk_count);
  std::vector<Message> indexed;
  for (const ChunkIndex& ci : summary->chunk_indexes) {
    EXPECT_EQ(ci.compression, "");
    EXPECT_EQ(ci.compressed_size, ci.uncompressed_size);
    for (Message& m : reader.read_chunk_messages(ci)) {
      EXPECT_GE(m.log_time_ns, ci.message_start_time_ns);
      EXPECT_LE(m.log_time_ns, ci.message_end_time_ns);
      indexed.push_back(std::move(m));
    }
  }
  EXPECT_EQ(indexed, s.messages);
  ASSERT_EQ(summary->metadata_indexes.size(), s.metadata.size());
  for (std::size_t i = 0; i < s.metadata.size(); ++i) {
    EXPECT_EQ(summary->metadata_indexes[i].name, s.metadata[i].name);
    EXPECT_EQ(reader.read_metadata(summary->metadata_indexes[i]), s.metadata[i]);
  }
}

// Checks the pointers of the index against the bytes they point at, read straight from the file.
TEST(McapWriter, IndexesAndSummaryOffsetsPointAtTheirRecords) {
  TempDir dir;
  const auto path = dir / "run.mcap";
  const Sample s = test::write_sample(path, fast_options(1500), 200);
  const Bytes file = test::read_bytes(path);
  ASSERT_GE(file.size(), 16u);
  EXPECT_TRUE(std::equal(kMagic.begin(), kMagic.end(), file.begin()));
  EXPECT_TRUE(std::equal(kMagic.begin(), kMagic.end(), file.end() - 8));

  McapReader reader(path);
  const Summary summary = reader.read_summary().value();
  for (const ChunkIndex& ci : summary.chunk_indexes) {
    ASSERT_EQ(file[ci.chunk_start_offset], 0x06);
    EXPECT_EQ(le_at(file, ci.chunk_start_offset + 1, 8) + kRecordPrefixBytes, ci.chunk_length);
    // Uncompressed chunk: records start after 3 x u64, u32 CRC, empty string, u64 length.
    const std::uint64_t records = ci.chunk_start_offset + kRecordPrefixBytes + 8 + 8 + 8 + 4 + 4 + 8;
    std::uint64_t index_bytes = 0;
    for (const auto& [channel_id, offset] : ci.message_index_offsets) {
      ASSERT_EQ(file[offset], 0x07);
      const std::uint64_t length = le_at(file, offset + 1, 8);
      index_bytes += kRecordPrefixBytes + length;
      EXPECT_EQ(le_at(file, offset + 9, 2), channel_id);
      const std::uint64_t entries = le_at(file, offset + 11, 4) / 16;
      for (std::uint64_t e = 0; e < entries; ++e) {
        const std::uint64_t log_time = le_at(file, offset + 15 + 16 * e, 8);
        const std::uint64_t message_at = records + le_at(file, offset + 15 + 16 * e + 8, 8);
        ASSERT_EQ(file[message_at], 0x05);
        EXPECT_EQ(le_at(file, message_at + 9, 2), channel_id);
        EXPECT_EQ(le_at(file, message_at + 9 + 2 + 4, 8), log_time);
      }
    }
    EXPECT_EQ(index_bytes, ci.message_index_length);
  }
  // Summary offsets: each group is a run of records with its opcode, back to back.
  std::map<std::uint8_t, int> groups;
  for (const SummaryOffset& so : summary.summary_offsets) {
    ++groups[so.group_opcode];
    std::uint64_t at = so.group_start;
    while (at < so.group_start + so.group_length) {
      ASSERT_EQ(file[at], so.group_opcode);
      at += kRecordPrefixBytes + le_at(file, at + 1, 8);
    }
    EXPECT_EQ(at, so.group_start + so.group_length);
  }
  EXPECT_EQ(groups, (std::map<std::uint8_t, int>{{0x03, 1}, {0x04, 1}, {0x08, 1}, {0x0B, 1}, {0x0D, 1}}));
}

// Compressed chunks: the Chunk's fields and its index say what is stored and what it decodes to,
// checked with the libraries' own one-shot decoders; the message indexes point into the
// uncompressed records, as the spec has them.
TEST(McapWriter, CompressedChunksAreIndexedByWhatTheyStore) {
  for (Compression c : {Compression::zstd, Compression::lz4}) {
    TempDir dir;
    const auto path = dir / "run.mcap";
    WriterOptions o = fast_options(1500);
    o.compression = c;
    const Sample s = test::write_sample(path, o, 200);
    const Bytes file = test::read_bytes(path);
    McapReader reader(path);
    const Summary summary = reader.read_summary().value();
    ASSERT_GE(summary.chunk_indexes.size(), 5u);
    const std::string name(compression_name(c));
    std::uint64_t stored_total = 0;
    std::uint64_t uncompressed_total = 0;
    for (const ChunkIndex& ci : summary.chunk_indexes) {
      const std::uint64_t at = ci.chunk_start_offset + kRecordPrefixBytes;
      EXPECT_EQ(ci.compression, name);
      EXPECT_EQ(le_at(file, at + 16, 8), ci.uncompressed_size);
      ASSERT_EQ(le_at(file, at + 28, 4), name.size());
      EXPECT_EQ(std::string(file.begin() + static_cast<std::ptrdiff_t>(at + 32),
                            file.begin() + static_cast<std::ptrdiff_t>(at + 32 + name.size())),
                name);
      const std::uint64_t stored_at = at + 32 + name.size() + 8;
      EXPECT_EQ(le_at(file, stored_at - 8, 8), ci.compressed_size);
      EXPECT_EQ(stored_at + ci.compressed_size, ci.chunk_start_offset + ci.chunk_length);
      Bytes records(ci.uncompressed_size + 1);
      const std::uint8_t* stored = file.data() + stored_at;
      std::size_t produced = 0;
      if (c == Compression::zstd) {
        produced = ZSTD_decompress(records.data(), records.size(), stored, ci.compressed_size);
      } else {
        LZ4F_dctx* dctx = nullptr;
        ASSERT_FALSE(LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION)));
        produced = records.size();
        std::size_t in = ci.compressed_size;
        EXPECT_EQ(LZ4F_decompress(dctx, records.data(), &produced, stored, &in, nullptr), 0u);
        LZ4F_freeDecompressionContext(dctx);
      }
      ASSERT_EQ(produced, ci.uncompressed_size);
      EXPECT_EQ(crc32(std::span(records).first(produced)), le_at(file, at + 24, 4));
      for (const auto& [channel_id, offset] : ci.message_index_offsets) {
        const std::uint64_t entries = le_at(file, offset + 11, 4) / 16;
        for (std::uint64_t e = 0; e < entries; ++e) {
          const std::uint64_t message_at = le_at(file, offset + 15 + 16 * e + 8, 8);
          ASSERT_EQ(records[message_at], 0x05);
          EXPECT_EQ(le_at(records, message_at + 9, 2), channel_id);
          EXPECT_EQ(le_at(records, message_at + 15, 8), le_at(file, offset + 15 + 16 * e, 8));
        }
      }
      stored_total += ci.compressed_size;
      uncompressed_total += ci.uncompressed_size;
    }
    EXPECT_LT(stored_total, uncompressed_total) << name;
    expect_contents(read_file(path), s);
  }
}

TEST(McapWriter, SizeTriggerBoundsTheBufferedChunk) {
  TempDir dir;
  constexpr std::uint64_t kChunk = 1024;
  McapWriter w(dir / "run.mcap", fast_options(kChunk));
  test::register_sample(w);
  std::uint64_t largest = 0;
  std::uint64_t record_bytes = 0;
  std::uint64_t largest_record = 0;
  for (std::uint64_t i = 0; i < 3000; ++i) {
    const Message m = test::sample_message(i);
    w.write_message(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
    largest = std::max(largest, w.progress().buffered_bytes);
    const std::uint64_t record = kRecordPrefixBytes + 2 + 4 + 8 + 8 + m.data.size();
    record_bytes += record;
    largest_record = std::max(largest_record, record);
  }
  // The chunk closes as soon as it reaches the size, so between calls less than that is held...
  EXPECT_LT(largest, kChunk);
  // ...and every closed chunk holds at least kChunk and less than kChunk + one message.
  const WriterProgress p = w.progress();
  EXPECT_EQ(p.messages_written, 3000u);
  EXPECT_LE(p.chunks_flushed, record_bytes / kChunk);
  EXPECT_GE(p.chunks_flushed, (record_bytes - p.buffered_bytes) / (kChunk + largest_record));
  w.close();
  EXPECT_EQ(read_file(dir / "run.mcap").messages.size(), 3000u);
}

TEST(McapWriter, AgeTriggerFlushesAnIdleChunkAndThePrefixIsReadable) {
  TempDir dir;
  const auto path = dir / "run.mcap";
  WriterOptions o = fast_options(1 << 20);
  o.flush_period = std::chrono::milliseconds(200);
  McapWriter w(path, o);
  const Sample s = test::register_sample(w);
  const Message m = test::sample_message(0);
  // The chunk's age counts from its first message, which lies between written_from and
  // written_by. So a flush_if_due() that leaves the chunk open must have started less than
  // flush_period after written_by, and the one that closes it must have ended at least
  // flush_period after written_from, however late a loaded machine runs each call. Poll until
  // the chunk is closed (it must be, well within the bound).
  using Clock = std::chrono::steady_clock;
  const Clock::time_point written_from = Clock::now();
  w.write_message(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
  const Clock::time_point written_by = Clock::now();
  const Clock::time_point give_up = written_by + std::chrono::seconds(5);
  int calls = 0;
  for (;; std::this_thread::sleep_for(std::chrono::milliseconds(5))) {
    const Clock::time_point call_from = Clock::now();
    w.flush_if_due();
    const Clock::time_point call_by = Clock::now();
    ++calls;
    if (w.progress().messages_flushed > 0) {
      EXPECT_GE(call_by - written_from, o.flush_period) << "flushed too young, call " << calls;
      break;
    }
    EXPECT_LT(call_from - written_by, o.flush_period) << "old enough but not flushed, call " << calls;
    ASSERT_LT(call_from, give_up) << "never flushed";
  }
  EXPECT_EQ(w.progress().messages_flushed, 1u);

  // While the writer is still open the file is already a self-describing prefix.
  const FileContents got = read_file(path, ReadMode::tolerant);
  EXPECT_FALSE(got.status.complete);
  EXPECT_EQ(got.status.unreadable_bytes(), 0u);
  ASSERT_TRUE(got.status.stop.has_value());
  EXPECT_NE(got.status.stop->reason().find("without a Footer"), std::string::npos);
  ASSERT_EQ(got.messages.size(), 1u);
  EXPECT_EQ(got.messages[0], m);
  EXPECT_EQ(got.schemas.size(), 3u);
  EXPECT_EQ(got.channels.size(), 3u);
  EXPECT_EQ(got.metadata, s.metadata);
  EXPECT_THROW(read_file(path, ReadMode::strict), McapError);
  w.close();
  EXPECT_TRUE(read_file(path, ReadMode::strict).status.complete);
}

TEST(McapWriter, SplitBySizeGivesCompleteSelfContainedFiles) {
  TempDir dir;
  WriterOptions o = fast_options(1024);
  o.split_size_bytes = 8 * 1024;
  McapWriter w(dir / "run.mcap", o);
  Sample s = test::register_sample(w);
  for (std::uint64_t i = 0; i < 2000; ++i) {
    Message m = test::sample_message(i);
    w.write_message(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
    s.messages.push_back(std::move(m));
  }
  w.close();

  const std::vector<std::filesystem::path> paths = w.paths();
  ASSERT_GE(paths.size(), 5u);
  EXPECT_EQ(paths[0], dir / "run.mcap");
  EXPECT_EQ(paths[1], dir / "run_001.mcap");
  EXPECT_EQ(paths[2], dir / "run_002.mcap");
  std::vector<Message> all;
  for (const auto& p : paths) {
    const FileContents f = read_file(p, ReadMode::strict);
    EXPECT_TRUE(f.status.complete) << p;
    EXPECT_EQ(f.metadata, s.metadata) << p;
    EXPECT_EQ(f.schemas.size(), 3u) << p;
    EXPECT_EQ(f.channels.size(), 3u) << p;
    // A file is split after the chunk that reached the size: at most one chunk plus summary over.
    EXPECT_LT(std::filesystem::file_size(p), o.split_size_bytes + 4 * 1024) << p;
    Sample part = s;
    part.messages = f.messages;
    ASSERT_TRUE(f.statistics.has_value());
    EXPECT_EQ(*f.statistics, expected_statistics(part, static_cast<std::uint32_t>(f.chunk_count))) << p;
    McapReader reader(p);
    const Summary summary = reader.read_summary().value();
    ASSERT_EQ(summary.metadata_indexes.size(), s.metadata.size()) << p;
    for (std::size_t i = 0; i < s.metadata.size(); ++i) {
      EXPECT_EQ(reader.read_metadata(summary.metadata_indexes[i]), s.metadata[i]) << p;
    }
    all.insert(all.end(), f.messages.begin(), f.messages.end());
  }
  EXPECT_EQ(all, s.messages);
}

TEST(McapWriter, SplitByDurationOfLogTime) {
  TempDir dir;
  WriterOptions o = fast_options(1 << 20);
  o.split_duration_ns = 1'000'000'000;
  McapWriter w(dir / "run.mcap", o);
  test::register_sample(w);
  for (std::uint64_t i = 0; i < 35; ++i) {  // 100 ms apart: 0 .. 3.4 s
    w.write_message(1, static_cast<std::uint32_t>(i), test::kT0Ns + i * 100'000'000, test::kT0Ns + i * 100'000'000,
                    test::payload(i));
  }
  w.close();
  ASSERT_EQ(w.paths().size(), 4u);
  std::uint64_t total = 0;
  for (const auto& p : w.paths()) {
    const FileContents f = read_file(p);
    ASSERT_FALSE(f.messages.empty());
    EXPECT_LT(f.messages.back().log_time_ns - f.messages.front().log_time_ns, o.split_duration_ns);
    total += f.messages.size();
  }
  EXPECT_EQ(total, 35u);
}

TEST(McapWriter, RejectsMisuse) {
  TempDir dir;
  McapWriter w(dir / "run.mcap", fast_options(1024));
  const SchemaId a = w.add_omgidl_schema("m::A", "module m { struct A { long x; }; };");
  EXPECT_EQ(w.add_omgidl_schema("m::A", "module m { struct A { long x; }; };"), a);  // identical: same id
  const SchemaId b = w.add_omgidl_schema("m::B", "module m { struct B { long y; }; };");
  EXPECT_NE(a, b);
  const ChannelId c = w.add_channel("/a", a);
  EXPECT_EQ(w.add_channel("/a", a), c);
  EXPECT_THROW(w.add_channel("/a", b), std::invalid_argument);  // one channel per topic
  const ChannelId further = w.add_further_channel("/a", a, "cdr", {});  // unless asked for: the spec allows it
  EXPECT_NE(further, c);
  EXPECT_NE(w.add_further_channel("/a", a, "cdr", {}), further);  // one more each time
  EXPECT_THROW(w.add_further_channel("/a", 9, "cdr", {}), std::invalid_argument);
  EXPECT_THROW(w.add_channel("/z", 9), std::invalid_argument);  // unknown schema
  EXPECT_THROW(w.write_message(7, 0, 1, 1, Bytes{1}), std::invalid_argument);
  w.close();
  w.close();  // idempotent
  EXPECT_THROW(w.write_message(c, 0, 1, 1, Bytes{1}), std::logic_error);
}

// A real crash: a child process records with a 50 ms flush period and reports through a pipe
// how many messages its writer has handed to the kernel; the parent kills it with SIGKILL in
// the middle of the run. The file must then hold every reported message (and possibly more,
// flushed after the last report), intact and in order, and recover() must make it complete.
TEST(McapWriter, SurvivesSigkillMidRun) {
  TempDir dir;
  const auto path = dir / "crash.mcap";
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    try {
      WriterOptions o;  // default durability (fsync per chunk), short age trigger
      o.flush_period = std::chrono::milliseconds(50);
      McapWriter w(path, o);
      test::register_sample(w);
      std::uint64_t reported = 0;
      for (std::uint64_t i = 0; i < 200'000; ++i) {
        const Message m = test::sample_message(i);
        w.write_message(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
        const std::uint64_t flushed = w.progress().messages_flushed;
        if (flushed != reported) {
          reported = flushed;
          if (::write(fds[1], &reported, sizeof reported) != sizeof reported) {
            ::_exit(3);
          }
        }
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(0);  // not reached in time: the parent kills it first
  }
  ::close(fds[1]);
  std::uint64_t last = 0;
  int reports = 0;
  while (reports < 6) {  // let about six chunks (~300 ms) reach the file, then kill
    ASSERT_EQ(::read(fds[0], &last, sizeof last), static_cast<ssize_t>(sizeof last));
    ++reports;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(25));  // kill mid-chunk, not right after a flush
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int wstatus = 0;
  ASSERT_EQ(::waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(wstatus));
  EXPECT_EQ(WTERMSIG(wstatus), SIGKILL);
  std::uint64_t more = 0;
  while (::read(fds[0], &more, sizeof more) == static_cast<ssize_t>(sizeof more)) {
    last = more;  // reports written before the kill landed
  }
  ::close(fds[0]);
  ASSERT_GT(last, 0u);

  const FileContents got = read_file(path, ReadMode::tolerant);
  RecordProperty("messages_reported_flushed", std::to_string(last));
  RecordProperty("messages_in_file", std::to_string(got.messages.size()));
  RecordProperty("unreadable_bytes", std::to_string(got.status.unreadable_bytes()));
  EXPECT_FALSE(got.status.complete);
  ASSERT_GE(got.messages.size(), last);
  for (std::size_t i = 0; i < got.messages.size(); ++i) {
    ASSERT_EQ(got.messages[i], test::sample_message(i)) << "message " << i;
  }
  EXPECT_EQ(got.schemas.size(), 3u);
  EXPECT_EQ(got.metadata, test::sample_metadata());

  const auto fixed = dir / "crash_recovered.mcap";
  const RecoverResult r = recover(path, fixed, fast_options(1 << 20));
  EXPECT_EQ(r.messages_kept, got.messages.size());
  EXPECT_EQ(r.bytes_dropped, got.status.unreadable_bytes());
  const FileContents again = read_file(fixed, ReadMode::strict);
  EXPECT_TRUE(again.status.complete);
  EXPECT_EQ(again.messages, got.messages);
  EXPECT_EQ(again.statistics.value().message_count, got.messages.size());
}

}  // namespace
}  // namespace qvsim::mcap
