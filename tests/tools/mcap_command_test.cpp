// `qvsim mcap info --json` and `qvsim mcap recover`, run as the real binary on files whose
// content the test knows: a hand-built one (chunks of all three compressions, two channels on one
// topic, an attachment, metadata, private records in and outside chunks), one written by
// McapWriter (with its summary), a cut one and one that is not MCAP at all.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "../mcap/mcap_test_support.hpp"
#include "../support/shell.hpp"
#include "core/json_file.hpp"
#include "mcap/mcap_reader.hpp"

namespace qvsim::mcap {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

using qvsim::testing::ProcessResult;

class QvsimMcap : public ::testing::Test {
 protected:
  ProcessResult qvsim(const std::string& args) const {
    return qvsim::testing::run_captured(QVSIM_BINARY, args, dir_.path());
  }
  core::Json info_json(const fs::path& file, int expected_exit) {
    const ProcessResult r = qvsim("mcap info --json '" + file.string() + "'");
    EXPECT_EQ(r.exit_code, expected_exit) << r.err;
    return core::Json::parse(r.out);
  }
  TempDir dir_;
};

/// Bytes of a chunk's records as the builder packs them: uncompressed run, stored (compressed).
std::pair<std::uint64_t, std::uint64_t> chunk_sizes(const std::vector<Record>& records, Compression c) {
  Bytes run;
  for (const Record& r : records) {
    append_record(run, r);
  }
  return {run.size(), compress_records(c, run).size()};
}

TEST_F(QvsimMcap, InfoJsonDescribesAHandBuiltFile) {
  const fs::path file = dir_ / "mixed.mcap";
  const std::vector<Record> none_chunk = {Message{1, 0, 100, 99, {1, 2}}, Message{2, 0, 101, 100, {3}}};
  const std::vector<Record> zstd_chunk = {OpaqueRecord{0x80, {1}}, Message{3, 0, 200, 199, Bytes(500, 7)},
                                          Message{1, 1, 201, 200, Bytes(300, 1)}, Message{1, 2, 202, 201, {}}};
  const std::vector<Record> lz4_chunk = {Message{2, 1, 300, 300, Bytes(400, 2)}};
  test::FileBuilder()
      .record(Schema{1, "qvsim::TruthState", "omgidl", {'s'}})
      .record(Schema{2, "qvsim::Event", "omgidl", {'e', 'v'}})
      .record(Channel{1, 1, "qvsim/state", "cdr", {}})
      .record(Channel{2, 2, "qvsim/event", "cdr", {{"publisher", "a"}}})
      .record(Channel{3, 2, "qvsim/event", "cdr", {{"publisher", "b"}}})
      .record(Channel{4, 0, "other", "json", {}})
      .record(Metadata{"qvsim.versions", {{"qvsim", "1"}}})
      .record(OpaqueRecord{0xA0, {1, 2, 3}})
      .chunk(none_chunk, Compression::none)
      .chunk(zstd_chunk, Compression::zstd)
      .record(Attachment{5, 5, "calibration.yaml", "application/yaml", Bytes(42, 'x'), 0})
      .chunk(lz4_chunk, Compression::lz4)
      .record(Metadata{"qvsim.recorder", {}})
      .write(file);

  const core::Json j = info_json(file, 0);
  EXPECT_EQ(j.at("file"), file.string());
  EXPECT_EQ(j.at("header").at("profile"), "");
  EXPECT_EQ(j.at("header").at("library"), "hand-made");
  ASSERT_EQ(j.at("schemas").size(), 2u);
  EXPECT_EQ(j.at("schemas")[1].at("name"), "qvsim::Event");
  EXPECT_EQ(j.at("schemas")[1].at("encoding"), "omgidl");
  const core::Json& ch = j.at("channels");
  ASSERT_EQ(ch.size(), 4u);
  const std::vector<std::tuple<std::string, std::string, std::string, int>> expected = {
      {"qvsim/state", "qvsim::TruthState", "cdr", 3},
      {"qvsim/event", "qvsim::Event", "cdr", 2},
      {"qvsim/event", "qvsim::Event", "cdr", 1},
  };
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(ch[i].at("id"), i + 1);
    EXPECT_EQ(ch[i].at("topic"), std::get<0>(expected[i]));
    EXPECT_EQ(ch[i].at("schema"), std::get<1>(expected[i]));
    EXPECT_EQ(ch[i].at("message_encoding"), std::get<2>(expected[i]));
    EXPECT_EQ(ch[i].at("messages"), std::get<3>(expected[i]));
  }
  EXPECT_TRUE(ch[3].at("schema").is_null());
  EXPECT_EQ(ch[3].at("messages"), 0);
  EXPECT_EQ(ch[0].at("first_log_time_ns"), 100);
  EXPECT_EQ(ch[0].at("last_log_time_ns"), 202);
  EXPECT_EQ(j.at("messages"), 6);
  EXPECT_TRUE(j.at("statistics").is_null());  // no summary section
  const core::Json& chunks = j.at("chunks");
  ASSERT_EQ(chunks.size(), 3u);
  for (const auto& [name, records, c] : {std::tuple{"none", none_chunk, Compression::none},
                                         std::tuple{"zstd", zstd_chunk, Compression::zstd},
                                         std::tuple{"lz4", lz4_chunk, Compression::lz4}}) {
    SCOPED_TRACE(name);
    const auto [uncompressed, stored] = chunk_sizes(records, c);
    EXPECT_EQ(chunks.at(name).at("count"), 1);
    EXPECT_EQ(chunks.at(name).at("uncompressed_bytes"), uncompressed);
    EXPECT_EQ(chunks.at(name).at("compressed_bytes"), stored);
  }
  EXPECT_LT(chunks.at("zstd").at("compressed_bytes").get<std::uint64_t>(),
            chunks.at("zstd").at("uncompressed_bytes").get<std::uint64_t>());
  ASSERT_EQ(j.at("attachments").size(), 1u);
  EXPECT_EQ(j.at("attachments")[0].at("name"), "calibration.yaml");
  EXPECT_EQ(j.at("attachments")[0].at("media_type"), "application/yaml");
  EXPECT_EQ(j.at("attachments")[0].at("bytes"), 42);
  EXPECT_EQ(j.at("metadata"), core::Json::parse(R"(["qvsim.versions", "qvsim.recorder"])"));
  const core::Json& scan = j.at("scan");
  EXPECT_TRUE(scan.at("complete"));
  EXPECT_EQ(scan.at("file_bytes"), fs::file_size(file));
  EXPECT_EQ(scan.at("unreadable_bytes"), 0);
  EXPECT_TRUE(scan.at("stop").is_null());
  EXPECT_EQ(scan.at("skipped_records"), core::Json::parse(R"({"0x80": 1, "0xA0": 1})"));

  // The text form says the same in words.
  const ProcessResult text = qvsim("mcap info '" + file.string() + "'");
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("complete, 6 messages in 3 chunks"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("attachment calibration.yaml (application/yaml, 42 bytes)"), std::string::npos);
  EXPECT_NE(text.out.find("skipped records of unknown opcodes: 1 x 0x80, 1 x 0xA0"), std::string::npos);
}

TEST_F(QvsimMcap, InfoJsonGivesTheStatisticsAndChunkSizesOfAWrittenFile) {
  const fs::path file = dir_ / "run.mcap";
  WriterOptions o = test::fast_options(2000);
  o.compression = Compression::zstd;
  test::write_sample(file, o, 600);
  const Summary summary = McapReader(file).read_summary().value();
  std::uint64_t stored = 0, uncompressed = 0;
  for (const ChunkIndex& ci : summary.chunk_indexes) {
    stored += ci.compressed_size;
    uncompressed += ci.uncompressed_size;
  }
  const core::Json j = info_json(file, 0);
  const core::Json& st = j.at("statistics");
  EXPECT_EQ(st.at("message_count"), 600);
  EXPECT_EQ(st.at("schema_count"), 3);
  EXPECT_EQ(st.at("channel_count"), 3);
  EXPECT_EQ(st.at("metadata_count"), 2);
  EXPECT_EQ(st.at("attachment_count"), 0);
  EXPECT_EQ(st.at("chunk_count"), summary.chunk_indexes.size());
  EXPECT_EQ(st.at("message_start_time_ns"), test::kT0Ns);
  EXPECT_EQ(st.at("message_end_time_ns"), test::kT0Ns + 599 * 1'000'000);
  EXPECT_EQ(st.at("channel_message_counts"), core::Json::parse(R"({"1": 200, "2": 200, "3": 200})"));
  EXPECT_EQ(j.at("chunks").size(), 1u);
  EXPECT_EQ(j.at("chunks").at("zstd").at("count"), summary.chunk_indexes.size());
  EXPECT_EQ(j.at("chunks").at("zstd").at("compressed_bytes"), stored);
  EXPECT_EQ(j.at("chunks").at("zstd").at("uncompressed_bytes"), uncompressed);
  EXPECT_EQ(j.at("metadata"), core::Json::parse(R"(["scenario", "versions"])"));
}

// A cut file: info says where and why its scan stopped (exit 1); recover writes what it could,
// compressed as asked, and exits 1 saying what it dropped; of a complete file it keeps all, exit 0.
TEST_F(QvsimMcap, ACutFileIsDescribedAndRecoveredWithWhatWasDropped) {
  const fs::path file = dir_ / "run.mcap";
  test::write_sample(file, test::fast_options(2000), 600);
  const fs::path cut = dir_ / "cut.mcap";
  const ChunkIndex third = test::write_cut_in_chunk(file, cut, 2, 100);
  const Bytes b = test::read_bytes(cut);

  const core::Json j = info_json(cut, 1);
  const core::Json& scan = j.at("scan");
  EXPECT_FALSE(scan.at("complete"));
  EXPECT_EQ(scan.at("valid_bytes"), third.chunk_start_offset);
  EXPECT_EQ(scan.at("unreadable_bytes"), b.size() - third.chunk_start_offset);
  EXPECT_EQ(scan.at("stop").at("offset"), third.chunk_start_offset);
  EXPECT_FALSE(scan.at("stop").at("reason").get<std::string>().empty());

  const fs::path fixed = dir_ / "fixed.mcap";
  const ProcessResult r = qvsim("mcap recover '" + cut.string() + "' --out '" + fixed.string() + "' --compression lz4");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("(input chunks: 2 uncompressed; written lz4-compressed)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("dropped " + std::to_string(b.size() - third.chunk_start_offset) +
                       " bytes after the valid prefix (at offset " + std::to_string(third.chunk_start_offset)),
            std::string::npos)
      << r.err;
  const core::Json out = info_json(fixed, 0);
  EXPECT_EQ(out.at("chunks").size(), 1u);
  EXPECT_EQ(out.at("chunks").at("lz4").at("count"), 2);

  const ProcessResult whole =
      qvsim("mcap recover '" + file.string() + "' --out '" + (dir_ / "whole.mcap").string() + "'");
  EXPECT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_NE(whole.out.find("nothing dropped"), std::string::npos) << whole.out;
  EXPECT_NE(whole.out.find("written zstd-compressed"), std::string::npos) << whole.out;  // the default
}

TEST_F(QvsimMcap, BadInputIsExitTwoNamingTheFileAndReason) {
  const fs::path junk = dir_ / "junk.mcap";
  test::write_bytes(junk, Bytes{'n', 'o', 't', ' ', 'm', 'c', 'a', 'p'});
  for (const char* verb : {"info --json", "recover"}) {
    const ProcessResult r = qvsim(std::string("mcap ") + verb + " '" + junk.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << verb;
    EXPECT_NE(r.err.find(junk.string() + ": MCAP error at byte 0: not an MCAP file"), std::string::npos) << r.err;
  }
  const ProcessResult flag = qvsim("mcap recover '" + junk.string() + "' --compression brotli");
  EXPECT_EQ(flag.exit_code, 2);
  EXPECT_NE(flag.err.find("--compression"), std::string::npos) << flag.err;
  EXPECT_NE(flag.err.find("expected none, zstd or lz4, got 'brotli'"), std::string::npos) << flag.err;
}

}  // namespace
}  // namespace qvsim::mcap
