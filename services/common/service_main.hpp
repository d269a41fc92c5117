#pragma once
// What every service binary shares (docs/services.md, "Command line of every service binary"):
// the command line, the logger, SIGTERM/SIGINT → stop, and the JSON summary on exit. A service's
// main.cpp is then only
//
//   int main(int argc, char** argv) {
//     return qvsim::services::run_service_main(argc, argv, "estimator", [](const ServiceContext& ctx) {
//       EstimatorService service(ctx.scenario, ctx.bus, ctx.log);
//       const EstimatorSummary summary = service.run(ctx.stop);
//       return ServiceResult{summary.ok, to_json(summary)};
//     });
//   }
//
// run_service_main: blocks SIGINT/SIGTERM in every thread (before any is created) and watches them
// on its own thread, which requests ctx.stop; parses the options (libs/cli: `qvsim-<service>
// --help` is generated, a usage error names the flag and the reason); makes the logger; loads the
// scenario; makes the bus (lockstep QoS set when scenario.dynamics.lockstep); for a service that
// publishes (published_topics), subscribes to qvsim/fault (fault_listener.hpp); calls the body;
// writes OUT/<service>.json: the envelope (SummaryEnvelope: "service", "ok", "stopped_by_signal",
// "error" if the body threw, "fault_shim") and then the body's summary members, so a summary need
// not carry those itself.
// Exit codes: 0 the body returned ok (also after a signal), 1 the body failed or threw, or the
// bus could not be made, 2 bad command line or scenario (nothing ran).
#include <cstdint>
#include <functional>
#include <memory>
#include <stop_token>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/spdlog.h>

#include "bus/bus.hpp"
#include "cli/cli_args.hpp"
#include "core/sim_scenario.hpp"
#include "common/fault_listener.hpp"
#include "core/json_fields.hpp"

namespace qvsim::services {

/// A command line that cannot be used; what() says "FLAG: reason".
using UsageError = cli::UsageError;

struct ServiceOptions final {
  std::string scenario_path;                                  ///< --scenario FILE.yaml (required)
  bus::BackendKind backend = bus::BackendKind::fastdds;       ///< --dds fastdds|cyclone
  std::uint32_t domain_id = 0;                                ///< --domain N (0..bus::kMaxDomainId)
  std::string out_dir = ".";                                  ///< --out DIR
  spdlog::level::level_enum log_level = spdlog::level::info;  ///< --log-level trace|debug|info|warn|error
  std::vector<std::string> interfaces = {"127.0.0.1"};        ///< --interfaces ADDR,... (checked by the bus)
  /// --peers ADDR,... (static unicast peers) or --discovery-server ADDR:PORT (Fast DDS only);
  /// neither: multicast. Checked by the bus.
  bus::Discovery discovery;
  /// --secure DIR: DDS Security with the keystore DIR (`qvsim keystore init DIR`) as identity
  /// --identity NAME (default: the service's name). Empty: an open participant.
  std::string secure_dir;
  std::string identity;  ///< --identity NAME (only with --secure)
  bool resume = false;  ///< --resume (no value): a restarted service continues from its saved state (dynamics)
  /// --rejoin-tick K: a service restarted in lockstep joins the run at tick K, where the loop stands
  /// (the launcher's fault hold, core::lockstep_fault_tick): it takes no input of an earlier tick,
  /// whatever durable history its inputs' writers still hold, so the rejoin does not depend on
  /// the vendor's history depth.
  std::optional<std::uint64_t> rejoin_tick;
  /// --duration-s SECONDS and --extra-readers state=N,estimate=N,measurement=N,command=N: what
  /// `qvsim run` changes in the scenario for this run (its --duration; its monitor and
  /// recorder), applied while the scenario file is parsed, the same in every process.
  core::ScenarioOverrides overrides;
  bool help = false;      ///< --help / -h: print help_text, run nothing
  std::string help_text;  ///< the generated help of qvsim-<service>
};

/// A service binary's own flags beside the shared ones (the recorder's): `declare` adds them to
/// the command line, `check` runs once it is parsed (and the shared flags are sound) and throws
/// UsageError for a value it cannot use.
struct ExtraFlags final {
  std::function<void(cli::Command)> declare;
  std::function<void()> check;
};

/// Parses argv[1..argc) ("--key value" or "--key=value") as qvsim-<service>'s command line.
/// Throws UsageError.
ServiceOptions parse_service_options(int argc, const char* const* argv, std::string_view service = "service",
                                     const ExtraFlags& extra = {});

/// A logger named `service` writing to stderr, not registered with spdlog (so tests may make
/// several of the same name). Pattern: "[time] [service] [level] text".
std::shared_ptr<spdlog::logger> make_service_logger(std::string_view service,
                                                    spdlog::level::level_enum level = spdlog::level::info);

/// The bus every service of a run uses: the options' backend/domain/interfaces, this service's
/// name in headers, the lockstep QoS set iff the scenario runs in lockstep.
bus::BusConfig service_bus_config(const ServiceOptions& options, std::string_view service,
                                  const core::SimScenario& scenario);

struct ServiceContext final {
  const ServiceOptions& options;
  const core::SimScenario& scenario;
  const bus::Bus& bus;
  std::shared_ptr<spdlog::logger> log;
  std::stop_token stop;  ///< requested on SIGINT/SIGTERM
};

struct ServiceResult final {
  bool ok = true;      ///< false: exit code 1
  core::Json summary = core::Json::object();  ///< counters etc.; written to OUT/<service>.json
};

/// The members every OUT/<service>.json has around the service's own summary (the launcher reads
/// them back, launch/service_reports.hpp; core/json_fields.hpp).
struct SummaryEnvelope final {
  std::string service;
  bool ok = false;
  bool stopped_by_signal = false;
  std::optional<std::string> error;            ///< the body threw (its summary is then absent)
  std::optional<FaultShimSummary> fault_shim;  ///< services that publish (fault_listener.hpp)
};

template <core::FieldsOf<SummaryEnvelope> S, class Visit>
void fields(S& s, Visit& v) {
  v("service", s.service);
  v("ok", s.ok);
  v("stopped_by_signal", s.stopped_by_signal);
  v("error", s.error);
  v("fault_shim", s.fault_shim);
}

/// OUT/<service>.json's content: the envelope's members, then the body's.
core::Json summary_json(const SummaryEnvelope& envelope, const core::Json& body);

int run_service_main(int argc, const char* const* argv, std::string_view service,
                     const std::function<ServiceResult(const ServiceContext&)>& body, const ExtraFlags& extra = {});

}  // namespace qvsim::services
