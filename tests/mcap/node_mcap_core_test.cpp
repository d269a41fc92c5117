// Our files read by Foxglove's reader: tests/mcap/node/check_mcap.mjs runs @mcap/core (pinned in
// package-lock.json) over a file this test writes and prints what it found; the test compares
// that with what it wrote. Skips when node or the npm packages are missing.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <sstream>

#include "../support/node_tooling.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_recover.hpp"
#include "mcap_test_support.hpp"

namespace qvsim::mcap {
namespace {

using test::TempDir;

struct NodeRun final {
  int exit_code = -1;
  std::vector<std::vector<std::string>> lines;  ///< stdout, split on spaces
  std::string stderr_text;
};

NodeRun run_check(const TempDir& dir, const std::filesystem::path& file) {
  const auto err = dir / "node_stderr.txt";
  const std::string cmd = std::string("'") + QVSIM_NODE_EXECUTABLE + "' '" + QVSIM_MCAP_NODE_DIR +
                          "/check_mcap.mjs' '" + file.string() + "' 2>'" + err.string() + "'";
  NodeRun run;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    return run;
  }
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) {
    out.append(buf, n);
  }
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) {
      w.push_back(word);
    }
    run.lines.push_back(std::move(w));
  }
  const Bytes e = test::read_bytes(err);
  run.stderr_text.assign(e.begin(), e.end());
  return run;
}

/// Lines starting with `a b`, without those two words.
std::vector<std::vector<std::string>> facts(const NodeRun& run, const std::string& a, const std::string& b) {
  std::vector<std::vector<std::string>> out;
  for (const auto& l : run.lines) {
    if (l.size() >= 2 && l[0] == a && l[1] == b) {
      out.emplace_back(l.begin() + 2, l.end());
    }
  }
  return out;
}

std::string fact(const NodeRun& run, const std::string& a, const std::string& b) {
  const auto f = facts(run, a, b);
  return f.size() == 1 && f[0].size() == 1 ? f[0][0] : "<missing>";
}

struct PerTopic final {
  std::uint64_t count = 0;
  Crc32 crc;  ///< of the payloads concatenated in file order
};

std::map<std::string, PerTopic> per_topic(const test::Sample& s, std::size_t n_messages) {
  std::map<std::string, PerTopic> out;
  for (std::size_t i = 0; i < n_messages; ++i) {
    const Message& m = s.messages[i];
    PerTopic& t = out[s.channels.at(m.channel_id - 1u).topic];
    ++t.count;
    t.crc.update(m.data);
  }
  return out;
}

// Every test starts with it (tests/support/node_tooling.hpp).
#define QVSIM_REQUIRE_NODE() QVSIM_REQUIRE_NODE_TOOLING(QVSIM_NODE_EXECUTABLE, QVSIM_MCAP_NODE_DIR)

/// Writes the sample with `compression` and checks everything @mcap/core finds in it, linearly
/// and through the index, against what was written.
void expect_foxglove_reads_sample(Compression compression);

// Uncompressed and with each compression: @mcap/core (with Foxglove's wasm zstd and lz4
// decoders) gets every message, payload byte for byte, on the right topics.
TEST(NodeMcapCore, FoxgloveReaderDecodesOurFile) {
  QVSIM_REQUIRE_NODE();
  for (Compression compression : {Compression::none, Compression::zstd, Compression::lz4}) {
    SCOPED_TRACE(std::string("chunk compression ") + std::string(compression_config_name(compression)));
    expect_foxglove_reads_sample(compression);
  }
}

// What @mcap/core re-wrote with zstd and with lz4 (its McapWriter, chunks compressed by the
// npm codecs in tests/mcap/node/codecs.mjs) our reader reads as the original: the same records
// in every chunk compressed as asked, through the linear scan and through the index.
TEST(NodeMcapCore, OurReaderReadsWhatFoxgloveRewroteCompressed) {
  QVSIM_REQUIRE_NODE();
  TempDir dir;
  const auto path = dir / "run.mcap";
  const test::Sample s = test::write_sample(path, test::fast_options(2000), 3000);
  const FileContents original = read_file(path);
  for (const char* compression : {"zstd", "lz4"}) {
    SCOPED_TRACE(compression);
    const auto out = dir / (std::string(compression) + ".mcap");
    const std::string cmd = std::string("'") + QVSIM_NODE_EXECUTABLE + "' '" + QVSIM_MCAP_NODE_DIR +
                            "/rewrite_mcap.mjs' '" + path.string() + "' '" + out.string() + "' " + compression;
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const FileContents got = read_file(out);
    ASSERT_TRUE(got.status.complete);
    EXPECT_EQ(got.header->library, "qvsim_mcap; rewritten by @mcap/core");
    EXPECT_EQ(got.messages, original.messages);  // ids too: both number from 1 in order of appearance
    EXPECT_EQ(got.channels, original.channels);
    EXPECT_EQ(got.schemas, original.schemas);
    EXPECT_EQ(got.metadata, original.metadata);
    ASSERT_TRUE(got.statistics.has_value());
    EXPECT_EQ(got.statistics->message_count, 3000u);
    EXPECT_EQ(got.statistics->channel_message_counts, original.statistics->channel_message_counts);
    McapReader reader(out);
    const Summary summary = reader.read_summary().value();
    ASSERT_GE(summary.chunk_indexes.size(), 1u);
    std::vector<Message> indexed;
    for (const ChunkIndex& ci : summary.chunk_indexes) {
      EXPECT_EQ(ci.compression, compression);
      EXPECT_LT(ci.compressed_size, ci.uncompressed_size);
      const std::vector<Message> m = reader.read_chunk_messages(ci);
      indexed.insert(indexed.end(), m.begin(), m.end());
    }
    EXPECT_EQ(indexed.size(), s.messages.size());
  }
}

void expect_foxglove_reads_sample(Compression compression) {
  TempDir dir;
  const auto path = dir / "run.mcap";
  WriterOptions options = test::fast_options(2000);
  options.compression = compression;
  const test::Sample s = test::write_sample(path, options, 600);
  const NodeRun run = run_check(dir, path);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;

  EXPECT_EQ(fact(run, "stream", "complete"), "true");
  EXPECT_EQ(fact(run, "stream", "messages"), "600");
  EXPECT_EQ(fact(run, "stream", "data_section_crc"), "ok");
  EXPECT_EQ(fact(run, "indexed", "messages"), "600");
  const auto expected = per_topic(s, s.messages.size());
  const auto stream_channels = facts(run, "stream", "channel");
  ASSERT_EQ(stream_channels.size(), 3u);
  const std::vector<test::SampleTopic> topics = test::sample_topics();
  for (const auto& c : stream_channels) {
    ASSERT_EQ(c.size(), 6u);
    const test::SampleTopic* topic = nullptr;
    for (const test::SampleTopic& t : topics) {
      if (t.topic == c[0]) {
        topic = &t;
      }
    }
    ASSERT_NE(topic, nullptr) << c[0];
    EXPECT_EQ(c[1], topic->type_name);
    EXPECT_EQ(c[2], "omgidl");
    EXPECT_EQ(c[3], "cdr");
    EXPECT_EQ(c[4], std::to_string(expected.at(c[0]).count));
    EXPECT_EQ(c[5], std::to_string(expected.at(c[0]).crc.value())) << "payload bytes differ on " << c[0];
  }
  const auto indexed_channels = facts(run, "indexed", "channel");
  ASSERT_EQ(indexed_channels.size(), 3u);
  for (const auto& c : indexed_channels) {
    ASSERT_EQ(c.size(), 3u);
    EXPECT_EQ(c[1], std::to_string(expected.at(c[0]).count));
    EXPECT_EQ(c[2], std::to_string(expected.at(c[0]).crc.value()));
  }
  const auto stats = facts(run, "indexed", "statistics");
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0], (std::vector<std::string>{"600", std::to_string(s.messages.front().log_time_ns),
                                                 std::to_string(s.messages.back().log_time_ns)}));
  const auto metadata = facts(run, "indexed", "metadata");
  ASSERT_EQ(metadata.size(), 2u);
  EXPECT_EQ(metadata[0], (std::vector<std::string>{"scenario", "2"}));
  EXPECT_EQ(metadata[1], (std::vector<std::string>{"versions", "2"}));
}

// A file cut inside a chunk (as a kill leaves it): Foxglove's stream reader sees exactly the
// messages our tolerant reader keeps, and the recovered file opens in its indexed reader.
TEST(NodeMcapCore, FoxgloveReaderAgreesOnACutFileAndItsRecovery) {
  QVSIM_REQUIRE_NODE();
  TempDir dir;
  const auto path = dir / "run.mcap";
  const test::Sample s = test::write_sample(path, test::fast_options(2000), 600);
  McapReader full(path);
  const ChunkIndex middle = full.read_summary().value().chunk_indexes.at(5);
  Bytes b = test::read_bytes(path);
  b.resize(middle.chunk_start_offset + middle.chunk_length / 2);
  const auto cut = dir / "cut.mcap";
  test::write_bytes(cut, b);

  const FileContents ours = read_file(cut, ReadMode::tolerant);
  ASSERT_GT(ours.messages.size(), 0u);
  const NodeRun cut_run = run_check(dir, cut);
  ASSERT_EQ(cut_run.exit_code, 0) << cut_run.stderr_text;
  EXPECT_EQ(fact(cut_run, "stream", "complete"), "false");
  EXPECT_EQ(fact(cut_run, "stream", "messages"), std::to_string(ours.messages.size()));

  const auto fixed = dir / "fixed.mcap";
  const RecoverResult r = recover(cut, fixed, test::fast_options(2000));
  ASSERT_EQ(r.messages_kept, ours.messages.size());
  const NodeRun run = run_check(dir, fixed);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_EQ(fact(run, "stream", "complete"), "true");
  EXPECT_EQ(fact(run, "stream", "data_section_crc"), "ok");
  EXPECT_EQ(fact(run, "indexed", "messages"), std::to_string(ours.messages.size()));
  const auto expected = per_topic(s, ours.messages.size());
  for (const auto& c : facts(run, "indexed", "channel")) {
    ASSERT_EQ(c.size(), 3u);
    EXPECT_EQ(c[1], std::to_string(expected.at(c[0]).count));
    EXPECT_EQ(c[2], std::to_string(expected.at(c[0]).crc.value()));
  }
}

// What Foxglove's writer puts in a file and ours does not (tests/mcap/node/write_features.mjs:
// two channels on one topic, an attachment, zstd chunks): our reader reads all of it, recover
// keeps all of it, and @mcap/core finds all of it again in the recovered file.
TEST(NodeMcapCore, OurReaderAndRecoverKeepWhatFoxgloveWrote) {
  QVSIM_REQUIRE_NODE();
  TempDir dir;
  const auto path = dir / "features.mcap";
  const std::string cmd = std::string("'") + QVSIM_NODE_EXECUTABLE + "' '" + QVSIM_MCAP_NODE_DIR +
                          "/write_features.mjs' '" + path.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string yaml = "gain: 2\nbias: 0.25\n";
  const Bytes yaml_bytes(yaml.begin(), yaml.end());

  const FileContents got = read_file(path);
  ASSERT_TRUE(got.status.complete);
  ASSERT_EQ(got.channels.size(), 2u);
  EXPECT_EQ(got.channels.at(1).topic, "/shared");
  EXPECT_EQ(got.channels.at(2).topic, "/shared");
  EXPECT_EQ(got.channels.at(1).metadata.at("publisher"), "a");
  EXPECT_EQ(got.channels.at(2).metadata.at("publisher"), "b");
  ASSERT_EQ(got.messages.size(), 30u);
  for (std::uint8_t i = 0; i < 30; ++i) {
    const Message& m = got.messages[i];
    EXPECT_EQ(m.channel_id, 1 + i % 2);
    EXPECT_EQ(m.sequence, i);
    EXPECT_EQ(m.log_time_ns, 1000u + i);
    EXPECT_EQ(m.data, (Bytes{i, static_cast<std::uint8_t>(i + 1), static_cast<std::uint8_t>(i + 2)}));
  }
  ASSERT_EQ(got.attachments.size(), 1u);
  const Attachment& a = got.attachments[0];
  EXPECT_EQ(a.name, "calibration.yaml");
  EXPECT_EQ(a.media_type, "application/yaml");
  EXPECT_EQ(a.log_time_ns, 5u);
  EXPECT_EQ(a.create_time_ns, 6u);
  EXPECT_EQ(a.data, yaml_bytes);
  EXPECT_EQ(a.crc, attachment_crc(a));  // @mcap/core writes the CRC; the reader checked it
  ASSERT_EQ(got.metadata.size(), 1u);
  EXPECT_EQ(got.metadata[0].metadata.at("writer"), "@mcap/core");
  EXPECT_EQ(got.statistics->attachment_count, 1u);

  const auto fixed = dir / "recovered.mcap";
  const RecoverResult r = recover(path, fixed, test::fast_options(2000));
  EXPECT_TRUE(r.kept_everything());
  EXPECT_EQ(r.channels_kept, 2u);
  EXPECT_EQ(r.attachments_kept, 1u);
  EXPECT_GT(r.input_chunks.at("zstd"), 1u);
  const NodeRun run = run_check(dir, fixed);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_EQ(fact(run, "indexed", "messages"), "30");
  EXPECT_EQ(fact(run, "indexed", "attachments"), "1");
  const auto attachments = facts(run, "stream", "attachment");
  ASSERT_EQ(attachments.size(), 1u);
  EXPECT_EQ(attachments[0], (std::vector<std::string>{"calibration.yaml", "application/yaml", "19",
                                                       std::to_string(crc32(yaml_bytes))}));
  const auto channels = facts(run, "stream", "channel");
  ASSERT_EQ(channels.size(), 2u);
  for (const auto& c : channels) {
    EXPECT_EQ(c[0], "/shared");
    EXPECT_EQ(c[4], "15");
  }
  EXPECT_EQ(facts(run, "indexed", "metadata"), (std::vector<std::vector<std::string>>{{"versions", "1"}}));
}

}  // namespace
}  // namespace qvsim::mcap
