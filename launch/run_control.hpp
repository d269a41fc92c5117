#pragma once
// DIR/control.json: how to reach a running `qvsim run` (its bus), so that `qvsim fault --run DIR`
// can join the run's bus and publish a FaultCommand. The launcher writes it once its buses exist
// (write to a temporary file, then rename: never torn) and removes it when the run ends.
//
//   {"pid", "out_dir", "backend", "domain", "qos_set", "interfaces": "A,B", "discovery",
//    "peers": "A,B", "server_address", "server_port", "keystore", "netns", "tick_s", "lockstep",
//    "fault_readers"}
//
// control_bus_config() rebuilds the launcher's BusConfig from it with another service name, and
// with a keystore the security identity of that name ("operator" for qvsim fault): a joining
// tool goes through the same BusConfig as every participant of the run.
#include <cstdint>
#include <string>

#include "bus/bus_config.hpp"

namespace qvsim::launch {

inline constexpr const char* kControlFile = "control.json";

struct RunControl final {
  long pid = 0;
  std::string out_dir;
  bus::BusConfig bus;   ///< the launcher's (service "launcher")
  std::string netns;    ///< the launcher's network namespace (a deployment), or empty
  double tick_s = 0.01;
  bool lockstep = true;
  /// The readers of qvsim/fault the run has when every process is up (run_fault_readers):
  /// `qvsim fault` publishes once all of them have matched, so a fault reaches the service it is
  /// for and not only the ones that happened to be discovered first.
  std::uint32_t fault_readers = 0;
};

/// The launcher's reader, each service's that publishes (its FaultListener) and the recorder's.
std::uint32_t run_fault_readers(bool recording);

void write_run_control(const RunControl& control);
/// Throws std::runtime_error naming the file and the reason (missing, unreadable, a bad member).
RunControl read_run_control(const std::string& run_dir);
bus::BusConfig control_bus_config(const RunControl& control, const std::string& service);
/// Whether the run that wrote `control` still runs: its launcher process exists and its control
/// file is still there (the launcher removes it when the run ends; a killed launcher leaves it).
bool run_is_live(const RunControl& control);

/// Moves this (still single-threaded) process into network namespace `netns`
/// (/var/run/netns/NETNS); threads made later inherit it. Throws std::runtime_error.
void enter_netns(const std::string& netns);

}  // namespace qvsim::launch
