// Compressed recordings (docs/recording.md, "Compression"):
//  * `qvsim run --compression lz4` through the real processes: every chunk of DIR/run.mcap is lz4,
//    Foxglove's libraries (@mcap/core with @foxglove/wasm-lz4, tests/mcap/node) decode every
//    message, and `qvsim mcap info` and `qvsim mcap recover` read it;
//  * a recording compressed as the scenario's recording.compression says, re-written by @mcap/core
//    with zstd and with lz4 (as `mcap compress` or a Foxglove export would leave it), gives
//    `qvsim report` the same figures, CSVs and counts as the original.
// Network rule: every participant binds to loopback (the default); domain 218 is this file's.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mcap/mcap_reader.hpp"
#include "../support/shell.hpp"

namespace {

namespace fs = std::filesystem;
using namespace qvsim;

fs::path fresh_dir(const std::string& label) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_compressed_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string node_skip_reason() {
  if (std::string(QVSIM_NODE_EXECUTABLE).empty()) {
    return "node was not found when CMake configured the build";
  }
  for (const char* package : {"@mcap/core", "@foxglove/wasm-zstd", "@foxglove/wasm-lz4", "lz4js",
                              "@foxglove/omgidl-serialization"}) {
    if (!fs::exists(fs::path(QVSIM_MCAP_NODE_DIR) / "node_modules" / package)) {
      return std::string(package) + " is not installed: run `npm ci` in " + QVSIM_MCAP_NODE_DIR;
    }
  }
  return "";
}

std::string node(const std::string& script, const std::string& args) {
  return std::string("'") + QVSIM_NODE_EXECUTABLE + "' '" + QVSIM_MCAP_NODE_DIR + "/" + script + "' " + args;
}

/// Every chunk's compression in `file`, from its summary.
std::set<std::string> chunk_compressions(const fs::path& file) {
  std::set<std::string> out;
  const mcap::Summary summary = mcap::McapReader(file).read_summary().value();
  for (const mcap::ChunkIndex& ci : summary.chunk_indexes) {
    out.insert(ci.compression);
  }
  return out;
}

#define QVSIM_NEEDS_NODE()                                                  \
  if (const std::string why = node_skip_reason(); !why.empty()) {           \
    if (qvsim::testing::tooling_promised()) {                               \
      FAIL() << why << " (CI=true: tools/test.sh installs it)";             \
    }                                                                       \
    GTEST_SKIP() << why;                                                    \
  }

TEST(QvsimCompressedRecording, ARunWithCompressionDecodesInFullWithFoxglovesLibraries) {
  QVSIM_NEEDS_NODE();
  const fs::path dir = fresh_dir("lz4");
  ASSERT_EQ(shell("timeout -k 5 120 '" + std::string(QVSIM_BINARY) + "' run '" + QVSIM_SOURCE_DIR +
                  "/scenarios/demo.yaml' --duration 20 --dds fastdds --domain 218 --compression lz4 --out '" +
                  dir.string() + "' --timeout 100 >'" + (dir / "log.txt").string() + "' 2>&1"),
            0)
      << qvsim::testing::see(dir / "log.txt");
  const fs::path file = dir / "run.mcap";
  EXPECT_EQ(chunk_compressions(file), std::set<std::string>{"lz4"});
  const nlohmann::json recorder = nlohmann::json::parse(slurp(dir / "recorder.json"));
  const mcap::FileContents ours = mcap::read_file(file);
  EXPECT_EQ(ours.messages.size(), recorder.at("messages").get<std::size_t>());

  // Foxglove's decoders: one line "channel TOPIC SCHEMA COUNT" per topic, "decode_errors N".
  const fs::path facts = dir / "foxglove.txt";
  ASSERT_EQ(shell(node("decode_recording.mjs", "'" + file.string() + "' >'" + facts.string() + "'")), 0);
  std::istringstream lines(slurp(facts));
  std::size_t channels = 0;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string kind, topic, schema;
    std::uint64_t count = 0;
    words >> kind >> topic;
    if (kind == "channel") {
      words >> schema >> count;
      EXPECT_EQ(count, recorder.at("topics").at(topic).at("messages").get<std::uint64_t>()) << topic;
      ++channels;
    } else if (kind == "decode_errors") {
      EXPECT_EQ(topic, "0");
    }
  }
  EXPECT_EQ(channels, recorder.at("topics").size());

  EXPECT_EQ(shell("'" + std::string(QVSIM_BINARY) + "' mcap info '" + file.string() + "' >'" +
                  (dir / "info.txt").string() + "'"),
            0);
  EXPECT_NE(slurp(dir / "info.txt").find("complete, " + std::to_string(ours.messages.size()) + " messages"),
            std::string::npos)
      << slurp(dir / "info.txt");
  ASSERT_EQ(shell("'" + std::string(QVSIM_BINARY) + "' mcap recover '" + file.string() + "' --out '" +
                  (dir / "recovered.mcap").string() + "' >/dev/null"),
            0);
  EXPECT_EQ(mcap::read_file(dir / "recovered.mcap").messages, ours.messages);
}

// report.json without what names or measures the file itself.
nlohmann::json figures(const fs::path& report_dir) {
  nlohmann::json j = nlohmann::json::parse(slurp(report_dir / "report.json"));
  for (const char* key : {"input", "file", "file_bytes", "valid_bytes", "chunks"}) {
    EXPECT_TRUE(j.contains(key)) << key;
    j.erase(key);
  }
  return j;
}

TEST(QvsimCompressedRecording, RewrittenByFoxgloveWithZstdOrLz4TheReportIsTheSame) {
  QVSIM_NEEDS_NODE();
  const fs::path dir = fresh_dir("rewrite");
  const fs::path scenario = dir / "demo_zstd.yaml";
  std::ofstream(scenario) << slurp(fs::path(QVSIM_SOURCE_DIR) / "scenarios" / "demo.yaml")
                          << "\nrecording:\n  compression: zstd\n";
  ASSERT_EQ(shell("timeout -k 5 120 '" + std::string(QVSIM_BINARY) + "' run '" + scenario.string() +
                  "' --duration 30 --dds inproc --out '" + (dir / "run").string() + "' >'" +
                  (dir / "log.txt").string() + "' 2>&1"),
            0)
      << qvsim::testing::see(dir / "log.txt");
  const fs::path original = dir / "run" / "run.mcap";
  EXPECT_EQ(chunk_compressions(original), std::set<std::string>{"zstd"});
  const auto report = [&](const fs::path& file, const std::string& name) {
    const fs::path out = dir / ("report_" + name);
    EXPECT_EQ(shell("'" + std::string(QVSIM_BINARY) + "' report '" + file.string() + "' --out '" + out.string() +
                    "' --no-plots >/dev/null 2>&1"),
              0)
        << name;
    return out;
  };
  const fs::path base = report(original, "original");
  const nlohmann::json expected = figures(base);
  EXPECT_GT(expected.at("messages").get<std::uint64_t>(), 1000u);
  for (const char* compression : {"zstd", "lz4"}) {
    SCOPED_TRACE(compression);
    const fs::path rewritten = dir / (std::string(compression) + ".mcap");
    ASSERT_EQ(shell(node("rewrite_mcap.mjs", "'" + original.string() + "' '" + rewritten.string() + "' " + compression)),
              0);
    EXPECT_EQ(chunk_compressions(rewritten), std::set<std::string>{compression});
    const fs::path out = report(rewritten, compression);
    EXPECT_EQ(figures(out), expected);
    for (const char* csv : {"truth.csv", "estimate.csv", "attitude_error.csv", "commands.csv", "residuals.csv",
                            "latency.csv", "events.csv", "faults.csv"}) {
      EXPECT_EQ(slurp(out / csv), slurp(base / csv)) << csv;
    }
  }
}

}  // namespace
