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

#include <yaml-cpp/yaml.h>

#include "core/json_writer.hpp"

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
  core::JsonObject j;
  j.set("pid", static_cast<std::int64_t>(c.pid))
      .set("out_dir", c.out_dir)
      .set("backend", bus::backend_name(c.bus.backend))
      .set("domain", c.bus.domain_id)
      .set("qos_set", c.bus.qos_set == bus::QosSet::lockstep ? "lockstep" : "realtime")
      .set("interfaces", joined(c.bus.interfaces))
      .set("discovery", bus::discovery_name(c.bus.discovery.mode))
      .set("peers", joined(c.bus.discovery.peers))
      .set("server_address", c.bus.discovery.server_address)
      .set("server_port", c.bus.discovery.server_port)
      .set("keystore", c.bus.security ? c.bus.security->keystore : std::string())
      .set("netns", c.netns)
      .set("tick_s", c.tick_s)
      .set("lockstep", c.lockstep);
  core::write_json_file(c.out_dir, "control.json.tmp", j);
  fs::rename(fs::path(c.out_dir) / "control.json.tmp.json", fs::path(c.out_dir) / kControlFile);
}

bool run_is_live(const RunControl& control) {
  const bool process_exists = ::kill(static_cast<pid_t>(control.pid), 0) == 0 || errno == EPERM;
  std::error_code ec;
  return process_exists && fs::exists(fs::path(control.out_dir) / kControlFile, ec);
}

RunControl read_run_control(const std::string& run_dir) {
  const fs::path file = fs::path(run_dir) / kControlFile;
  YAML::Node n;
  try {
    n = YAML::LoadFile(file.string());  // JSON is YAML (flow style)
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": cannot read it (is `qvsim run --out " + run_dir +
                             "` running?): " + e.what());
  }
  RunControl c;
  try {
    c.pid = n["pid"].as<long>();
    c.out_dir = n["out_dir"].as<std::string>();
    const auto backend = bus::backend_from_name(n["backend"].as<std::string>());
    if (!backend) {
      throw std::runtime_error("unknown backend '" + n["backend"].as<std::string>() + "'");
    }
    c.bus.backend = *backend;
    c.bus.domain_id = n["domain"].as<std::uint32_t>();
    c.bus.qos_set = n["qos_set"].as<std::string>() == "lockstep" ? bus::QosSet::lockstep : bus::QosSet::realtime;
    c.bus.interfaces = split(n["interfaces"].as<std::string>());
    const std::string discovery = n["discovery"].as<std::string>();
    c.bus.discovery.mode = discovery == "peers"    ? bus::DiscoveryMode::peers
                           : discovery == "server" ? bus::DiscoveryMode::server
                                                   : bus::DiscoveryMode::multicast;
    c.bus.discovery.peers = split(n["peers"].as<std::string>());
    c.bus.discovery.server_address = n["server_address"].as<std::string>();
    c.bus.discovery.server_port = n["server_port"].as<std::uint16_t>();
    if (const std::string keystore = n["keystore"].as<std::string>(); !keystore.empty()) {
      c.bus.security = bus::SecurityConfig{keystore, "launcher"};
    }
    c.netns = n["netns"].as<std::string>();
    c.tick_s = n["tick_s"].as<double>();
    c.lockstep = n["lockstep"].as<bool>();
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
