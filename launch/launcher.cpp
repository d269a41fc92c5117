#include "launch/launcher.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stop_token>
#include <thread>

#include <fmt/format.h>

#include "bus/bus.hpp"
#include "core/json_file.hpp"
#include "common/service_main.hpp"
#include "common/startup_marks.hpp"
#include "controller/controller_service.hpp"
#include "core/sim_scenario.hpp"
#include "core/yaml_config.hpp"
#include "launch/demo_scenario.hpp"
#include "launch/deployment.hpp"
#include "dynamics/dynamics_service.hpp"
#include "estimator/estimator_service.hpp"
#include "launch/fault_supervisor.hpp"
#include "process/child_process.hpp"
#include "launch/resource_usage.hpp"
#include "launch/run_control.hpp"
#include "launch/run_monitor.hpp"
#include "launch/run_recording.hpp"
#include "launch/run_summary.hpp"
#include "launch/service_reports.hpp"
#include "launch/service_runner.hpp"
#include "launch/supervision.hpp"
#include "sensors/sensors_service.hpp"

namespace qvsim::launch {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using messages::ServiceId;

/// Estimate error below which the estimate counts as converged (the requirement's 1°).
constexpr double kConvergedDeg = 1.0;

/// The scenario file's text (or the embedded demo's), as given.
std::string scenario_file_text(const LaunchOptions& options) {
  if (options.scenario_path.empty()) {
    return std::string(demo_scenario_text());
  }
  std::ifstream in(options.scenario_path);
  if (!in) {
    throw core::ConfigError(options.scenario_path + ": cannot read the file");
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

/// What qvsim run changes in the scenario for this run: --duration, and the readers outside the
/// services that the lockstep writers must wait for before their first sample: the monitor's
/// (state, estimate) and the recorder's (every topic), on top of any the scenario itself counts
/// (an external monitor, a test's probe).
core::ScenarioOverrides run_overrides(const LaunchOptions& options) {
  const std::uint32_t recorder = options.record ? 1 : 0;
  core::ScenarioOverrides o;
  o.duration_s = options.duration_s;
  o.recording_compression = options.compression;
  o.extra_readers = {.state = 1 + recorder, .estimate = 1 + recorder, .measurement = recorder, .command = recorder};
  return o;
}

/// The service flags that carry run_overrides to every service process (service_main.hpp).
std::vector<std::string> override_flags(const LaunchOptions& options) {
  const core::ScenarioOverrides o = run_overrides(options);
  const core::ExtraReaders& r = o.extra_readers;
  std::vector<std::string> flags{"--extra-readers", fmt::format("state={},estimate={},measurement={},command={}",
                                                                r.state, r.estimate, r.measurement, r.command)};
  if (o.duration_s) {
    flags.insert(flags.end(), {"--duration-s", fmt::format("{}", *o.duration_s)});  // shortest exact text
  }
  return flags;
}

/// Blocks SIGINT/SIGTERM in this thread (and every thread it creates later); they are then read
/// with sigtimedwait by the supervision loop.
sigset_t block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

/// Waits up to `timeout` for SIGINT/SIGTERM; the signal number or 0.
fs::path binary_dir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : self.parent_path();
}

/// Where the service binaries are (LaunchOptions::service_dir).
fs::path service_dir(const LaunchOptions& options) {
  return options.service_dir.empty() ? binary_dir() : fs::path(options.service_dir);
}

std::string fmt_opt(const std::optional<double>& v, const char* unit) {
  return v ? fmt::format("{:.3f}{}", *v, unit) : std::string("-");
}

void print_progress(const RunMonitor& monitor, double duration_s, Clock::time_point start) {
  const MonitorProgress p = monitor.progress();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  process::print_line(fmt::format("[qvsim run] sim {:.2f}/{:.2f} s  RTF {:.1f}  pointing error {}  estimate error {}",
                         p.sim_time_s, duration_s, wall > 0 ? p.sim_time_s / wall : 0.0,
                         fmt_opt(p.pointing_error_deg, " deg"), fmt_opt(p.attitude_error_deg, " deg")));
}

/// The vendor of the launcher's own participants (its monitor): the one most services use (the
/// vendors interoperate); Fast DDS on a tie.
bus::BackendKind monitor_backend(const LaunchOptions& options) {
  if (options.inproc) {
    return bus::BackendKind::inproc;
  }
  int cyclone = 0;
  for (const auto& [name, kind] : options.backends) {
    cyclone += kind == bus::BackendKind::cyclone ? 1 : 0;
  }
  return cyclone > 2 ? bus::BackendKind::cyclone : bus::BackendKind::fastdds;
}

/// This process's user + system CPU time so far, s.
double own_cpu_s() {
  struct rusage usage {};
  ::getrusage(RUSAGE_SELF, &usage);
  return process::cpu_seconds(usage);
}

/// Writes DIR/summary.json (run_summary.hpp) and returns what it judged.
RunSummary write_summary(const LaunchOptions& options, const core::SimScenario& scenario, const RunMonitor& monitor,
                   const std::vector<ServiceOutcome>& outcomes, double wall_s, bool stopped, ServiceReports reports,
                   const core::Json& faults, const core::Json& resources, const services::StartupMarks& marks) {
  RunFacts facts;
  facts.startup_s = marks;
  facts.scenario = options.scenario_path.empty() ? std::string(kEmbeddedDemoName) : options.scenario_path;
  facts.seed = scenario.seed;
  facts.duration_s = scenario.duration_s;
  facts.tick_s = scenario.dynamics.tick_s;
  facts.lockstep = scenario.dynamics.lockstep;
  facts.domain = options.domain_id;
  facts.inproc = options.inproc;
  facts.monitor_backend = monitor_backend(options);
  facts.outcomes = outcomes;
  facts.wall_s = wall_s;
  facts.launcher_cpu_s = own_cpu_s();
  facts.stopped = stopped;
  facts.monitor = monitor.figures(kConvergedDeg);
  facts.monitor_sim_time_s = monitor.progress().sim_time_s;
  facts.converged_threshold_deg = kConvergedDeg;
  facts.reports = std::move(reports);
  facts.had_faults = !scenario.faults.empty() || !faults.empty();  // scenario faults, or qvsim fault at run time
  facts.faults = faults;
  facts.continuity = monitor.continuity();
  facts.resources = resources;
  if (options.record) {
    facts.recording_file = (fs::path(options.out_dir) / kRecordingFile).string();
  }
  if (options.deployment) {
    facts.deployment = options.deployment->source;
    for (const auto& [name, d] : options.deployment->services) {
      facts.namespaces[name] = options.deployment->netns_of(d.host);
    }
  }
  RunSummary summary = summarize(std::move(facts));
  core::write_json_file(options.out_dir, "summary", to_json(summary));
  return summary;
}

/// The last line of a run: complete or not, and why not (summary.json "incomplete").
std::string verdict(const RunSummary& s) {
  if (s.complete) {
    return "complete";
  }
  const std::string who = s.incomplete && !s.incomplete->service.empty() ? s.incomplete->service + ": " : "";
  return "NOT complete (" + who + (s.incomplete ? s.incomplete->reason : std::string("no reason recorded")) + ")";
}

// --- the two ways to run the services -----------------------------------------------------

/// iproute2's `ip`, for `ip netns exec` (process::ChildProcess execs a path, it does not search PATH).
std::string ip_binary() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(p, X_OK) == 0) {
      return p;
    }
  }
  throw std::runtime_error("--deployment: iproute2's ip not found (tools/install-deps.sh installs it)");
}

/// The service binaries' flags for a deployment's discovery setting (none for multicast).
std::vector<std::string> discovery_flags(const Deployment& deployment) {
  const bus::Discovery d = deployment.bus_discovery();
  switch (d.mode) {
    case bus::DiscoveryMode::peers: {
      std::string list;
      for (const std::string& a : d.peers) {
        list += (list.empty() ? "" : ",") + a;
      }
      return {"--peers", list};
    }
    case bus::DiscoveryMode::server:
      return {"--discovery-server", d.server_address + ":" + std::to_string(d.server_port)};
    case bus::DiscoveryMode::multicast:
      break;
  }
  return {};
}

/// An executable found on PATH (process::ChildProcess execs a path).
std::string program_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0) {
      return candidate.string();
    }
  }
  throw std::runtime_error(name + " not found on PATH (fastdds-tools; tools/install-deps.sh installs it)");
}

/// The Fast DDS discovery server of a `discovery: {server: ...}` deployment, in its host's
/// namespace: `fast-discovery-server -i 0 -l ADDR -p PORT` (the program `fastdds discovery` runs;
/// exec'd directly so that our SIGTERM reaches it), with a profile that keeps it to UDPv4 on that
/// address (its default is every interface plus shared memory).
std::unique_ptr<process::ChildProcess> start_discovery_server(const Deployment& deployment, const fs::path& out_dir) {
  const bus::Discovery d = deployment.bus_discovery();
  const fs::path profile = out_dir / "discovery_server.xml";
  std::ofstream xml(profile);
  xml << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
         "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\"><profiles>\n"
         "<transport_descriptors><transport_descriptor><transport_id>udp</transport_id><type>UDPv4</type>"
         "<interfaceWhiteList><address>"
      << d.server_address
      << "</address></interfaceWhiteList></transport_descriptor></transport_descriptors>\n"
         "<participant profile_name=\"qvsim_discovery_server\" is_default_profile=\"true\"><rtps>"
         "<userTransports><transport_id>udp</transport_id></userTransports>"
         "<useBuiltinTransports>false</useBuiltinTransports>"
         // The tool takes the protocol from the profile once one is given.
         "<builtin><discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config></builtin>"
         "</rtps></participant></profiles></dds>\n";
  if (!xml.flush()) {
    throw std::runtime_error("cannot write " + profile.string());
  }
  return std::make_unique<process::ChildProcess>(
      "discovery-server", ip_binary(),
      std::vector<std::string>{"netns", "exec", deployment.netns_of(deployment.discovery.server_host),
                               program_on_path("fast-discovery-server"), "-i", "0", "-l", d.server_address, "-p",
                               std::to_string(d.server_port), "-x", profile.string()});
}

/// One service process: the binary, or in a deployment `ip netns exec <ns> binary ...` (ip execs
/// the binary in place, so the child's pid is the service's and signals reach it) bound to the
/// host's interfaces.
std::unique_ptr<process::ChildProcess> spawn_service(const LaunchOptions& options, const fs::path& scenario_file, const char* name,
                                            bool resume, std::optional<std::uint64_t> rejoin_tick) {
  const fs::path binary = service_dir(options) / (std::string("qvsim-") + name);
  std::vector<std::string> args{"--scenario", scenario_file.string(), "--dds",
                                std::string(bus::backend_name(options.backends.at(name))), "--domain",
                                std::to_string(options.domain_id), "--out", options.out_dir, "--log-level",
                                options.log_level};
  const std::vector<std::string> overrides = override_flags(options);
  args.insert(args.end(), overrides.begin(), overrides.end());
  if (resume) {
    args.emplace_back("--resume");
  }
  if (rejoin_tick) {
    args.insert(args.end(), {"--rejoin-tick", std::to_string(*rejoin_tick)});
  }
  if (!options.secure_dir.empty()) {
    args.insert(args.end(), {"--secure", options.secure_dir});  // identity: the service's name
  }
  if (!options.deployment) {
    return std::make_unique<process::ChildProcess>(name, binary.string(), args);
  }
  const DeploymentService& d = options.deployment->services.at(name);
  std::string interfaces;
  for (const std::string& a : d.interfaces) {
    interfaces += (interfaces.empty() ? "" : ",") + a;
  }
  std::vector<std::string> wrapped{"netns", "exec", options.deployment->netns_of(d.host), binary.string()};
  wrapped.insert(wrapped.end(), args.begin(), args.end());
  wrapped.insert(wrapped.end(), {"--interfaces", interfaces});
  const std::vector<std::string> discovery = discovery_flags(*options.deployment);
  wrapped.insert(wrapped.end(), discovery.begin(), discovery.end());
  return std::make_unique<process::ChildProcess>(name, ip_binary(), wrapped);
}

/// qvsim-recorder for DIR/run.mcap, started and waited for (run_recording.hpp); in a deployment
/// on the launcher's host.
std::unique_ptr<process::ChildProcess> spawn_recorder(const LaunchOptions& options, const fs::path& scenario_file,
                                             const core::SimScenario& scenario, bus::BackendKind backend) {
  const fs::path binary = service_dir(options) / "qvsim-recorder";
  std::vector<std::string> args{"--scenario", scenario_file.string(), "--dds", std::string(bus::backend_name(backend)),
                                "--domain", std::to_string(options.domain_id), "--out", options.out_dir,
                                "--log-level", options.log_level, "--file", kRecordingFile, "--expect-writers",
                                expected_writers(scenario), "--compression",
                                std::string(core::recording_compression_name(scenario.recording.compression))};
  const std::vector<std::string> overrides = override_flags(options);
  args.insert(args.end(), overrides.begin(), overrides.end());
  if (!options.secure_dir.empty()) {
    args.insert(args.end(), {"--secure", options.secure_dir});  // identity "recorder"
  }
  if (!options.deployment) {
    return spawn_recorder_process(binary.string(), args, options.out_dir);
  }
  const std::string& host = options.deployment->launcher_host;
  std::vector<std::string> wrapped{"netns", "exec", options.deployment->netns_of(host), binary.string()};
  wrapped.insert(wrapped.end(), args.begin(), args.end());
  wrapped.insert(wrapped.end(), {"--interfaces", options.deployment->host(host).address});
  const std::vector<std::string> discovery = discovery_flags(*options.deployment);
  wrapped.insert(wrapped.end(), discovery.begin(), discovery.end());
  return spawn_recorder_process(ip_binary(), wrapped, options.out_dir);
}

spdlog::level::level_enum parse_level(const std::string& text) {
  if (text == "error") {
    return spdlog::level::err;
  }
  const spdlog::level::level_enum level = spdlog::level::from_str(text);
  if (level == spdlog::level::off || text == "warning" || text == "err") {
    throw std::invalid_argument("--log-level: expected trace, debug, info, warn or error, got '" + text + "'");
  }
  return level;
}

/// A service thread of an in-process run: runs the service (made already), then writes
/// DIR/<name>.json as the binary would; 0 if it ended ok.
template <class Service>
std::function<int(std::stop_token)> service_thread_body(Service& service, std::string name, std::string out_dir,
                                                        std::shared_ptr<spdlog::logger> log) {
  return [&service, name = std::move(name), out_dir = std::move(out_dir), log = std::move(log)](std::stop_token stop) {
    services::SummaryEnvelope envelope{.service = name};
    core::Json body = core::Json::object();
    try {
      const auto result = service.run(stop);
      envelope.ok = result.ok;
      envelope.stopped_by_signal = stop.stop_requested();
      body = services::to_json(result);
    } catch (const std::exception& e) {
      log->error("failed: {}", e.what());
      envelope.error = e.what();
    }
    bool ok = envelope.ok;
    try {
      core::write_json_file(out_dir, name, services::summary_json(envelope, body));
    } catch (const std::exception& e) {
      log->error("{}", e.what());
      ok = false;
    }
    return ok ? 0 : 1;
  };
}

/// The four services of an in-process run on their buses, all made before any runs (every
/// endpoint exists before the first sample, so none is lost); the recorder subscribes before
/// them.
class InprocServices final {
 public:
  InprocServices(const LaunchOptions& options, const core::SimScenario& scenario, const std::string& scenario_yaml)
      : level_(parse_level(options.log_level)),
        service_options_(inproc_options(options)),
        recording_(options.record ? std::make_optional<InprocRecording>(
                                        services::service_bus_config(service_options_, messages::kRecorderName, scenario),
                                        options.out_dir, options.scenario_path, scenario_yaml,
                                        scenario.recording.compression, level_)
                                  : std::nullopt),
        estimator_bus_(bus_for(ServiceId::estimator, scenario)),
        controller_bus_(bus_for(ServiceId::controller, scenario)),
        sensors_bus_(bus_for(ServiceId::sensors, scenario)),
        dynamics_bus_(bus_for(ServiceId::dynamics, scenario)),
        estimator_(scenario, estimator_bus_, log_for(ServiceId::estimator)),
        controller_(scenario, controller_bus_, log_for(ServiceId::controller)),
        sensors_(scenario, sensors_bus_, log_for(ServiceId::sensors)),
        dynamics_(scenario, dynamics_bus_, log_for(ServiceId::dynamics)) {}

  /// The slot of `service`, its thread started.
  ServiceSlot start(ServiceId service, const std::string& out_dir) {
    ServiceSlot slot;
    slot.name = std::string(messages::service_name(service));
    const auto body = [&]() -> std::function<int(std::stop_token)> {
      switch (service) {
        case ServiceId::estimator: return service_thread_body(estimator_, slot.name, out_dir, log_for(service));
        case ServiceId::controller: return service_thread_body(controller_, slot.name, out_dir, log_for(service));
        case ServiceId::sensors: return service_thread_body(sensors_, slot.name, out_dir, log_for(service));
        case ServiceId::dynamics: break;
      }
      return service_thread_body(dynamics_, slot.name, out_dir, log_for(service));
    }();
    slot.runner = std::make_unique<ThreadRunner>(body);
    return slot;
  }

  /// The recording's exit code (0: complete), if there is one.
  std::optional<int> finish_recording() { return recording_ ? std::optional<int>(recording_->finish()) : std::nullopt; }

 private:
  static services::ServiceOptions inproc_options(const LaunchOptions& options) {
    services::ServiceOptions o;
    o.backend = bus::BackendKind::inproc;
    o.domain_id = options.domain_id;
    return o;
  }
  bus::Bus bus_for(ServiceId service, const core::SimScenario& scenario) const {
    return bus::Bus(services::service_bus_config(service_options_, messages::service_name(service), scenario));
  }
  std::shared_ptr<spdlog::logger> log_for(ServiceId service) const {
    return services::make_service_logger(messages::service_name(service), level_);
  }

  spdlog::level::level_enum level_;
  services::ServiceOptions service_options_;
  std::optional<InprocRecording> recording_;
  bus::Bus estimator_bus_, controller_bus_, sensors_bus_, dynamics_bus_;
  services::EstimatorService estimator_;
  services::ControllerService controller_;
  services::SensorsService sensors_;
  services::DynamicsService dynamics_;
};

/// The services of a process run, all at once in kServices order, each in its slot with the way
/// to restart it. Nothing is held here: the lockstep start handshake does the waiting, within the
/// services' own bound (dynamics.lockstep_timeout_s) — every writer waits until it has matched
/// each of its readers, the monitor's and the recorder's included (--extra-readers), and the
/// dynamics' tick 0 waits for the controller's command writer and every state reader. The
/// launcher used to wait for the recorder's ready and then hold the dynamics until the recorder
/// and the monitor had matched the other writers (up to 20 and 10 s): 0.3–0.5 s of serial waiting
/// before the dynamics even started (docs/performance.md "Start-up"), and a second bound racing
/// the controller's, which turned one slow monitor–estimator pair into a failed secure start
/// (issue 14).
std::vector<ServiceSlot> start_processes(const LaunchOptions& options, const fs::path& scenario_file,
                                         services::StartupMarks& marks) {
  std::vector<ServiceSlot> slots;
  for (const ServiceId service : kStartOrder) {
    const char* name = messages::service_name(service).data();  // a NUL-terminated literal
    services::mark_once(marks, std::string("spawn ") + name);
    ServiceSlot slot;
    slot.name = name;
    slot.spawn = [&options, scenario_file, name](bool resume, std::optional<std::uint64_t> rejoin_tick) {
      return std::make_unique<ProcessRunner>(spawn_service(options, scenario_file, name, resume, rejoin_tick));
    };
    slot.runner = slot.spawn(false, std::nullopt);
    slots.push_back(std::move(slot));
  }
  return slots;
}

/// The loop (supervision.hpp) over `slots`, its result as the summary's outcomes.
bool supervise_run(const LaunchOptions& options, const core::SimScenario& scenario, const RunMonitor& monitor,
                   const sigset_t& signals, std::vector<ServiceSlot>& slots, const SupervisionHooks& hooks,
                   std::vector<ServiceOutcome>& outcomes) {
  SupervisionLimits limits;  // the default graces: 15 s after the dynamics ended, 10 s after a stop
  limits.timeout_s = options.timeout_s;
  SupervisionHooks with_progress = hooks;
  const Clock::time_point start = Clock::now();
  with_progress.progress = [&] { print_progress(monitor, scenario.duration_s, start); };
  const SupervisionResult r = supervise(slots, signals, limits, with_progress);
  for (std::size_t i = 0; i < slots.size(); ++i) {
    outcomes.push_back(ServiceOutcome{slots[i].name,
                                      options.inproc ? bus::BackendKind::inproc : options.backends.at(slots[i].name),
                                      r.exit_codes[i], slots[i].restarts, slots[i].cpu_s});
  }
  return r.stopped;
}

/// A run of service processes: the recorder and the services spawned at once (start_processes
/// says why nothing waits), the fault supervision, the loop; then the recorder is stopped and the
/// faults' figures read.
bool run_processes(const LaunchOptions& options, const fs::path& scenario_file, const core::SimScenario& scenario,
                   RunMonitor& monitor, const bus::Bus& bus, const sigset_t& signals,
                   std::vector<ServiceOutcome>& outcomes, ServiceReports& reports, core::Json& faults_json,
                   core::Json& resources_json, services::StartupMarks& marks) {
  const bus::BackendKind recorder_backend = options.recorder_backend.value_or(bus.config().backend);
  std::unique_ptr<process::ChildProcess> recorder;
  if (options.record) {
    services::mark_once(marks, "spawn recorder");
    recorder = spawn_recorder(options, scenario_file, scenario, recorder_backend);
  }
  std::vector<ServiceSlot> slots = start_processes(options, scenario_file, marks);
  std::jthread late_monitor;  // LaunchOptions::monitor_estimates_after; joined before the monitor goes
  if (options.monitor_estimates_after) {
    late_monitor = std::jthread([&monitor, &bus, after = *options.monitor_estimates_after](std::stop_token stop) {
      std::mutex m;
      std::condition_variable_any cv;
      std::unique_lock lock(m);
      if (!cv.wait_for(lock, stop, after, [] { return false; }) && !stop.stop_requested()) {
        monitor.subscribe_estimates(bus);
      }
    });
  }
  if (recorder) {  // meanwhile it got ready; one that cannot record fails the run here
    wait_for_recorder_ready(*recorder, options.out_dir);
    services::mark_once(marks, "recorder ready");
  }
  FaultSupervisor faults(scenario, bus, monitor, options.deployment ? &*options.deployment : nullptr);
  ResourceMonitor resources;  // RSS and descriptors of every process, once a second
  std::vector<std::pair<std::string, pid_t>> extra_pids;
  if (recorder) {
    extra_pids.emplace_back(messages::kRecorderName, recorder->pid());
  }
  extra_pids.emplace_back("launcher", ::getpid());
  const bool stopped = supervise_run(options, scenario, monitor, signals, slots,
                                     SupervisionHooks{.faults = &faults, .resources = &resources, .extra_pids = extra_pids},
                                     outcomes);
  services::mark_once(marks, "services exited");
  if (recorder) {
    const int code = stop_recorder_process(*recorder);
    outcomes.push_back(ServiceOutcome{std::string(messages::kRecorderName), recorder_backend, code, 0,
                                      recorder->cpu_s()});
    services::mark_once(marks, "recorder exited");
  }
  reports = read_service_reports(options.out_dir);  // every process has written its summary now
  faults_json = faults.to_json(reports);
  resources_json = resources.to_json();
  return stopped;
}

/// A run of service threads on the in-process bus: the same loop, no faults (refused before),
/// nothing sampled (every service is this process).
bool run_threads(const LaunchOptions& options, const core::SimScenario& scenario, const std::string& scenario_yaml,
                 const RunMonitor& monitor, const sigset_t& signals, std::vector<ServiceOutcome>& outcomes,
                 ServiceReports& reports) {
  InprocServices services(options, scenario, scenario_yaml);
  std::vector<ServiceSlot> slots;
  for (const ServiceId service : kStartOrder) {
    slots.push_back(services.start(service, options.out_dir));
  }
  const bool stopped = supervise_run(options, scenario, monitor, signals, slots, SupervisionHooks{}, outcomes);
  slots.clear();  // joins the threads
  if (const std::optional<int> code = services.finish_recording()) {
    outcomes.push_back(ServiceOutcome{std::string(messages::kRecorderName), bus::BackendKind::inproc, *code, 0, std::nullopt});
  }
  reports = read_service_reports(options.out_dir);
  return stopped;
}

}  // namespace

LaunchStatus run_scenario(const LaunchOptions& options) {
  // First, before any thread exists (the monitor's bus makes some): they all inherit the mask.
  const sigset_t signals = block_stop_signals();
  services::StartupMarks marks;  // summary.json "startup_s"
  services::mark_once(marks, "launch");
  core::SimScenario scenario;
  std::string text;
  try {
    if (options.inproc) {
      parse_level(options.log_level);
    }
    // Parsed once, with this run's overrides; the services parse the same file with the same
    // overrides (their flags), so a bad file is refused here, with its file:line reason.
    const std::string origin = options.scenario_path.empty() ? std::string(kEmbeddedDemoName) : options.scenario_path;
    const core::ScenarioOverrides overrides = run_overrides(options);
    const std::string file_text = scenario_file_text(options);
    scenario = core::parse_sim_scenario(file_text, origin, overrides);
    // DIR/scenario.yaml, which the service processes read: the file as given (so that
    // `qvsim run DIR/scenario.yaml` runs it again), and in a comment what this run overrode.
    std::string flags;
    for (const std::string& f : override_flags(options)) {
      flags += " " + f;
    }
    text = "# " + origin + " as given; qvsim run's overrides for this run: " + core::describe(overrides) +
           " (every service got:" + flags + ")\n" + file_text;
    if (options.inproc && !scenario.faults.empty()) {
      throw std::invalid_argument("--dds inproc: the scenario's faults need service processes");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim run: %s\n", e.what());
    return LaunchStatus::bad_input;
  }

  const fs::path scenario_file = fs::path(options.out_dir) / "scenario.yaml";
  try {
    fs::create_directories(options.out_dir);
    for (const char* s : kServices) {  // a reused folder must not lend us an old run's figures
      fs::remove(fs::path(options.out_dir) / (std::string(s) + ".json"));
    }
    fs::remove(fs::path(options.out_dir) / "dynamics.checkpoint");  // nor its state to resume from
    fs::remove(fs::path(options.out_dir) / "summary.json");
    for (const char* stale : {"recorder.json", kRecorderReadyFile, kRecorderMatchedFile, kRecordingFile}) {
      fs::remove(fs::path(options.out_dir) / stale);
    }
    std::ofstream out(scenario_file);
    out << text;
    if (!out.flush()) {
      throw std::runtime_error("cannot write " + scenario_file.string());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim run: %s\n", e.what());
    return LaunchStatus::failed;
  }

  if (options.deployment) {
    try {
      enter_netns(options.deployment->netns_of(options.deployment->launcher_host));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "qvsim run: %s\n", e.what());
      return LaunchStatus::failed;
    }
  }
  // Before any participant, so that the first client finds it (clients retry every 450 ms anyway).
  std::unique_ptr<process::ChildProcess> discovery_server;
  if (options.deployment && options.deployment->discovery.mode == bus::DiscoveryMode::server) {
    try {
      discovery_server = start_discovery_server(*options.deployment, options.out_dir);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "qvsim run: cannot start the discovery server: %s\n", e.what());
      return LaunchStatus::failed;
    }
  }
  // The launcher's participant: the backend most services use (the vendors interoperate).
  bus::BusConfig bus_config;
  bus_config.service = "launcher";
  bus_config.domain_id = options.domain_id;
  bus_config.qos_set = scenario.dynamics.lockstep ? bus::QosSet::lockstep : bus::QosSet::realtime;
  if (options.deployment) {
    bus_config.interfaces = {options.deployment->host(options.deployment->launcher_host).address};
    bus_config.discovery = options.deployment->bus_discovery();
  }
  bus_config.backend = monitor_backend(options);
  if (!options.secure_dir.empty()) {
    bus_config.security = bus::SecurityConfig{options.secure_dir, "monitor"};  // both launcher buses
  }
  bus::BusConfig state_bus_config = bus_config;
  state_bus_config.service = "launcher-state";
  // The truth on its own participant, with the run's QoS: in lockstep reliable, so that the monitor
  // pairs every estimate with its truth (with a best-effort reader, a 20 s mixed run on the loaded
  // 2-core machine left 82 of 201 estimates unpaired, and the accuracy figures with them).
  state_bus_config.qos_set = bus_config.qos_set;
  std::optional<bus::Bus> bus;
  std::optional<bus::Bus> state_bus;
  std::optional<RunMonitor> monitor;
  try {
    bus.emplace(bus_config);
    state_bus.emplace(state_bus_config);
    if (!options.inproc) {  // for `qvsim fault --run DIR` (run_control.hpp)
      RunControl control;
      control.pid = ::getpid();
      control.out_dir = options.out_dir;
      control.bus = bus_config;
      control.netns =
          options.deployment ? options.deployment->netns_of(options.deployment->launcher_host) : std::string();
      control.tick_s = scenario.dynamics.tick_s;
      control.lockstep = scenario.dynamics.lockstep;
      control.fault_readers = run_fault_readers(options.record);
      write_run_control(control);
    }
    monitor.emplace(scenario, *state_bus, *bus, !options.monitor_estimates_after.has_value());
    services::mark_once(marks, "monitor");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim run: cannot make the launcher's bus: %s\n", e.what());
    return LaunchStatus::failed;
  }
  process::print_line(fmt::format("[qvsim run] {} s of {} on {} (domain {}), output in {}", scenario.duration_s,
                         options.scenario_path.empty() ? kEmbeddedDemoName : options.scenario_path,
                         options.inproc        ? std::string("inproc")
                         : options.deployment ? "processes in namespaces of " + options.deployment->source
                                              : std::string("processes"),
                         options.domain_id, options.out_dir));

  const Clock::time_point start = Clock::now();
  std::vector<ServiceOutcome> outcomes;
  ServiceReports reports;
  core::Json faults = core::Json::object();
  core::Json resources = core::Json::object();
  bool stopped = false;
  try {
    stopped = options.inproc ? run_threads(options, scenario, text, *monitor, signals, outcomes, reports)
                             : run_processes(options, scenario_file, scenario, *monitor, *bus, signals, outcomes,
                                             reports, faults, resources, marks);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim run: %s\n", e.what());
    std::error_code ignored;
    fs::remove(fs::path(options.out_dir) / kControlFile, ignored);
    return LaunchStatus::failed;
  }
  std::error_code ignored;
  fs::remove(fs::path(options.out_dir) / kControlFile, ignored);  // the run's bus is going away
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (discovery_server) {  // the services have exited: nothing needs it any more
    discovery_server->signal(SIGTERM);
    discovery_server->wait_for(std::chrono::seconds(5));
  }
  std::optional<RunSummary> summary;
  try {
    summary = write_summary(options, scenario, *monitor, outcomes, wall_s, stopped, std::move(reports), faults,
                            resources, marks);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim run: %s\n", e.what());
    return LaunchStatus::failed;
  }
  print_progress(*monitor, scenario.duration_s, start);
  process::print_line(fmt::format("[qvsim run] {} in {:.2f} s wall; summary in {}/summary.json", verdict(*summary),
                                  wall_s, options.out_dir));
  return summary->complete ? LaunchStatus::complete : LaunchStatus::not_complete;
}

}  // namespace qvsim::launch
