// qvsim-recorder's own flags, on the command line every service shares.
#include "recorder/recorder_flags.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::services {
namespace {

RecorderFlags parse(std::vector<const char*> args) {
  args.insert(args.begin(), {"qvsim-recorder", "--scenario", "s.yaml"});
  RecorderFlags flags;
  parse_service_options(static_cast<int>(args.size()), args.data(), "recorder", recorder_flags(flags));
  return flags;
}

TEST(RecorderFlags, DefaultsAndEveryFlag) {
  const RecorderFlags d = parse({});
  EXPECT_EQ(d.file, "run.mcap");
  EXPECT_EQ(d.split_size_bytes, 0u);
  EXPECT_EQ(d.split_duration_ns, 0u);
  EXPECT_TRUE(d.expect_writers.empty());
  EXPECT_FALSE(d.compression);  // the scenario's

  const RecorderFlags f =
      parse({"--file", "a.mcap", "--split-size-mb=2.5", "--split-duration-s", "30", "--expect-writers", "state,command"});
  EXPECT_EQ(f.file, "a.mcap");
  EXPECT_EQ(f.split_size_bytes, 2'500'000u);
  EXPECT_EQ(f.split_duration_ns, 30'000'000'000u);
  EXPECT_EQ(f.expect_writers, (std::set<bus::TopicId>{bus::TopicId::state, bus::TopicId::command}));
  EXPECT_EQ(parse({"--compression", "lz4"}).compression, std::optional(core::RecordingCompression::lz4));
  EXPECT_EQ(parse({"--compression=none"}).compression, std::optional(core::RecordingCompression::none));
}

TEST(RecorderFlags, RefusesWhatItCannotUse) {
  const auto refusal = [](std::vector<const char*> args) -> std::string {
    try {
      parse(std::move(args));
    } catch (const UsageError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refusal({"--file", "runs/a.mcap"}), "--file: a plain file name (it goes into --out), got 'runs/a.mcap'");
  EXPECT_EQ(refusal({"--split-size-mb", "0"}), "--split-size-mb: must be > 0, got '0'");
  EXPECT_EQ(refusal({"--split-duration-s", "nan"}), "--split-duration-s: must be finite, got 'nan'");
  EXPECT_EQ(refusal({"--expect-writers", "state,telemetry"}).rfind("--expect-writers: ", 0), 0u);
  EXPECT_EQ(refusal({"--file", "a.mcap", "--file", "b.mcap"}), "--file: given more than once");
  EXPECT_EQ(refusal({"--compression", "gzip"}), "--compression: expected none, zstd or lz4, got 'gzip'");
}

TEST(RecorderFlags, TheHelpListsTheRecordersFlagsWithTheSharedOnes) {
  RecorderFlags flags;
  const std::vector<const char*> args = {"qvsim-recorder", "--help"};
  const ServiceOptions o =
      parse_service_options(static_cast<int>(args.size()), args.data(), "recorder", recorder_flags(flags));
  ASSERT_TRUE(o.help);
  for (const char* flag :
       {"--file", "--split-size-mb", "--split-duration-s", "--compression", "--expect-writers", "--scenario"}) {
    EXPECT_NE(o.help_text.find(flag), std::string::npos) << flag;
  }
}

}  // namespace
}  // namespace qvsim::services
