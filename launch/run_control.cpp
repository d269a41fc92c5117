#include "launch/run_control.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/json_file.hpp"
#include "messages/topology.hpp"

namespace qvsim::launch {
namespace {

namespace fs = std::filesystem;

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) {
    out += (out.empty() ? "" : ",") + s;
  }
  return out;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) {
      out.push_back(item);
    }
  }
  return out;
}

}  // namespace

void write_run_control(const RunControl& c) {
  core::Json j = core::Json::object();
  j["pid"] = static_cast<std::int64_t>(c.pid);
  j["out_dir"] = c.out_dir;
  j["backend"] = bus::backend_name(c.bus.backend);
  j["domain"] = c.bus.domain_id;
  j["qos_set"] = c.bus.qos_set == bus::QosSet::lockstep ? "lockstep" : "realtime";
  j["interfaces"] = joined(c.bus.interfaces);
  j["discovery"] = bus::discovery_name(c.bus.discovery.mode);
  j["peers"] = joined(c.bus.discovery.peers);
  j["server_address"] = c.bus.discovery.server_address;
  j["server_port"] = c.bus.discovery.server_port;
  j["keystore"] = c.bus.security ? c.bus.security->keystore : std::string();
  j["netns"] = c.netns;
  j["tick_s"] = c.tick_s;
  j["lockstep"] = c.lockstep;
  j["fault_readers"] = c.fault_readers;
  core::write_json_file(c.out_dir, "control.json.tmp", j);
  fs::rename(fs::path(c.out_dir) / "control.json.tmp.json", fs::path(c.out_dir) / kControlFile);
}

std::uint32_t run_fault_readers(bool recording) {
  std::uint32_t n = 1;  // the launcher's FaultSupervisor
  for (const messages::ServiceId id : messages::kServiceIds) {
    n += messages::published_topics(id).empty() ? 0 : 1;
  }
  return n + (recording ? 1 : 0);
}

bool run_is_live(const RunControl& control) {
  const bool process_exists = ::kill(static_cast<pid_t>(control.pid), 0) == 0 || errno == EPERM;
  std::error_code ec;
  return process_exists && fs::exists(fs::path(control.out_dir) / kControlFile, ec);
}

RunControl read_run_control(const std::string& run_dir) {
  const fs::path file = fs::path(run_dir) / kControlFile;
  core::Json n;
  try {
    n = core::read_json_file(file);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + " (is `qvsim run --out " + run_dir + "` running?)");
  }
  RunControl c;
  try {
    c.pid = n.at("pid").get<long>();
    c.out_dir = n.at("out_dir").get<std::string>();
    const std::string backend_name = n.at("backend").get<std::string>();
    const auto backend = bus::backend_from_name(backend_name);
    if (!backend) {
      throw std::runtime_error("unknown backend '" + backend_name + "'");
    }
    c.bus.backend = *backend;
    c.bus.domain_id = n.at("domain").get<std::uint32_t>();
    c.bus.qos_set = n.at("qos_set").get<std::string>() == "lockstep" ? bus::QosSet::lockstep : bus::QosSet::realtime;
    c.bus.interfaces = split(n.at("interfaces").get<std::string>());
    const std::string discovery = n.at("discovery").get<std::string>();
    c.bus.discovery.mode = discovery == "peers"    ? bus::DiscoveryMode::peers
                           : discovery == "server" ? bus::DiscoveryMode::server
                                                   : bus::DiscoveryMode::multicast;
    c.bus.discovery.peers = split(n.at("peers").get<std::string>());
    c.bus.discovery.server_address = n.at("server_address").get<std::string>();
    c.bus.discovery.server_port = n.at("server_port").get<std::uint16_t>();
    if (const std::string keystore = n.at("keystore").get<std::string>(); !keystore.empty()) {
      c.bus.security = bus::SecurityConfig{keystore, "launcher"};
    }
    c.netns = n.at("netns").get<std::string>();
    c.tick_s = n.at("tick_s").get<double>();
    c.lockstep = n.at("lockstep").get<bool>();
    c.fault_readers = n.at("fault_readers").get<std::uint32_t>();
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": a member is missing or malformed: " + e.what());
  }
  if (::kill(static_cast<pid_t>(c.pid), 0) != 0) {
    throw std::runtime_error(file.string() + ": the launcher (pid " + std::to_string(c.pid) +
                             ") is not running (a stale file of an interrupted run)");
  }
  return c;
}

bus::BusConfig control_bus_config(const RunControl& control, const std::string& service) {
  bus::BusConfig config = control.bus;
  config.service = service;
  if (config.security) {
    config.security->identity = service;
  }
  return config;
}

void enter_netns(const std::string& netns) {
  const std::string path = "/var/run/netns/" + netns;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw std::runtime_error("no network namespace " + netns + " (qvsim hosts up N first)");
  }
  const int rc = ::setns(fd, CLONE_NEWNET);
  ::close(fd);
  if (rc != 0) {
    throw std::runtime_error("cannot enter network namespace " + netns + " (root needed)");
  }
}

}  // namespace qvsim::launch
