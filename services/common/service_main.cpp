#include "common/service_main.hpp"

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <optional>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>

#include "common/fault_listener.hpp"

namespace qvsim::services {
namespace {

/// --extra-readers: more would make a lockstep start wait for readers that never come.
constexpr std::uint32_t kMaxExtraReaders = 64;

std::vector<std::string> split_commas(std::string_view text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? text.size() : comma;
    if (end > start) {
      out.emplace_back(text.substr(start, end - start));
    }
    start = end + 1;
  }
  return out;
}

std::uint32_t parse_domain(std::string_view text) {
  std::uint32_t n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() || n > bus::kMaxDomainId) {
    throw UsageError("--domain: expected an integer 0.." + std::to_string(bus::kMaxDomainId) + ", got '" +
                     std::string(text) + "'");
  }
  return n;
}

/// "ADDR:PORT" of --discovery-server; the address is checked by the bus.
bus::Discovery parse_server(std::string_view text) {
  const std::size_t colon = text.rfind(':');
  std::uint32_t port = 0;
  const char* end = text.data() + text.size();
  const bool parsed = colon != std::string_view::npos && colon > 0 && colon + 1 < text.size() && [&] {
    const auto [ptr, ec] = std::from_chars(text.data() + colon + 1, end, port);
    return ec == std::errc() && ptr == end;
  }();
  if (!parsed || port == 0 || port > 65535) {
    throw UsageError("--discovery-server: expected ADDR:PORT (port 1..65535), got '" + std::string(text) + "'");
  }
  bus::Discovery d;
  d.mode = bus::DiscoveryMode::server;
  d.server_address = std::string(text.substr(0, colon));
  d.server_port = static_cast<std::uint16_t>(port);
  return d;
}

double parse_duration(std::string_view text) {
  double x = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() || !std::isfinite(x) || x <= 0.0) {
    throw UsageError("--duration-s: expected a number of seconds > 0, got '" + std::string(text) + "'");
  }
  return x;
}

/// "state=2,estimate=2,measurement=1,command=1" (any of them; the others stay 0).
core::ExtraReaders parse_extra_readers(std::string_view text) {
  core::ExtraReaders out;
  const std::pair<std::string_view, std::uint32_t*> topics[] = {
      {"state", &out.state}, {"estimate", &out.estimate}, {"measurement", &out.measurement}, {"command", &out.command}};
  for (const std::string& item : split_commas(text)) {
    const std::size_t eq = item.find('=');
    const std::string_view name = std::string_view(item).substr(0, eq);
    const auto topic = std::find_if(std::begin(topics), std::end(topics), [&](const auto& t) { return t.first == name; });
    std::uint32_t n = 0;
    const char* first = item.data() + (eq == std::string::npos ? item.size() : eq + 1);
    const char* last = item.data() + item.size();
    const auto [end, ec] = std::from_chars(first, last, n);
    if (topic == std::end(topics) || eq == std::string::npos || ec != std::errc() || end != last || first == last ||
        n > kMaxExtraReaders) {
      throw UsageError("--extra-readers: expected TOPIC=N items (state, estimate, measurement, command; N 0.." +
                       std::to_string(kMaxExtraReaders) + "), got '" + item + "'");
    }
    *topic->second = n;
  }
  return out;
}

spdlog::level::level_enum parse_level(std::string_view text) {
  // The names the usage text promises (spdlog's own are "warning" and "err").
  constexpr std::pair<std::string_view, spdlog::level::level_enum> kLevels[] = {
      {"trace", spdlog::level::trace}, {"debug", spdlog::level::debug}, {"info", spdlog::level::info},
      {"warn", spdlog::level::warn},   {"error", spdlog::level::err}};
  for (const auto& [name, level] : kLevels) {
    if (text == name) {
      return level;
    }
  }
  throw UsageError("--log-level: expected trace, debug, info, warn or error, got '" + std::string(text) + "'");
}

/// Waits for SIGINT/SIGTERM (blocked in every thread, so only this one sees them) and requests
/// stop. sigtimedwait with a short timeout lets the destructor end the thread without a signal.
class SignalWatcher final {
 public:
  explicit SignalWatcher(std::stop_source stop, std::shared_ptr<spdlog::logger> log)
      : thread_([stop, log](std::stop_token done) mutable {
          sigset_t set;
          sigemptyset(&set);
          sigaddset(&set, SIGINT);
          sigaddset(&set, SIGTERM);
          const timespec timeout{0, 100'000'000};
          while (!done.stop_requested()) {
            const int sig = sigtimedwait(&set, nullptr, &timeout);
            if (sig == SIGINT || sig == SIGTERM) {
              log->info("{} received: stopping", sig == SIGINT ? "SIGINT" : "SIGTERM");
              stop.request_stop();
            }
          }
        }) {}

 private:
  std::jthread thread_;
};

void block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

}  // namespace

ServiceOptions parse_service_options(int argc, const char* const* argv) {
  ServiceOptions out;
  bool have_scenario = false;
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      out.help = true;
      return out;
    }
    if (!arg.starts_with("--")) {
      throw UsageError("unexpected argument '" + std::string(arg) + "'");
    }
    if (arg == "--resume") {
      out.resume = true;
      continue;
    }
    std::string_view key = arg;
    std::optional<std::string_view> value;
    if (const std::size_t eq = arg.find('='); eq != std::string_view::npos) {
      key = arg.substr(0, eq);
      value = arg.substr(eq + 1);
    } else if (i + 1 < argc) {
      value = argv[++i];
    }
    if (!value) {
      throw UsageError(std::string(key) + ": a value is required");
    }
    if (key == "--scenario") {
      out.scenario_path = *value;
      have_scenario = true;
    } else if (key == "--dds") {
      const std::optional<bus::BackendKind> kind = bus::backend_from_name(*value);
      if (!kind || *kind == bus::BackendKind::inproc) {
        throw UsageError("--dds: expected fastdds or cyclone, got '" + std::string(*value) +
                         "' (inproc is in-process only: use qvsim run --dds inproc)");
      }
      out.backend = *kind;
    } else if (key == "--domain") {
      out.domain_id = parse_domain(*value);
    } else if (key == "--out") {
      out.out_dir = *value;
    } else if (key == "--log-level") {
      out.log_level = parse_level(*value);
    } else if (key == "--interfaces") {
      out.interfaces = split_commas(*value);
      if (out.interfaces.empty()) {
        throw UsageError("--interfaces: expected ADDR[,ADDR...]");
      }
    } else if (key == "--peers" || key == "--discovery-server") {
      if (out.discovery.mode != bus::DiscoveryMode::multicast) {
        throw UsageError(std::string(key) + ": only one of --peers and --discovery-server");
      }
      if (key == "--peers") {
        out.discovery.mode = bus::DiscoveryMode::peers;
        out.discovery.peers = split_commas(*value);
        if (out.discovery.peers.empty()) {
          throw UsageError("--peers: expected ADDR[,ADDR...]");
        }
      } else {
        out.discovery = parse_server(*value);
      }
    } else if (key == "--rejoin-tick") {
      char* end = nullptr;
      const std::string text(*value);
      const unsigned long long k = std::strtoull(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || text.front() == '-') {
        throw UsageError("--rejoin-tick: expected a tick number, got '" + text + "'");
      }
      out.rejoin_tick = k;
    } else if (key == "--duration-s") {
      out.overrides.duration_s = parse_duration(*value);
    } else if (key == "--extra-readers") {
      out.overrides.extra_readers = parse_extra_readers(*value);
    } else if (key == "--secure") {
      out.secure_dir = *value;  // checked by the bus, which names a missing file
      if (out.secure_dir.empty()) {
        throw UsageError("--secure: expected the keystore folder");
      }
    } else if (key == "--identity") {
      out.identity = *value;
    } else {
      throw UsageError("unknown option '" + std::string(key) + "'");
    }
  }
  if (!out.identity.empty() && out.secure_dir.empty()) {
    throw UsageError("--identity: only with --secure DIR");
  }
  if (!have_scenario || out.scenario_path.empty()) {
    throw UsageError("--scenario FILE.yaml is required");
  }
  return out;
}

std::string usage_text(std::string_view service) {
  return "usage: qvsim-" + std::string(service) +
         " --scenario FILE.yaml [--dds fastdds|cyclone] [--domain N] [--out DIR]\n"
         "       [--log-level trace|debug|info|warn|error] [--interfaces ADDR,...] [--resume] [--rejoin-tick K]\n"
         "       [--duration-s SECONDS] [--extra-readers state=N,estimate=N,measurement=N,command=N]\n"
         "       [--peers ADDR,... | --discovery-server ADDR:PORT]\n"
         "       [--secure KEYSTORE_DIR [--identity NAME]]   DDS Security (default identity: the service)\n";
}

std::shared_ptr<spdlog::logger> make_service_logger(std::string_view service, spdlog::level::level_enum level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(std::string(service), std::move(sink));
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  logger->set_level(level);
  return logger;
}

bus::BusConfig service_bus_config(const ServiceOptions& options, std::string_view service,
                                  const core::SimScenario& scenario) {
  bus::BusConfig config;
  config.backend = options.backend;
  config.domain_id = options.domain_id;
  config.service = std::string(service);
  config.interfaces = options.interfaces;
  config.discovery = options.discovery;
  config.qos_set = scenario.dynamics.lockstep ? bus::QosSet::lockstep : bus::QosSet::realtime;
  if (!options.secure_dir.empty()) {
    config.security = bus::SecurityConfig{options.secure_dir, options.identity.empty() ? std::string(service) : options.identity};
  }
  return config;
}

int run_service_main(int argc, const char* const* argv, std::string_view service,
                     const std::function<ServiceResult(const ServiceContext&)>& body) {
  block_stop_signals();  // first: every thread created later inherits the mask
  ServiceOptions options;
  try {
    options = parse_service_options(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "qvsim-%.*s: %s\n%s", static_cast<int>(service.size()), service.data(), e.what(),
                 usage_text(service).c_str());
    return 2;
  }
  if (options.help) {
    std::fputs(usage_text(service).c_str(), stdout);
    return 0;
  }
  const std::shared_ptr<spdlog::logger> log = make_service_logger(service, options.log_level);
  core::SimScenario scenario;
  try {
    scenario = core::load_sim_scenario(options.scenario_path, options.overrides);
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return 2;
  }
  std::optional<bus::Bus> bus;
  try {
    bus.emplace(service_bus_config(options, service, scenario));
  } catch (const std::exception& e) {
    log->error("cannot make the bus: {}", e.what());
    return 1;
  }
  log->info("starting: scenario {}, {} domain {}, {} mode", options.scenario_path, bus::backend_name(options.backend),
            options.domain_id, scenario.dynamics.lockstep ? "lockstep" : "real-time");

  // The publish-path faults of qvsim/fault (fault_listener.hpp), for the services that publish.
  std::optional<FaultListener> faults;
  try {
    if (!published_topics(service).empty()) {
      faults.emplace(scenario, *bus, log);
    }
  } catch (const std::exception& e) {
    log->error("cannot subscribe to qvsim/fault: {}", e.what());
    return 1;
  }
  std::stop_source stop;
  ServiceResult result;
  {
    const SignalWatcher watcher(stop, log);
    try {
      result = body(ServiceContext{options, scenario, *bus, log, stop.get_token()});
    } catch (const std::exception& e) {
      log->error("failed: {}", e.what());
      result.ok = false;
      result.summary["error"] = e.what();
    }
  }
  core::Json summary = core::Json::object();
  summary["service"] = service;
  summary["ok"] = result.ok;
  summary["stopped_by_signal"] = stop.stop_requested();
  summary.update(result.summary);
  if (faults) {
    summary["fault_shim"] = faults->summary();
    faults.reset();
  }
  try {
    core::write_json_file(options.out_dir, service, summary);
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return 1;
  }
  log->info("{} (summary in {}/{}.json)", result.ok ? "done" : "finished with errors", options.out_dir, service);
  return result.ok ? 0 : 1;
}

}  // namespace qvsim::services
