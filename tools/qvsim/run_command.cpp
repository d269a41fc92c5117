#include "run_command.hpp"

#include <array>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "bus/bus_config.hpp"
#include "cli/cli_args.hpp"
#include "launch/deployment.hpp"
#include "launch/launcher.hpp"

namespace qvsim::cli {
namespace {

namespace fs = std::filesystem;
using launch::kServices;
using launch::LaunchOptions;
using launch::LaunchStatus;

constexpr const char* kFooter =
    "No scenario: the embedded scenarios/demo.yaml. Runs dynamics, sensors, estimator and controller\n"
    "(each a process, or threads with --dds inproc), streams their logs, shows progress, writes\n"
    "DIR/summary.json and DIR/<service>.json.\n"
    "Exit codes: 0 ok, 1 a service failed or the run did not complete, 2 bad input.";

struct Flags final {
  std::optional<std::string> scenario;
  std::optional<double> duration;
  std::optional<std::string> dds;
  std::optional<long> domain;
  std::optional<std::string> out;
  bool no_record = false;
  std::optional<std::string> log_level;
  std::optional<double> timeout;
  std::optional<std::string> deployment;
  std::optional<std::string> hosts_prefix;
  std::optional<std::string> secure;
  std::optional<std::string> compression;
};

bus::BackendKind parse_vendor(std::string_view flag, std::string_view text) {
  const std::optional<bus::BackendKind> kind = bus::backend_from_name(text);
  if (!kind || *kind == bus::BackendKind::inproc) {
    throw UsageError(std::string(flag), "expected fastdds or cyclone, got '" + std::string(text) + "'");
  }
  return *kind;
}

void parse_dds(const std::string& text, LaunchOptions& out) {
  for (const char* s : kServices) {
    out.backends[s] = bus::BackendKind::fastdds;
  }
  if (text == "inproc") {
    out.inproc = true;
    return;
  }
  if (text.find('=') == std::string::npos) {
    const bus::BackendKind kind = parse_vendor("--dds", text);
    for (auto& [name, backend] : out.backends) {
      backend = kind;
    }
    return;
  }
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) {
      throw UsageError("--dds", "expected SERVICE=VENDOR, got '" + item + "'");
    }
    const std::string service = item.substr(0, eq);
    if (service == "recorder") {
      out.recorder_backend = parse_vendor("--dds recorder", std::string_view(item).substr(eq + 1));
      continue;
    }
    if (!out.backends.contains(service)) {
      throw UsageError("--dds", "unknown service '" + service + "' (dynamics, sensors, estimator, controller)");
    }
    out.backends[service] = parse_vendor("--dds " + service, std::string_view(item).substr(eq + 1));
  }
}

std::string default_out_dir() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> stamp{};
  std::strftime(stamp.data(), stamp.size(), "%Y%m%d-%H%M%S", &utc);
  return "out/run-" + std::string(stamp.data());
}

LaunchOptions launch_options(const Flags& flags) {
  LaunchOptions out;
  if (flags.compression) {
    out.compression = core::recording_compression_from_name(*flags.compression);
    if (!out.compression) {
      throw UsageError("--compression", "expected none, zstd or lz4, got '" + *flags.compression + "'");
    }
    if (flags.no_record) {
      throw UsageError("--compression", "not with --no-record (nothing is recorded)");
    }
  }
  out.scenario_path = flags.scenario.value_or("");
  out.duration_s = flags.duration;
  parse_dds(flags.dds.value_or("fastdds"), out);
  out.domain_id = static_cast<std::uint32_t>(flags.domain.value_or(0));
  out.out_dir = flags.out.value_or(default_out_dir());
  out.record = !flags.no_record;
  out.log_level = flags.log_level.value_or(out.log_level);  // checked by the services; in-process too
  out.timeout_s = flags.timeout;
  if (flags.deployment) {
    if (flags.dds) {
      throw UsageError("--dds", "not with --deployment (the deployment file names each service's vendor)");
    }
    try {
      out.deployment = launch::load_deployment(*flags.deployment, flags.hosts_prefix);
    } catch (const std::exception& e) {  // core::ConfigError: FILE:LINE: key ...: why
      throw UsageError("--deployment", e.what());
    }
    for (auto& [name, backend] : out.backends) {
      backend = out.deployment->services.at(name).dds;
    }
  } else if (flags.hosts_prefix) {
    throw UsageError("--hosts-prefix", "only with --deployment");
  }
  if (flags.secure) {
    if (out.inproc) {
      throw UsageError("--secure", "not with --dds inproc (the in-process bus has no wire to protect)");
    }
    // Refused before anything starts: the vendors' plugins cannot talk to each other.
    std::set<bus::BackendKind> vendors;
    for (const auto& [name, backend] : out.backends) {
      vendors.insert(backend);
    }
    if (out.recorder_backend) {
      vendors.insert(*out.recorder_backend);
    }
    if (vendors.size() > 1) {
      throw UsageError(
          "--secure", "a mixed-vendor run cannot be secure: Fast DDS 2.9.1 and Cyclone 0.10.2 cannot complete the "
                      "security handshake with each other (docs/dds.md)");
    }
    out.secure_dir = fs::absolute(*flags.secure).string();
  }
  return out;
}

int run(const Flags& flags) {
  switch (launch::run_scenario(launch_options(flags))) {
    case LaunchStatus::complete:
      return kExitOk;
    case LaunchStatus::bad_input:
      return kExitBadInput;
    case LaunchStatus::not_complete:
    case LaunchStatus::failed:
      break;
  }
  return kExitFailed;
}

}  // namespace

Verb add_run_command(Command qvsim) {
  Command app =
      add_command(qvsim, "run", "run the four services (processes or in-process) on a scenario, summary.json");
  app.footer(kFooter);
  const auto flags = std::make_shared<Flags>();
  add_text(app, "SCENARIO.yaml", flags->scenario, "", "the scenario (default: the embedded scenarios/demo.yaml)");
  add_number(app, "--duration", flags->duration, core::Bound::positive, "SECONDS", "override the scenario's duration_s");
  add_text(app, "--dds", flags->dds, "fastdds|cyclone|inproc|SERVICE=VENDOR,...",
           "backend (default fastdds); per service for a mixed run, others fastdds");
  add_integer(app, "--domain", flags->domain, 0, bus::kMaxDomainId, "N", "DDS domain id (default 0; 0..232)");
  add_text(app, "--out", flags->out, "DIR", "output folder (default out/run-<timestamp>)");
  add_switch(app, "--no-record", flags->no_record, "do not record the run's traffic to DIR/run.mcap");
  add_text(app, "--compression", flags->compression, "none|zstd|lz4",
           "DIR/run.mcap's chunk compression (default: the scenario's recording.compression)");
  add_text(app, "--log-level", flags->log_level, "trace|debug|info|warn|error", "services' log level (default info)");
  add_number(app, "--timeout", flags->timeout, core::Bound::positive, "SECONDS",
             "wall-clock bound on the whole run (default none): then stop and fail");
  add_text(app, "--deployment", flags->deployment, "FILE",
           "run each service in its host's network namespace (deploy/examples/three-hosts.yaml)");
  add_text(app, "--hosts-prefix", flags->hosts_prefix, "PREFIX",
           "with --deployment: namespace prefix instead of the file's (qvsim hosts up --prefix)");
  add_text(app, "--secure", flags->secure, "KEYSTORE_DIR",
           "DDS Security: every service authenticates as itself (qvsim keystore init DIR)");
  return {app, [flags] { return run(*flags); }};
}

}  // namespace qvsim::cli
