// qvsim-recorder: the recorder service as a process (docs/recording.md).
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/service_main.hpp"
#include "recorder/recorder_flags.hpp"
#include "recorder/recorder_service.hpp"

int main(int argc, char** argv) {
  using namespace qvsim::services;
  RecorderFlags flags;
  const auto body = [&](const ServiceContext& ctx) {
    std::filesystem::create_directories(ctx.options.out_dir);
    RecorderOptions options;
    options.file = std::filesystem::path(ctx.options.out_dir) / flags.file;
    options.writer.split_size_bytes = flags.split_size_bytes;
    options.writer.split_duration_ns = flags.split_duration_ns;
    options.writer.compression = chunk_compression(flags.compression.value_or(ctx.scenario.recording.compression));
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
  return run_service_main(argc, argv, "recorder", body, recorder_flags(flags));
}
