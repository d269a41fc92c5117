// qvsim-recorder: the recorder service as a process (docs/recording.md).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "common/service_main.hpp"
#include "recorder/recorder_flags.hpp"
#include "recorder/recorder_service.hpp"

namespace {

// --compression none|zstd|lz4: replaces the scenario's recording.compression (qvsim run passes
// the run's choice). Taken out of argv here until recorder_flags (recorder_flags.hpp) declares it.
std::optional<qvsim::core::RecordingCompression> take_compression(std::vector<char*>& args) {
  std::optional<qvsim::core::RecordingCompression> out;
  for (std::size_t i = 1; i < args.size();) {
    const std::string_view arg = args[i];
    if (arg != "--compression" && !arg.starts_with("--compression=")) {
      ++i;
      continue;
    }
    const bool inline_value = arg != "--compression";
    if (!inline_value && i + 1 >= args.size()) {
      throw qvsim::services::UsageError("--compression", "a value is required (none, zstd, lz4)");
    }
    const std::string_view value = inline_value ? arg.substr(arg.find('=') + 1) : std::string_view(args[i + 1]);
    out = qvsim::core::recording_compression_from_name(value);
    if (!out) {
      throw qvsim::services::UsageError("--compression", "expected none, zstd or lz4, got '" + std::string(value) + "'");
    }
    const std::size_t n = inline_value ? 1 : 2;
    args.erase(args.begin() + static_cast<std::ptrdiff_t>(i), args.begin() + static_cast<std::ptrdiff_t>(i + n));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace qvsim::services;
  RecorderFlags flags;
  std::vector<char*> args(argv, argv + argc);
  std::optional<qvsim::core::RecordingCompression> compression;
  try {
    compression = take_compression(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "qvsim-recorder: %s\n", e.what());
    return 2;
  }
  const auto body = [&](const ServiceContext& ctx) {
    std::filesystem::create_directories(ctx.options.out_dir);
    RecorderOptions options;
    options.file = std::filesystem::path(ctx.options.out_dir) / flags.file;
    options.writer.split_size_bytes = flags.split_size_bytes;
    options.writer.split_duration_ns = flags.split_duration_ns;
    options.writer.compression = chunk_compression(compression.value_or(ctx.scenario.recording.compression));
    options.scenario_path = ctx.options.scenario_path;
    if (!flags.expect_writers.empty()) {
      options.expect_writers = flags.expect_writers;
      options.matched_file = std::filesystem::path(ctx.options.out_dir) / "recorder.matched";
    }
    std::ifstream in(ctx.options.scenario_path);
    std::ostringstream text;
    text << in.rdbuf();
    options.scenario_yaml = text.str();
    RecorderService service(ctx.bus, ctx.log, std::move(options));
    // Subscribed: `qvsim run` starts the other services only now.
    std::ofstream(std::filesystem::path(ctx.options.out_dir) / "recorder.ready") << "subscribed\n";
    const RecorderSummary summary = service.run(ctx.stop);
    return ServiceResult{summary.ok, to_json(summary)};
  };
  return run_service_main(static_cast<int>(args.size()), args.data(), "recorder", body, recorder_flags(flags));
}
