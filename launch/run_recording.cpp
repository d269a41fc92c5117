#include "launch/run_recording.hpp"

#include <signal.h>

#include <chrono>
#include <fstream>

#include "core/json_file.hpp"
#include "common/service_main.hpp"
#include "recorder/recorder_service.hpp"

namespace qvsim::launch {
namespace {

namespace fs = std::filesystem;
constexpr auto kReadyTimeout = std::chrono::seconds(20);
constexpr auto kCloseTimeout = std::chrono::seconds(20);

}  // namespace

std::unique_ptr<process::ChildProcess> spawn_recorder_process(const std::string& path, const std::vector<std::string>& args,
                                                     const fs::path& out_dir) {
  fs::remove(out_dir / kRecorderReadyFile);
  fs::remove(out_dir / kRecorderMatchedFile);
  return std::make_unique<process::ChildProcess>("recorder", path, args);
}

void wait_for_recorder_ready(process::ChildProcess& recorder, const fs::path& out_dir) {
  const fs::path ready = out_dir / kRecorderReadyFile;
  const auto deadline = std::chrono::steady_clock::now() + kReadyTimeout;
  while (!fs::exists(ready)) {
    if (const std::optional<int> code = recorder.poll()) {
      throw std::runtime_error("the recorder exited with code " + std::to_string(*code) + " before it was ready");
    }
    if (std::chrono::steady_clock::now() > deadline) {
      throw std::runtime_error("the recorder was not ready within 20 s (no " + ready.string() + ")");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::string expected_writers(const core::SimScenario& scenario) {
  std::string list = "command,estimate";
  if (!scenario.sensors.vectors.empty()) {
    list += ",measurement/vector";
  }
  if (scenario.sensors.gyro) {
    list += ",measurement/gyro";
  }
  return list;
}

int stop_recorder_process(process::ChildProcess& recorder) {
  recorder.signal(SIGCONT);  // a paused recorder could not act on SIGINT
  recorder.signal(SIGINT);
  return recorder.wait_for(std::chrono::duration_cast<std::chrono::milliseconds>(kCloseTimeout));
}

InprocRecording::InprocRecording(const bus::BusConfig& config, const fs::path& out_dir, const std::string& scenario_path,
                                 const std::string& scenario_yaml, core::RecordingCompression compression,
                                 spdlog::level::level_enum level)
    : out_dir_(out_dir), bus_(config) {
  services::RecorderOptions options;
  options.file = out_dir / kRecordingFile;
  options.scenario_path = scenario_path;
  options.scenario_yaml = scenario_yaml;
  options.writer.compression = services::chunk_compression(compression);
  service_ = std::make_unique<services::RecorderService>(bus_, services::make_service_logger("recorder", level),
                                                         std::move(options));
  thread_ = std::jthread([this](std::stop_token stop) {
    const services::RecorderSummary summary = service_->run(stop);
    core::Json json = core::Json::object();
    json["service"] = "recorder";
    json["ok"] = summary.ok;
    json["stopped_by_signal"] = false;
    json.update(services::to_json(summary));
    try {
      core::write_json_file(out_dir_.string(), "recorder", json);
      code_ = summary.ok ? 0 : 1;
    } catch (const std::exception&) {
      code_ = 1;
    }
  });
}

InprocRecording::~InprocRecording() { (void)finish(); }

int InprocRecording::finish() {
  if (!exit_code_) {
    thread_.request_stop();
    thread_.join();
    exit_code_ = code_;
  }
  return *exit_code_;
}

}  // namespace qvsim::launch
