#pragma once
// The recorder binary's own flags, declared beside the flags every service shares
// (common/service_main.hpp, ExtraFlags), so `qvsim-recorder --help` lists them all:
//   --file NAME            file name inside --out (default run.mcap)
//   --split-size-mb N      start a new file (NAME_001.mcap, ...) after N MB (default: never)
//   --split-duration-s S   start a new file after S seconds of log time (default: never)
//   --compression C        none|zstd|lz4: replaces the scenario's recording.compression (qvsim
//                          run passes the run's choice)
//   --expect-writers LIST  topics (replayer.hpp's names) on which the recorder must have matched a
//                          writer before it writes OUT/recorder.matched (qvsim run waits for
//                          that file before it starts the dynamics, so no start-up sample is missed)
#include <cstdint>
#include <optional>
#include <set>
#include <string>

#include "bus/topics.hpp"
#include "common/service_main.hpp"
#include "core/sim_scenario.hpp"

namespace qvsim::services {

struct RecorderFlags final {
  std::string file = "run.mcap";
  std::uint64_t split_size_bytes = 0;      ///< 0: never
  std::uint64_t split_duration_ns = 0;     ///< 0: never
  std::set<bus::TopicId> expect_writers;  ///< empty: none
  std::optional<core::RecordingCompression> compression;  ///< empty: the scenario's

  /// As given (recorder_flags fills them while parsing, then the values above from them).
  std::optional<std::string> file_given, expect_writers_given, compression_given;
  std::optional<double> split_size_mb_given, split_duration_s_given;
};

/// The flags above for run_service_main / parse_service_options, parsed into `flags` (which must
/// outlive the parse). The check throws UsageError for a file name with a '/', an unknown topic
/// or compression.
ExtraFlags recorder_flags(RecorderFlags& flags);

}  // namespace qvsim::services
