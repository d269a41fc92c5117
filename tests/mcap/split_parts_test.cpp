#include "mcap/split_parts.hpp"

#include <gtest/gtest.h>

#include "mcap_test_support.hpp"

namespace qvsim::mcap {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

WriterOptions split_options(std::uint64_t split_size_bytes) {
  WriterOptions o = test::fast_options(2000);
  o.split_size_bytes = split_size_bytes;
  return o;
}

TEST(SplitParts, NamesAndListsThePartsTheWriterWrites) {
  TempDir dir;
  EXPECT_EQ(split_part_path(dir / "run.mcap", 0), dir / "run.mcap");
  EXPECT_EQ(split_part_path(dir / "run.mcap", 1), dir / "run_001.mcap");
  EXPECT_EQ(split_part_path(dir / "run.mcap", 12), dir / "run_012.mcap");
  EXPECT_EQ(split_part_path(dir / "run.mcap", 1234), dir / "run_1234.mcap");

  const std::vector<fs::path> paths = test::write_sample(dir / "run.mcap", split_options(8000), 600).paths;
  ASSERT_GE(paths.size(), 3u);
  EXPECT_EQ(recording_parts(dir / "run.mcap"), paths);
  // A gap ends the list: what follows it is not this recording's.
  fs::rename(paths[2], dir / "elsewhere.mcap");
  EXPECT_EQ(recording_parts(dir / "run.mcap"), (std::vector<fs::path>{paths[0], paths[1]}));
}

// The parts of a split recording read as the same recording written unsplit: the same messages
// with the same ids in the same order, each schema, channel and metadata record once, the same
// statistics.
TEST(SplitParts, ASplitRecordingReadsAsTheUnsplitOne) {
  TempDir dir;
  for (Compression c : {Compression::none, Compression::zstd}) {
    SCOPED_TRACE(std::string(compression_config_name(c)));
    WriterOptions whole_options = split_options(0);
    whole_options.compression = c;
    WriterOptions split = split_options(6000);
    split.compression = c;
    const std::string name(compression_config_name(c));
    test::write_sample(dir / ("whole_" + name + ".mcap"), whole_options, 900);
    const test::Sample s = test::write_sample(dir / ("split_" + name + ".mcap"), split, 900);
    const std::vector<fs::path> parts = recording_parts(dir / ("split_" + name + ".mcap"));
    ASSERT_GE(parts.size(), 3u);

    const FileContents whole = read_file(dir / ("whole_" + name + ".mcap"));
    const FileContents got = read_parts(parts);
    EXPECT_TRUE(got.status.complete);
    EXPECT_EQ(got.messages, s.messages);
    EXPECT_EQ(got.messages, whole.messages);
    EXPECT_EQ(got.schemas, whole.schemas);
    EXPECT_EQ(got.channels, whole.channels);
    EXPECT_EQ(got.metadata, s.metadata);  // each part repeats them: once here
    EXPECT_EQ(got.chunk_count, whole.chunk_count);
    ASSERT_TRUE(got.statistics.has_value());
    EXPECT_EQ(*got.statistics, *whole.statistics);
    std::uint64_t bytes = 0;
    for (const fs::path& p : parts) {
      bytes += fs::file_size(p);
    }
    EXPECT_EQ(got.status.file_size, bytes);
    EXPECT_EQ(got.status.valid_bytes, bytes);
  }
}

// Another tool's parts need not number alike: part 2 defines the channels in another order, and
// a channel of its own. Each message still lands on its topic, under one id per channel.
TEST(SplitParts, PartsNumberedDifferentlyAreMappedByContent) {
  TempDir dir;
  const Schema sa{1, "m::A", "omgidl", {'a'}};
  const Schema sb{2, "m::B", "omgidl", {'b'}};
  test::FileBuilder()
      .record(sa)
      .record(sb)
      .record(Channel{1, 1, "/a", "cdr", {}})
      .record(Channel{2, 2, "/b", "cdr", {}})
      .record(Metadata{"versions", {{"qvsim", "1"}}})
      .chunk({Message{1, 0, 10, 10, {1}}, Message{2, 0, 11, 11, {2}}})
      .write(dir / "r.mcap");
  test::FileBuilder()
      .record(Schema{1, "m::B", "omgidl", {'b'}})
      .record(Schema{2, "m::A", "omgidl", {'a'}})
      .record(Channel{1, 1, "/b", "cdr", {}})
      .record(Channel{2, 2, "/a", "cdr", {}})
      .record(Channel{3, 1, "/b2", "cdr", {}})
      .record(Metadata{"versions", {{"qvsim", "1"}}})
      .record(Metadata{"notes", {{"k", "v"}}})
      .chunk({Message{2, 1, 20, 20, {3}}, Message{1, 1, 21, 21, {4}}, Message{3, 0, 22, 22, {5}}})
      .write(dir / "r_001.mcap");
  const FileContents got = read_parts(recording_parts(dir / "r.mcap"));
  ASSERT_EQ(got.channels.size(), 3u);
  EXPECT_EQ(got.channels.at(1).topic, "/a");
  EXPECT_EQ(got.channels.at(2).topic, "/b");
  EXPECT_EQ(got.channels.at(3).topic, "/b2");
  EXPECT_EQ(got.channels.at(3).schema_id, 2);  // m::B's run-wide id
  EXPECT_EQ(got.schemas.size(), 2u);
  EXPECT_EQ(got.messages, (std::vector<Message>{Message{1, 0, 10, 10, {1}}, Message{2, 0, 11, 11, {2}},
                                                Message{1, 1, 20, 20, {3}}, Message{2, 1, 21, 21, {4}},
                                                Message{3, 0, 22, 22, {5}}}));
  EXPECT_EQ(got.metadata, (std::vector<Metadata>{{"versions", {{"qvsim", "1"}}}, {"notes", {{"k", "v"}}}}));
  EXPECT_FALSE(got.statistics.has_value());  // hand-built parts have no summary
}

// A damaged middle part: strict throws naming the part; tolerant stops there, counting every
// part's bytes, and reads nothing of the parts after it.
TEST(SplitParts, ADamagedPartIsNamedAndEndsTheScan) {
  TempDir dir;
  const std::vector<fs::path> parts = test::write_sample(dir / "run.mcap", split_options(6000), 900).paths;
  ASSERT_GE(parts.size(), 3u);
  const std::uint64_t first = fs::file_size(parts[0]);
  Bytes b = test::read_bytes(parts[1]);
  const std::uint64_t cut = b.size() / 2;
  b.resize(cut);
  test::write_bytes(parts[1], b);
  const FileContents second_alone = read_file(parts[1], ReadMode::tolerant);

  try {
    read_parts(parts);
    FAIL() << "a cut part was accepted";
  } catch (const McapError& e) {
    EXPECT_EQ(e.reason().rfind("part 2 of " + std::to_string(parts.size()) + " (run_001.mcap): ", 0), 0u)
        << e.reason();
  }
  const FileContents got = read_parts(parts, ReadMode::tolerant);
  EXPECT_FALSE(got.status.complete);
  ASSERT_TRUE(got.status.stop.has_value());
  EXPECT_NE(got.status.stop->reason().find("(run_001.mcap)"), std::string::npos);
  EXPECT_EQ(got.status.valid_bytes, first + second_alone.status.valid_bytes);
  std::uint64_t bytes = 0;
  for (const fs::path& p : parts) {
    bytes += fs::file_size(p);
  }
  EXPECT_EQ(got.status.file_size, bytes);
  const FileContents first_alone = read_file(parts[0]);
  EXPECT_EQ(got.messages.size(), first_alone.messages.size() + second_alone.messages.size());
  EXPECT_EQ(got.messages.back(), second_alone.messages.back());
}

// A channel without messages that a writer put in the summary section only (as @mcap/core does):
// read from there, as one file's linear scan reads it.
TEST(SplitParts, DefinitionsOnlyInTheSummaryAreRead) {
  TempDir dir;
  Bytes b(kMagic.begin(), kMagic.end());
  append_record(b, Header{"", "hand-made"});
  append_record(b, Schema{1, "m::A", "omgidl", {'a'}});
  append_record(b, Channel{1, 1, "/a", "cdr", {}});
  append_record(b, Message{1, 0, 10, 10, {1}});
  append_record(b, DataEnd{0});
  const std::uint64_t summary_start = b.size();
  append_record(b, Schema{1, "m::A", "omgidl", {'a'}});
  append_record(b, Schema{2, "m::B", "omgidl", {'b'}});
  append_record(b, Channel{1, 1, "/a", "cdr", {}});
  append_record(b, Channel{2, 2, "/quiet", "cdr", {}});
  append_record(b, Footer{summary_start, 0, 0});
  b.insert(b.end(), kMagic.begin(), kMagic.end());
  test::write_bytes(dir / "r.mcap", b);
  const FileContents one = read_file(dir / "r.mcap");
  const FileContents got = read_parts({dir / "r.mcap"});
  ASSERT_EQ(got.channels.size(), 2u);
  EXPECT_EQ(got.channels, one.channels);
  EXPECT_EQ(got.schemas, one.schemas);
  EXPECT_EQ(got.messages, one.messages);
}

}  // namespace
}  // namespace qvsim::mcap
