#include "run_command.hpp"

#include <array>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "bus/bus_config.hpp"
#include "cli_args.hpp"
#include "launch/deployment.hpp"
#include "launch/launcher.hpp"

namespace qvsim::cli {
namespace {

namespace fs = std::filesystem;
using launch::kServices;
using launch::LaunchOptions;
using launch::LaunchStatus;

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

constexpr FlagSpec kFlags[] = {
    {"--duration", "SECONDS", "override the scenario's duration_s"},
    {"--dds", "fastdds|cyclone|inproc|SERVICE=VENDOR,...",
     "backend (default fastdds); per service for a mixed run, others fastdds"},
    {"--domain", "N", "DDS domain id (default 0; 0..232)"},
    {"--out", "DIR", "output folder (default out/run-<timestamp>)"},
    {"--no-record", "", "do not record the run's traffic to DIR/run.mcap"},
    {"--log-level", "trace|debug|info|warn|error", "services' log level (default info)"},
    {"--timeout", "SECONDS", "wall-clock bound on the whole run (default none): then stop and fail"},
    {"--deployment", "FILE", "run each service in its host's network namespace (deploy/examples/three-hosts.yaml)"},
    {"--hosts-prefix", "PREFIX", "with --deployment: namespace prefix instead of the file's (qvsim hosts up --prefix)"},
    {"--secure", "KEYSTORE_DIR", "DDS Security: every service authenticates as itself (qvsim keystore init DIR)"},
    {"--help", "", "this text"},
};

constexpr const char* kUsageHead =
    "usage: qvsim run [SCENARIO.yaml] [flags]   (no scenario: the embedded scenarios/demo.yaml)\n"
    "\n"
    "Runs dynamics, sensors, estimator and controller (each a process, or threads with --dds inproc),\n"
    "streams their logs, shows progress, writes DIR/summary.json and DIR/<service>.json.\n"
    "Exit codes: 0 ok, 1 a service failed or the run did not complete, 2 bad input.\n\nflags:\n";
bus::BackendKind parse_vendor(std::string_view flag, std::string_view text) {
  const std::optional<bus::BackendKind> kind = bus::backend_from_name(text);
  if (!kind || *kind == bus::BackendKind::inproc) {
    throw UsageError(std::string(flag) + ": expected fastdds or cyclone, got '" + std::string(text) + "'");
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
      throw UsageError("--dds: expected SERVICE=VENDOR, got '" + item + "'");
    }
    const std::string service = item.substr(0, eq);
    if (service == "recorder") {
      out.recorder_backend = parse_vendor("--dds recorder", std::string_view(item).substr(eq + 1));
      continue;
    }
    if (!out.backends.contains(service)) {
      throw UsageError("--dds: unknown service '" + service + "' (dynamics, sensors, estimator, controller)");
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

std::optional<LaunchOptions> parse_options(std::span<const std::string> args) {
  LaunchOptions out;
  if (!args.empty() && !args.front().starts_with("-")) {
    out.scenario_path = args.front();
    args = args.subspan(1);
  }
  const ParsedFlags flags = ParsedFlags::parse(args, kFlags);
  if (flags.has("--help")) {
    return std::nullopt;
  }
  if (const auto v = flags.value("--duration")) {
    out.duration_s = parse_number("--duration", *v, core::Bound::positive);
  }
  parse_dds(flags.value("--dds").value_or("fastdds"), out);
  if (const auto v = flags.value("--domain")) {
    const long id = parse_integer("--domain", *v, 0);
    if (id > static_cast<long>(bus::kMaxDomainId)) {
      throw UsageError("--domain: must be <= " + std::to_string(bus::kMaxDomainId) + ", got '" + *v + "'");
    }
    out.domain_id = static_cast<std::uint32_t>(id);
  }
  out.out_dir = flags.value("--out").value_or(default_out_dir());
  out.record = !flags.has("--no-record");
  if (const auto v = flags.value("--log-level")) {
    out.log_level = *v;  // checked by the services; in-process below
  }
  if (const auto v = flags.value("--timeout")) {
    out.timeout_s = parse_number("--timeout", *v, core::Bound::positive);
  }
  if (const auto v = flags.value("--deployment")) {
    if (flags.has("--dds")) {
      throw UsageError("--dds: not with --deployment (the deployment file names each service's vendor)");
    }
    out.deployment = launch::load_deployment(*v, flags.value("--hosts-prefix"));
    for (auto& [name, backend] : out.backends) {
      backend = out.deployment->services.at(name).dds;
    }
  } else if (flags.has("--hosts-prefix")) {
    throw UsageError("--hosts-prefix: only with --deployment");
  }
  if (const auto v = flags.value("--secure")) {
    if (out.inproc) {
      throw UsageError("--secure: not with --dds inproc (the in-process bus has no wire to protect)");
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
          "--secure: a mixed-vendor run cannot be secure: Fast DDS 2.9.1 and Cyclone 0.10.2 cannot complete the "
          "security handshake with each other (docs/dds.md)");
    }
    out.secure_dir = fs::absolute(*v).string();
  }
  return out;
}
}  // namespace

int run_run_command(std::span<const std::string> args) {
  std::optional<LaunchOptions> options;
  try {
    options = parse_options(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "qvsim run: %s\n%s%s", e.what(), kUsageHead, flags_help(kFlags).c_str());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim run: %s\n", e.what());
    return kExitBadInput;
  }
  if (!options) {
    std::fputs(kUsageHead, stdout);
    std::fputs(flags_help(kFlags).c_str(), stdout);
    return kExitOk;
  }
  switch (launch::run_scenario(*options)) {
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

}  // namespace qvsim::cli
