#include "common/service_main.hpp"

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <limits>
#include <optional>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>

#include "cli/cli_args.hpp"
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
    throw UsageError("--discovery-server", "expected ADDR:PORT (port 1..65535), got '" + std::string(text) + "'");
  }
  bus::Discovery d;
  d.mode = bus::DiscoveryMode::server;
  d.server_address = std::string(text.substr(0, colon));
  d.server_port = static_cast<std::uint16_t>(port);
  return d;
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
      throw UsageError("--extra-readers", "expected TOPIC=N items (state, estimate, measurement, command; N 0.." +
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
  throw UsageError("--log-level", "expected trace, debug, info, warn or error, got '" + std::string(text) + "'");
}

/// The shared flags as given, before resolve() checks them against each other.
struct ServiceFlags final {
  std::optional<std::string> scenario, dds, out, log_level, interfaces, peers, discovery_server, extra_readers,
      secure, identity;
  std::optional<long> domain, rejoin_tick;
  std::optional<double> duration_s;
  bool resume = false;
};

void declare_service_flags(cli::Command app, ServiceFlags& f) {
  cli::add_text(app, "--scenario", f.scenario, "FILE.yaml", "the run's scenario").required();
  cli::add_text(app, "--dds", f.dds, "fastdds|cyclone", "DDS vendor (default fastdds)");
  cli::add_integer(app, "--domain", f.domain, 0, bus::kMaxDomainId, "N", "DDS domain (default 0)");
  cli::add_text(app, "--out", f.out, "DIR", "where <service>.json goes (default .)");
  cli::add_text(app, "--log-level", f.log_level, "LEVEL", "trace, debug, info (default), warn or error");
  cli::add_text(app, "--interfaces", f.interfaces, "ADDR,...", "the addresses DDS binds to (default 127.0.0.1)");
  cli::add_text(app, "--peers", f.peers, "ADDR,...", "static unicast discovery peers (instead of multicast)");
  cli::add_text(app, "--discovery-server", f.discovery_server, "ADDR:PORT",
                "Fast DDS discovery server (instead of multicast)");
  cli::add_switch(app, "--resume", f.resume, "continue from the saved state (a restarted dynamics)");
  cli::add_integer(app, "--rejoin-tick", f.rejoin_tick, 0, std::numeric_limits<long>::max(), "K",
                   "lockstep: a restarted service joins at tick K and takes no earlier input");
  cli::add_number(app, "--duration-s", f.duration_s, core::Bound::positive, "SECONDS",
                  "the run's duration instead of the scenario's (qvsim run --duration)");
  cli::add_text(app, "--extra-readers", f.extra_readers, "TOPIC=N,...",
                "readers beyond the services' (state, estimate, measurement, command): qvsim run's monitor and "
                "recorder");
  cli::add_text(app, "--secure", f.secure, "KEYSTORE_DIR", "DDS Security with this keystore (qvsim keystore init)");
  cli::add_text(app, "--identity", f.identity, "NAME", "the keystore identity (default: the service's name)");
}

void resolve(const ServiceFlags& f, ServiceOptions& out) {
  out.scenario_path = *f.scenario;
  if (out.scenario_path.empty()) {
    throw UsageError("--scenario", "expected FILE.yaml, got ''");
  }
  if (f.dds) {
    const std::optional<bus::BackendKind> kind = bus::backend_from_name(*f.dds);
    if (!kind || *kind == bus::BackendKind::inproc) {
      throw UsageError("--dds", "expected fastdds or cyclone, got '" + *f.dds +
                                    "' (inproc is in-process only: use qvsim run --dds inproc)");
    }
    out.backend = *kind;
  }
  out.domain_id = static_cast<std::uint32_t>(f.domain.value_or(0));
  out.out_dir = f.out.value_or(out.out_dir);
  if (f.log_level) {
    out.log_level = parse_level(*f.log_level);
  }
  if (f.interfaces) {
    out.interfaces = split_commas(*f.interfaces);
    if (out.interfaces.empty()) {
      throw UsageError("--interfaces", "expected ADDR[,ADDR...]");
    }
  }
  if (f.peers && f.discovery_server) {
    throw UsageError("--peers and --discovery-server: only one of them");
  }
  if (f.peers) {
    out.discovery.mode = bus::DiscoveryMode::peers;
    out.discovery.peers = split_commas(*f.peers);
    if (out.discovery.peers.empty()) {
      throw UsageError("--peers", "expected ADDR[,ADDR...]");
    }
  }
  if (f.discovery_server) {
    out.discovery = parse_server(*f.discovery_server);
  }
  out.resume = f.resume;
  if (f.rejoin_tick) {
    out.rejoin_tick = static_cast<std::uint64_t>(*f.rejoin_tick);
  }
  out.overrides.duration_s = f.duration_s;
  if (f.extra_readers) {
    out.overrides.extra_readers = parse_extra_readers(*f.extra_readers);
  }
  out.secure_dir = f.secure.value_or("");  // checked by the bus, which names a missing file
  if (f.secure && out.secure_dir.empty()) {
    throw UsageError("--secure", "expected the keystore folder");
  }
  out.identity = f.identity.value_or("");
  if (f.identity && out.secure_dir.empty()) {
    throw UsageError("--identity", "only with --secure DIR");
  }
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

ServiceOptions parse_service_options(int argc, const char* const* argv, std::string_view service,
                                     const ExtraFlags& extra) {
  ServiceFlags f;
  const std::string program = "qvsim-" + std::string(service);
  ServiceOptions out;
  out.help_text = cli::parse_program(
      program, program + ": the " + std::string(service) + " service of a qvsim run (docs/services.md)",
      "Exit codes: 0 ok (also after SIGINT/SIGTERM), 1 the service failed, 2 bad command line or scenario.",
      [&](cli::Command app) {
        declare_service_flags(app, f);
        if (extra.declare) {
          extra.declare(app);
        }
      },
      argc, argv);
  out.help = !out.help_text.empty();
  if (out.help) {
    return out;
  }
  resolve(f, out);
  if (extra.check) {
    extra.check();
  }
  return out;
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

core::Json summary_json(const SummaryEnvelope& envelope, const core::Json& body) {
  core::Json j = core::write_fields(envelope);
  j.update(body);
  return j;
}

int run_service_main(int argc, const char* const* argv, std::string_view service,
                     const std::function<ServiceResult(const ServiceContext&)>& body, const ExtraFlags& extra) {
  block_stop_signals();  // first: every thread created later inherits the mask
  ServiceOptions options;
  try {
    options = parse_service_options(argc, argv, service, extra);
  } catch (const UsageError& e) {
    return cli::report_usage_error("qvsim-" + std::string(service), e);
  }
  if (options.help) {
    std::fputs(options.help_text.c_str(), stdout);
    return cli::kExitOk;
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
  SummaryEnvelope envelope{.service = std::string(service)};
  {
    const SignalWatcher watcher(stop, log);
    try {
      result = body(ServiceContext{options, scenario, *bus, log, stop.get_token()});
    } catch (const std::exception& e) {
      log->error("failed: {}", e.what());
      result.ok = false;
      envelope.error = e.what();
    }
  }
  envelope.ok = result.ok;
  envelope.stopped_by_signal = stop.stop_requested();
  // Who this participant found, and on a secure bus when each handshake ended: a start that
  // stalled names its pair and the phase (docs/dds.md "Secure start-up").
  if (!result.ok || !options.secure_dir.empty()) {
    log->log(result.ok ? spdlog::level::info : spdlog::level::warn, "participants: {}",
             bus::describe_peers(bus->peers()));
  }
  if (faults) {
    envelope.fault_shim = faults->summary();
    faults.reset();
  }
  try {
    core::write_json_file(options.out_dir, service, summary_json(envelope, result.summary));
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return 1;
  }
  log->info("{} (summary in {}/{}.json)", result.ok ? "done" : "finished with errors", options.out_dir, service);
  return result.ok ? 0 : 1;
}

}  // namespace qvsim::services
