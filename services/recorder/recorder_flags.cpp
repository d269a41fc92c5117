#include "recorder/recorder_flags.hpp"

#include <stdexcept>

#include "recorder/replayer.hpp"

namespace qvsim::services {

ExtraFlags recorder_flags(RecorderFlags& flags) {
  ExtraFlags extra;
  extra.declare = [&flags](cli::Command app) {
    cli::add_text(app, "--file", flags.file_given, "NAME", "recording file name inside --out (default run.mcap)");
    cli::add_number(app, "--split-size-mb", flags.split_size_mb_given, core::Bound::positive, "N",
                    "continue in NAME_001.mcap, ... after N MB");
    cli::add_number(app, "--split-duration-s", flags.split_duration_s_given, core::Bound::positive, "S",
                    "continue in a new file after S s of log time");
    cli::add_text(app, "--compression", flags.compression_given, "none|zstd|lz4",
                  "chunk compression (default: the scenario's recording.compression)");
    cli::add_text(app, "--expect-writers", flags.expect_writers_given, "LIST",
                  "write OUT/recorder.matched once these topics have matched writers");
  };
  extra.check = [&flags] {
    if (flags.file_given) {
      if (flags.file_given->empty() || flags.file_given->find('/') != std::string::npos) {
        throw UsageError("--file", "a plain file name (it goes into --out), got '" + *flags.file_given + "'");
      }
      flags.file = *flags.file_given;
    }
    if (flags.split_size_mb_given) {
      flags.split_size_bytes = static_cast<std::uint64_t>(*flags.split_size_mb_given * 1e6);
    }
    if (flags.split_duration_s_given) {
      flags.split_duration_ns = static_cast<std::uint64_t>(*flags.split_duration_s_given * 1e9);
    }
    if (flags.compression_given) {
      flags.compression = core::recording_compression_from_name(*flags.compression_given);
      if (!flags.compression) {
        throw UsageError("--compression", "expected none, zstd or lz4, got '" + *flags.compression_given + "'");
      }
    }
    if (flags.expect_writers_given && !flags.expect_writers_given->empty()) {
      try {
        flags.expect_writers = parse_topic_list(*flags.expect_writers_given);
      } catch (const std::invalid_argument& e) {
        throw UsageError("--expect-writers", e.what());
      }
    }
  };
  return extra;
}

}  // namespace qvsim::services
