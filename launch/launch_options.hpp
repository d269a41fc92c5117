#pragma once
// What a run asks of the launcher (launcher.hpp): the scenario, each service's DDS vendor, where
// the output goes, and the optional deployment, bound and security. `qvsim run` fills it from its
// flags (tools/qvsim/run_command.cpp); tests and benches may fill it directly.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "bus/bus_config.hpp"
#include "core/sim_scenario.hpp"
#include "launch/deployment.hpp"
#include "messages/topology.hpp"

namespace qvsim::launch {

/// The services of a run, in the order they start: consumers first, the clock (dynamics) last.
inline constexpr std::array kStartOrder = {messages::ServiceId::estimator, messages::ServiceId::controller,
                                           messages::ServiceId::sensors, messages::ServiceId::dynamics};
/// Their names, in that order (messages::service_name).
inline constexpr std::array<const char*, kStartOrder.size()> kServices = [] {
  std::array<const char*, kStartOrder.size()> out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = messages::service_name(kStartOrder[i]).data();
  }
  return out;
}();

/// How messages name the scenario when a run uses the embedded scenarios/demo.yaml.
inline constexpr const char* kEmbeddedDemoName = "scenarios/demo.yaml (embedded)";

struct LaunchOptions final {
  std::string scenario_path;  // empty: embedded demo
  std::optional<double> duration_s;
  bool inproc = false;
  std::map<std::string, bus::BackendKind> backends;  // per service (processes)
  std::uint32_t domain_id = 0;
  std::string out_dir;
  std::string log_level = "info";
  std::optional<double> timeout_s;
  std::optional<Deployment> deployment;
  bool record = true;
  std::optional<bus::BackendKind> recorder_backend;  // --dds recorder=VENDOR
  std::optional<core::RecordingCompression> compression;  // --compression: replaces recording.compression
  std::string secure_dir;  // --secure, made absolute; empty: open participants
  /// Where qvsim-<service> are; empty: beside the running binary (a test runs the launcher in its
  /// own process, launch/launcher_test.cpp).
  std::string service_dir;
  /// Tests (issue 14's start cascade): the monitor subscribes to qvsim/estimate only this long
  /// after the services are spawned, as a slow monitor–estimator pair matches; unset: at once.
  std::optional<std::chrono::milliseconds> monitor_estimates_after;
};

}  // namespace qvsim::launch
