#pragma once
// The recorder of `qvsim run` (docs/recording.md): every topic into DIR/run.mcap unless
// --no-record. It starts before any service and stops after the last one has exited, so the file
// holds the whole run, and it runs out of the services' processes, so recording cannot slow the
// simulation's threads.
//  * processes: qvsim-recorder as a child, spawned just before the services (they do not wait for
//    it: every writer waits for the recorder's readers, which the run's --extra-readers count);
//    the launcher checks that it got ready (it writes DIR/recorder.ready once subscribed) once
//    the services are spawned, then stops it with SIGINT at the end (it drains what is still in
//    flight, closes the file and writes DIR/recorder.json);
//  * --dds inproc: RecorderService on a thread of the launcher, on the in-process bus.
#include <filesystem>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/common.h>

#include "bus/bus.hpp"
#include "core/sim_scenario.hpp"
#include "process/child_process.hpp"

namespace qvsim::services {
class RecorderService;
}

namespace qvsim::launch {

/// The file the recorder of a run writes, and the marker it leaves once subscribed.
inline constexpr const char* kRecordingFile = "run.mcap";
inline constexpr const char* kRecorderReadyFile = "recorder.ready";
inline constexpr const char* kRecorderMatchedFile = "recorder.matched";

/// Spawns `command` (qvsim-recorder and its arguments, possibly under `ip netns exec`) after
/// removing a previous run's markers; does not wait.
std::unique_ptr<process::ChildProcess> spawn_recorder_process(const std::string& path, const std::vector<std::string>& args,
                                                     const std::filesystem::path& out_dir);

/// Waits up to 20 s for out_dir/recorder.ready. Throws std::runtime_error if the recorder exits or
/// does not get ready in time.
void wait_for_recorder_ready(process::ChildProcess& recorder, const std::filesystem::path& out_dir);

/// The topics whose writers the recorder reports as matched in out_dir/recorder.matched (all but
/// the dynamics' own), as a --expect-writers list.
std::string expected_writers(const core::SimScenario& scenario);

/// SIGINT, then waits for the recorder to close its file (SIGKILL after 20 s). The exit code.
int stop_recorder_process(process::ChildProcess& recorder);

/// The in-process recorder: subscribes in the constructor, records on its own thread.
class InprocRecording final {
 public:
  InprocRecording(const bus::BusConfig& config, const std::filesystem::path& out_dir, const std::string& scenario_path,
                  const std::string& scenario_yaml, core::RecordingCompression compression,
                  spdlog::level::level_enum level);
  ~InprocRecording();
  InprocRecording(const InprocRecording&) = delete;
  InprocRecording& operator=(const InprocRecording&) = delete;

  /// Stops, drains, closes the file and writes out_dir/recorder.json. 0 if the recording is complete.
  int finish();

 private:
  std::filesystem::path out_dir_;
  bus::Bus bus_;
  std::unique_ptr<services::RecorderService> service_;
  std::optional<int> exit_code_;
  int code_ = -1;
  std::jthread thread_;
};

}  // namespace qvsim::launch
