// The distributed pipeline's benchmarks (issue 4; results in docs/performance.md, "Distributed
// pipeline"). Three parts, each run on every backend — inproc (the four services as threads of
// one process), fastdds, cyclone and mixed (four processes each) — and compared with the
// in-process run of the same session:
//
//  speed    `qvsim run scenarios/demo.yaml --dds X` (lockstep, real-time factor 0) as a child
//           process, no bench participant. End-to-end speed = summary.json sim_time_s /
//           wall_time_s (process start, discovery, the peer wait, the run, shut-down and the
//           launcher's 100 ms poll). Steady speed = (last tick − k_p)·h / the wall time between
//           the controller's log line "tick k_p: control mode detumble -> pointing" (k_p = 2200 in
//           the demo, 22 s in) and the dynamics' "run complete" (spdlog stamps, 1 ms resolution):
//           no start-up, discovery, tick-0 matching transient or shut-down in it. Fixed cost =
//           wall − duration / steady speed. The truth_sha256 of every run must be the same
//           (lockstep runs are bit-identical on every backend).
//  latency  the same demo with a loopback monitor participant (pipeline_latency.hpp): per
//           measurement tick the stamps of state → vector → estimate → command → next state.
//           Lockstep is the mode where the chain is event-driven; in real time the controller
//           acts on its own 0.1 s clock, so the estimate → command leg would measure the phase
//           of that clock, not the pipeline. inproc runs in this process (its hub is per
//           process); the others through `qvsim run` of a demo whose lockstep writers wait for the
//           monitor's readers before their first sample (write_latency_scenario). The coverage is
//           reported; a run whose monitor heard under half of the chains fails the bench (the
//           monitor's state reader is best effort). No run is repeated.
//  relay    the vendors' own 3-hop chain beside qvsim: chain_relay.hpp.
//  jitter   a demo variant with dynamics.tick_s = 1 ms, real-time factor 1, lockstep off, 8 s,
//           through `qvsim run`: the dynamics' own tick-lateness figures (dynamics.json
//           tick_jitter_p50_s / _p99_s / _max_s: nearest-rank quantiles of the lateness of
//           every tick start against its absolute deadline), as fractions of the 1 ms period.
//           Baseline "bare": the bench's own thread running the same absolute-deadline 1 ms sleep
//           loop with no work, no bus and no qvsim, just before each rep: what the machine allows.
//           A monitor participant (not for inproc) also derives the lateness from the state stamps
//           and reports the stalls (runs of ticks over one period late) behind the p99.
//           --timer-slack-ns N / --fifo P run the launcher (and so every service) with that
//           timer slack or under SCHED_FIFO priority P: experiments, not the default.
//           --jitter-variants runs the qvsim jitter runs once per variant of the dynamics' own
//           pacing (services/common/tick_pacer.hpp) set through the scenario: "default" (the
//           scenario's keys as shipped), or "+"-joined "spin:US" (dynamics.spin_margin_s) and
//           "fifo:P" (dynamics.fifo_priority); the bare loop runs the same TickPacer settings in
//           the bench's thread, and once more as the plain sleep_until loop the dynamics had before.
//           The jitter scenario publishes the state every tick (state_publish_every_ticks 1), the
//           load the figures before that key existed were taken with.
//
// Runs are interleaved (rep 1 of every backend, then rep 2, ...) with the backend order rotated,
// so a busy phase of the shared machine hits all backends alike. Every run is bounded in wall
// time (qvsim run --timeout and a SIGTERM/SIGKILL bound here) and uses its own DDS domain id from
// --domain-base (default 200; the tests use < 200). Every participant binds to loopback (the
// BusConfig and service defaults; nothing here changes them).
//
//   pipeline_bench [--reps N] [--parts speed,latency,jitter,relay,startup] [--bindir DIR] [--work DIR]
//                  [--domain-base N] [--domain-count N] [--backends inproc,fastdds,cyclone,mixed]
//                  [--quick] [--timer-slack-ns N] [--fifo P] [--jitter-variants V,V,...]
//                  [--baseline-bindir DIR]
//  startup  where the time to the first tick goes, and the shut-down (pipeline_startup.hpp);
//           --baseline-bindir DIR runs another build's binaries beside these (A/B in one run).
// Exit status 1 if any run failed or a digest differed; missed targets only print MISS.
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/service_main.hpp"
#include "common/tick_pacer.hpp"
#include "controller/controller_service.hpp"
#include "core/json_file.hpp"
#include "core/sim_scenario.hpp"
#include "dynamics/dynamics_service.hpp"
#include "estimator/estimator_service.hpp"
#include "messages/topology.hpp"
#include "chain_relay.hpp"
#include "pipeline_child.hpp"
#include "pipeline_latency.hpp"
#include "pipeline_startup.hpp"
#include "sensors/sensors_service.hpp"

namespace {

namespace fs = std::filesystem;
using namespace qvsim;
using bench::Percentiles;
using Clock = std::chrono::steady_clock;

/// The bench's monitor participant is a Cyclone one on every DDS backend. qvsim run waits for its
/// own monitor, not for the bench's, and a Fast DDS service's writer often matches a participant
/// that appeared before it only 1–2 s into the run. A Fast DDS monitor heard nothing at all of
/// one topic in 6 of 14 trial runs of 60 s of sim time (1–2 s of wall); a Cyclone one never lost
/// a whole topic (it misses the first 1–2 s at most). The figures are the writers' stamps, so the
/// monitor's vendor does not enter them.
struct Backend final {
  const char* label;
  const char* dds;  // qvsim run --dds
  bus::BackendKind monitor;
};

constexpr std::array<Backend, 4> kBackends = {{
    {"inproc", "inproc", bus::BackendKind::inproc},
    {"fastdds", "fastdds", bus::BackendKind::cyclone},
    {"cyclone", "cyclone", bus::BackendKind::cyclone},
    {"mixed", "dynamics=fastdds,sensors=cyclone,estimator=fastdds,controller=cyclone", bus::BackendKind::cyclone},
}};

constexpr double kJitterS = 8.0;                 // sim = wall seconds of a jitter run
constexpr double kJitterTickS = 0.001;           // the 1 kHz tick
constexpr double kTargetSpeedRatio = 1.0 / 3.0;  // distributed lockstep within 3× of in-process
constexpr double kTargetJitterP99 = 0.10;        // p99 lateness < 10 % of the tick (issue 4)
constexpr double kTargetPacingRatio = 1.2;       // lateness p50 and p99 <= 1.2x the bare loop's (issue 17)

/// One setting of the dynamics' real-time pacing (--jitter-variants).
struct JitterVariant final {
  std::string name;
  std::optional<double> spin_margin_s;  // nothing: the scenario's own
  std::optional<int> fifo_priority;
};

JitterVariant parse_variant(const std::string& text) {
  JitterVariant v{text, std::nullopt, std::nullopt};
  if (text == "default") {
    return v;
  }
  std::size_t from = 0;
  while (from <= text.size()) {
    const std::size_t end = std::min(text.find('+', from), text.size());
    const std::string part = text.substr(from, end - from);
    if (part.rfind("spin:", 0) == 0) {
      v.spin_margin_s = 1e-6 * std::stod(part.substr(5));
    } else if (part.rfind("fifo:", 0) == 0) {
      v.fifo_priority = std::stoi(part.substr(5));
    } else {
      throw std::invalid_argument("--jitter-variants: '" + part + "' is not default, spin:US or fifo:P");
    }
    from = end + 1;
  }
  return v;
}

struct Options final {
  int reps = 3;
  bool speed = true, latency = true, jitter = true, relay = true, startup = true;
  fs::path bindir;
  fs::path baseline_bindir;  // --baseline-bindir (startup part)
  fs::path work;
  std::uint32_t domain_base = 200;
  std::uint32_t domain_count = 30;
  std::vector<std::string> backends;  // empty: all
  double full_s = 0.0;  // 0: the scenario's duration
  bench::ChildScheduling jitter_scheduling;
  std::vector<JitterVariant> jitter_variants{JitterVariant{"default", std::nullopt, std::nullopt}};
};

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::size_t from = 0;
  while (from <= text.size()) {
    const std::size_t end = std::min(text.find(',', from), text.size());
    if (end > from) {
      out.push_back(text.substr(from, end - from));
    }
    from = end + 1;
  }
  return out;
}

fs::path self_dir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : self.parent_path();
}

Options parse(int argc, char** argv) {
  Options o;
  o.bindir = QVSIM_BIN_DIR;
  o.work = fs::temp_directory_path() / ("qvsim_pipeline_bench_" + std::to_string(::getpid()));
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        throw std::invalid_argument(a + " needs a value");
      }
      return argv[++i];
    };
    if (a == "--reps") {
      o.reps = std::max(1, std::stoi(value()));
    } else if (a == "--parts") {
      const std::string p = value();
      o.speed = p.find("speed") != std::string::npos;
      o.latency = p.find("latency") != std::string::npos;
      o.jitter = p.find("jitter") != std::string::npos;
      o.relay = p.find("relay") != std::string::npos;
      o.startup = p.find("startup") != std::string::npos;
    } else if (a == "--bindir") {
      o.bindir = value();
    } else if (a == "--baseline-bindir") {
      o.baseline_bindir = value();
    } else if (a == "--work") {
      o.work = value();
    } else if (a == "--domain-base") {
      o.domain_base = static_cast<std::uint32_t>(std::stoul(value()));
    } else if (a == "--domain-count") {
      o.domain_count = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::stoul(value())));
    } else if (a == "--backends") {
      o.backends = split_commas(value());
    } else if (a == "--jitter-variants") {
      o.jitter_variants.clear();
      for (const std::string& v : split_commas(value())) {
        o.jitter_variants.push_back(parse_variant(v));
      }
    } else if (a == "--timer-slack-ns") {
      o.jitter_scheduling.timer_slack_ns = std::stoul(value());
    } else if (a == "--fifo") {
      o.jitter_scheduling.fifo_priority = std::stoi(value());
    } else if (a == "--quick") {  // smoke run: 1 rep, 60 s demo
      o.reps = 1;
      o.full_s = 60.0;
    } else {
      throw std::invalid_argument("unknown flag " + a +
                                  " (--reps N, --parts speed,latency,jitter,relay,startup, --baseline-bindir DIR, "
                                  "--bindir DIR, --work DIR, "
                                  "--domain-base N, --domain-count N, --backends LIST, --quick, "
                                  "--timer-slack-ns N, --fifo P, --jitter-variants LIST)");
    }
  }
  if (o.domain_base + o.domain_count - 1 > bus::kMaxDomainId) {
    throw std::invalid_argument("--domain-base/--domain-count: the runs use N..N+count-1, at most " +
                                std::to_string(bus::kMaxDomainId));
  }
  if (!fs::exists(o.bindir / "qvsim")) {
    o.bindir = self_dir();
  }
  return o;
}

/// Domain ids base..base+count-1 in turn (default 200..229, clear of the tests' ids): runs never
/// overlap.
class Domains final {
 public:
  Domains(std::uint32_t base, std::uint32_t count) : base_(base), count_(count) {}
  std::uint32_t next() { return base_ + (n_++ % count_); }

 private:
  std::uint32_t base_;
  std::uint32_t count_;
  std::uint32_t n_ = 0;
};

/// A run's summary file, or none when it is missing or not JSON (a killed run).
std::optional<core::Json> load_json(const fs::path& p) {
  try {
    return core::read_json_file_if_present(p);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

double median(std::vector<double> v) { return bench::quantile(std::move(v), 0.5); }
double min_of(const std::vector<double>& v) { return v.empty() ? NAN : *std::min_element(v.begin(), v.end()); }
double max_of(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }

/// Seconds since midnight of a spdlog stamp "[HH:MM:SS.mmm]" just before `marker` in a line of
/// the log (the services' pattern, service_main.cpp), or nothing.
std::optional<double> stamp_before(const std::string& line, const std::string& marker) {
  const std::size_t pos = line.find(marker);
  if (pos == std::string::npos || pos < 14 || line[pos - 14] != '[' || line[pos - 1] != ']') {
    return std::nullopt;
  }
  const std::string t = line.substr(pos - 13, 12);  // HH:MM:SS.mmm
  return 3600.0 * std::stod(t.substr(0, 2)) + 60.0 * std::stod(t.substr(3, 2)) + std::stod(t.substr(6));
}

/// A stretch of the run timed from the services' log lines.
struct LoggedSpan final {
  std::uint64_t from_tick = 0;
  double wall_s = 0.0;
};

/// From the controller's "tick k: control mode detumble -> pointing" to the dynamics' "run
/// complete" (the end is the last tick).
std::optional<LoggedSpan> steady_span_from_log(const fs::path& log) {
  static const std::string kSwitch = " [controller] [info] tick ";
  std::ifstream in(log);
  std::optional<double> begin, end;
  LoggedSpan span;
  for (std::string line; std::getline(in, line);) {
    if (!begin && line.find("control mode detumble -> pointing") != std::string::npos) {
      begin = stamp_before(line, kSwitch);
      span.from_tick = std::stoull(line.substr(line.find(kSwitch) + kSwitch.size()));
    }
    end = end ? end : stamp_before(line, " [dynamics] [info] run complete");
  }
  if (!begin || !end) {
    return std::nullopt;
  }
  span.wall_s = *end >= *begin ? *end - *begin : *end + 86400.0 - *begin;  // past midnight
  return span;
}

/// One `qvsim run`.
struct LaunchResult final {
  bool ok = false;
  std::string why;
  double sim_s = 0.0, wall_s = 0.0;  // summary.json
  std::optional<LoggedSpan> steady;  // from the services' log (log level info only)
  bool ended_by_launcher = false;    // a service was stopped by signal (the launcher's end grace)
  std::string sha;
  fs::path dir;
};

/// `record`: with the run's recorder (qvsim run's default); the speed and latency figures are
/// taken without it, as before the recorder existed, and the jitter part measures both.
LaunchResult launch(const Options& o, const std::string& label, const Backend& b, const fs::path& scenario,
                    double duration_s, std::uint32_t domain, const char* log_level = "warn",
                    const bench::ChildScheduling& scheduling = {}, bool record = false) {
  LaunchResult r;
  r.dir = o.work / label;
  fs::create_directories(r.dir);
  const int timeout_s = 60 + static_cast<int>(duration_s);  // lockstep runs are much faster than real time
  std::vector<std::string> args{"run",      scenario.string(), "--dds",     b.dds,
                                "--domain", std::to_string(domain), "--duration", std::to_string(duration_s),
                                "--out",    r.dir.string(),   "--log-level", log_level,
                                "--timeout", std::to_string(timeout_s)};
  if (!record) {
    args.emplace_back("--no-record");
  }
  const bench::ChildResult c = bench::run_child((o.bindir / "qvsim").string(), args, (r.dir / "log.txt").string(),
                                                std::chrono::seconds(timeout_s + 30), scheduling);
  const auto summary = load_json(r.dir / "summary.json");
  if (c.timed_out || c.exit_code != 0 || !summary || !summary->value("complete", false)) {
    r.why = "exit " + std::to_string(c.exit_code) + (c.timed_out ? " (timed out)" : "") + ", see " +
            (r.dir / "log.txt").string();
    return r;
  }
  r.ok = true;
  r.sim_s = summary->at("sim_time_s").get<double>();
  r.wall_s = summary->at("wall_time_s").get<double>();
  r.sha = summary->at("truth_sha256").get<std::string>();
  r.steady = steady_span_from_log(r.dir / "log.txt");
  for (const std::string_view service : messages::service_names()) {
    const auto j = load_json(r.dir / (std::string(service) + ".json"));
    r.ended_by_launcher = r.ended_by_launcher || !j || j->value("stopped_by_signal", false);
  }
  return r;
}

std::string demo_path() { return std::string(QVSIM_SOURCE_DIR) + "/scenarios/demo.yaml"; }

core::SimScenario demo_scenario(double duration_s) {
  core::SimScenario s = core::load_sim_scenario(demo_path());
  if (duration_s > 0) {
    s.duration_s = duration_s;
  }
  return s;
}

bool g_failed = false;

void fail(const std::string& what) {
  std::printf("  FAILED: %s\n", what.c_str());
  std::fflush(stdout);
  g_failed = true;
}

std::vector<std::string> g_backends;  // --backends (empty: all)

bool selected(const Backend& b) {
  return g_backends.empty() || std::find(g_backends.begin(), g_backends.end(), b.label) != g_backends.end();
}

/// The rep's backend order: rotated by one each rep (the --backends selection only).
std::vector<const Backend*> order(int rep) {
  std::vector<const Backend*> out;
  for (std::size_t i = 0; i < kBackends.size(); ++i) {
    const Backend& b = kBackends[(i + static_cast<std::size_t>(rep)) % kBackends.size()];
    if (selected(b)) {
      out.push_back(&b);
    }
  }
  return out;
}

// --- speed ---------------------------------------------------------------------------------

/// CPU milliseconds per simulated second of each process of a run (summary.json
/// services.<name>.cpu_s_per_sim_s: wait4's user + system time), added to `into` by name.
void add_cpu_per_sim_s(const fs::path& run_dir, std::map<std::string, std::vector<double>>& into) {
  const auto summary = load_json(run_dir / "summary.json");
  if (!summary || !summary->contains("services")) {
    return;
  }
  if (summary->contains("launcher_cpu_s") && summary->at("sim_time_s").get<double>() > 0) {
    into["launcher"].push_back(1e3 * summary->at("launcher_cpu_s").get<double>() / summary->at("sim_time_s").get<double>());
  }
  for (const auto& [name, service] : summary->at("services").items()) {
    if (service.contains("cpu_s_per_sim_s")) {
      into[name].push_back(1e3 * service.at("cpu_s_per_sim_s").get<double>());
    }
  }
}

/// Returns the median steady speed per backend label (the relay part's ratios).
std::map<std::string, double> speed_part(const Options& o, Domains& domains) {
  const double full_s = o.full_s > 0 ? o.full_s : demo_scenario(0).duration_s;
  const double tick_s = demo_scenario(0).dynamics.tick_s;
  std::printf("\n== Lockstep free-run speed: qvsim run scenarios/demo.yaml, %g s of sim time, sim s per wall s ==\n",
              full_s);
  struct Series final {
    std::vector<double> end_to_end, steady, fixed_s;
    std::map<int, double> end_to_end_by_rep, steady_by_rep;
    int ended_by_launcher = 0;
  };
  std::map<std::string, Series> series;
  std::map<std::string, std::map<std::string, std::vector<double>>> cpu;  // backend -> process -> ms per sim s
  std::vector<std::pair<std::string, std::string>> shas;  // label, digest
  for (int rep = 0; rep < o.reps; ++rep) {
    for (const Backend* b : order(rep)) {
      const std::string tag = std::string(b->label) + "_speed_" + std::to_string(rep);
      const LaunchResult r = launch(o, tag, *b, demo_path(), full_s, domains.next(), "info");
      if (!r.ok || !r.steady) {
        fail(std::string(b->label) + " rep " + std::to_string(rep + 1) + ": " +
             (r.ok ? "no mode-switch / run-complete lines in " + (r.dir / "log.txt").string() : r.why));
        continue;
      }
      Series& s = series[b->label];
      const double e2e = r.sim_s / r.wall_s;
      const double steady = (r.sim_s - static_cast<double>(r.steady->from_tick) * tick_s) / r.steady->wall_s;
      s.end_to_end.push_back(e2e);
      s.steady.push_back(steady);
      s.end_to_end_by_rep[rep] = e2e;
      s.steady_by_rep[rep] = steady;
      s.fixed_s.push_back(r.wall_s - r.sim_s / steady);
      s.ended_by_launcher += r.ended_by_launcher ? 1 : 0;
      shas.emplace_back(b->label, r.sha);
      add_cpu_per_sim_s(r.dir, cpu[b->label]);
      std::printf(
          "  rep %d %-8s wall %7.3f s: end-to-end %7.1f, steady %7.1f (ticks %llu.. in %.3f s), fixed %6.3f s%s\n",
          rep + 1, b->label, r.wall_s, e2e, steady, static_cast<unsigned long long>(r.steady->from_tick),
          r.steady->wall_s, s.fixed_s.back(),
          r.ended_by_launcher ? "  [a service was ended by the launcher's 15 s end grace]" : "");
      std::fflush(stdout);
    }
  }
  bool same = true;
  for (const auto& [label, sha] : shas) {
    if (sha != shas.front().second) {
      same = false;
      fail(label + " truth_sha256 " + sha + " differs from " + shas.front().first + " " + shas.front().second);
    }
  }
  if (!shas.empty() && same) {
    std::printf("  truth_sha256 of all %zu runs: %s\n", shas.size(), shas.front().second.c_str());
  }
  const Series& base = series["inproc"];
  const auto rep_ratios = [](const std::map<int, double>& of, const std::map<int, double>& to) {
    std::vector<double> out;
    for (const auto& [rep, v] : of) {
      if (to.contains(rep)) {
        out.push_back(v / to.at(rep));
      }
    }
    return out;
  };
  std::printf("\n  %-8s %-28s %-24s %-28s %-24s %-24s %s\n", "backend", "end-to-end median [range]",
              "vs inproc (per rep)", "steady median [range]", "vs inproc (per rep)", "fixed cost s", "end grace");
  for (const Backend& b : kBackends) {
    const Series& s = series[b.label];
    if (s.steady.empty() || base.steady.empty()) {
      continue;
    }
    const std::vector<double> e2e_ratio = rep_ratios(s.end_to_end_by_rep, base.end_to_end_by_rep);
    const std::vector<double> steady_ratio = rep_ratios(s.steady_by_rep, base.steady_by_rep);
    std::printf(
        "  %-8s %7.1f [%7.1f..%7.1f]    %.3f [%.3f..%.3f]     %7.1f [%7.1f..%7.1f]    %.3f [%.3f..%.3f]     "
        "%.3f [%.3f..%.3f]    %d/%zu\n",
        b.label, median(s.end_to_end), min_of(s.end_to_end), max_of(s.end_to_end),
        median(s.end_to_end) / median(base.end_to_end), min_of(e2e_ratio), max_of(e2e_ratio), median(s.steady),
        min_of(s.steady), max_of(s.steady), median(s.steady) / median(base.steady), min_of(steady_ratio),
        max_of(steady_ratio), median(s.fixed_s), min_of(s.fixed_s), max_of(s.fixed_s), s.ended_by_launcher,
        s.steady.size());
  }
  std::map<std::string, double> steady_medians;
  for (const auto& [label, s] : series) {
    if (!s.steady.empty()) {
      steady_medians[label] = median(s.steady);
    }
  }
  std::printf("  target: distributed lockstep within 3x of in-process (ratio >= %.3f):", kTargetSpeedRatio);
  for (const Backend& b : kBackends) {
    const Series& s = series[b.label];
    if (std::string(b.label) != "inproc" && !s.steady.empty() && !base.steady.empty()) {
      std::printf(" %s end-to-end %s, steady %s;", b.label,
                  median(s.end_to_end) / median(base.end_to_end) >= kTargetSpeedRatio ? "PASS" : "MISS",
                  median(s.steady) / median(base.steady) >= kTargetSpeedRatio ? "PASS" : "MISS");
    }
  }
  std::printf("\n  CPU ms per simulated second, per process (median over the reps; in process the launcher "
              "is every service):\n");
  for (const auto& [backend, processes] : cpu) {
    std::printf("  %-8s", backend.c_str());
    for (const auto& [name, values] : processes) {
      std::printf("  %s %.2f", name.c_str(), median(values));
    }
    std::printf("\n");
  }
  return steady_medians;
}

// --- latency -------------------------------------------------------------------------------

struct LatencyRun final {
  bool ok = false;
  std::string why;
  bench::LatencyReport report;
  double end_to_end_speed = 0.0;  // sim s / wall s with the monitor attached
};

/// The four services as threads on the in-process bus of `domain`, as `qvsim run --dds inproc`
/// runs them, with the monitor as the one extra state reader the dynamics waits for.
LatencyRun latency_inproc(const core::SimScenario& base, std::uint32_t domain) {
  core::SimScenario s = base;
  s.dynamics.monitor_state_readers = 1;
  services::ServiceOptions so;
  so.backend = bus::BackendKind::inproc;
  so.domain_id = domain;
  bus::BusConfig monitor_config;
  monitor_config.backend = bus::BackendKind::inproc;
  monitor_config.domain_id = domain;
  LatencyRun out;
  const bench::LatencyMonitor monitor(monitor_config);
  const auto log = [](const char* name) { return services::make_service_logger(name, spdlog::level::warn); };
  const bus::Bus eb(services::service_bus_config(so, "estimator", s));
  const bus::Bus cb(services::service_bus_config(so, "controller", s));
  const bus::Bus sb(services::service_bus_config(so, "sensors", s));
  const bus::Bus db(services::service_bus_config(so, "dynamics", s));
  services::EstimatorService estimator(s, eb, log("estimator"));
  services::ControllerService controller(s, cb, log("controller"));
  services::SensorsService sensors(s, sb, log("sensors"));
  services::DynamicsService dynamics(s, db, log("dynamics"));

  std::array<std::atomic<int>, 4> done{};  // 0 running, 1 ok, 2 failed
  const auto run = [&done](auto& service, std::size_t i) {
    return std::jthread([&service, &done, i](std::stop_token stop) {
      bool ok = false;
      try {
        ok = service.run(stop).ok;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "pipeline_bench: in-process service %zu threw: %s\n", i, e.what());
      }
      done[i] = ok ? 1 : 2;
    });
  };
  const Clock::time_point start = Clock::now();
  std::vector<std::jthread> threads;
  threads.push_back(run(estimator, 0));
  threads.push_back(run(controller, 1));
  threads.push_back(run(sensors, 2));
  threads.push_back(run(dynamics, 3));
  const auto bound = std::chrono::seconds(60 + static_cast<int>(s.duration_s));
  while (std::any_of(done.begin(), done.end(), [](const std::atomic<int>& d) { return d == 0; })) {
    if (Clock::now() - start > bound) {
      out.why = "timed out";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (auto& t : threads) {
    t.request_stop();
  }
  threads.clear();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  out.ok = out.why.empty() && std::all_of(done.begin(), done.end(), [](const std::atomic<int>& d) { return d == 1; });
  if (!out.ok && out.why.empty()) {
    out.why = "a service failed";
  }
  out.report = monitor.report(s);
  out.end_to_end_speed = s.duration_s / wall;
  return out;
}

/// scenarios/demo.yaml whose lockstep writers also wait, before their first sample, for the
/// bench's LatencyMonitor: one reader each of state, vector measurement, estimate and command
/// (dynamics.monitor_*_readers add to qvsim run's own). Without it a monitor that matched late
/// missed the first chains, and the bench used to repeat such runs.
fs::path write_latency_scenario(const Options& o) {
  YAML::Node root = YAML::LoadFile(demo_path());
  for (const char* key : {"monitor_state_readers", "monitor_measurement_readers", "monitor_estimate_readers",
                          "monitor_command_readers"}) {
    root["dynamics"][key] = 1;
  }
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << root;
  fs::create_directories(o.work);
  const fs::path p = o.work / "latency_demo.yaml";
  std::ofstream(p) << "# scenarios/demo.yaml, waiting for pipeline_bench's latency monitor\n" << e.c_str() << "\n";
  return p;
}

LatencyRun latency_processes(const Options& o, const Backend& b, const core::SimScenario& s, const fs::path& scenario,
                             const std::string& tag, std::uint32_t domain) {
  bus::BusConfig monitor_config;
  monitor_config.backend = b.monitor;
  monitor_config.domain_id = domain;
  LatencyRun out;
  const bench::LatencyMonitor monitor(monitor_config);
  const LaunchResult r = launch(o, tag, b, scenario, s.duration_s, domain);
  out.ok = r.ok;
  out.why = r.why;
  out.report = monitor.report(s);
  out.end_to_end_speed = r.ok ? r.sim_s / r.wall_s : 0.0;
  return out;
}

void print_percentiles(const char* name, const Percentiles& p) {
  std::printf("    %-26s n=%4zu  p50 %8.3f  p90 %8.3f  p99 %8.3f  max %8.3f ms\n", name, p.count, 1e3 * p.p50,
              1e3 * p.p90, 1e3 * p.p99, 1e3 * p.max);
}

void latency_part(const Options& o, Domains& domains) {
  const core::SimScenario s = demo_scenario(o.full_s);
  const fs::path scenario = write_latency_scenario(o);  // once, for every process run
  std::printf("\n== Lockstep pipeline latency (writer wall-clock stamps), demo %g s, measurement ticks k > 0 ==\n",
              s.duration_s);
  std::map<std::string, std::vector<bench::LatencyReport>> reports;
  std::map<std::string, std::vector<double>> speed_with_monitor, steady_with_monitor;
  for (int rep = 0; rep < o.reps; ++rep) {
    for (const Backend* b : order(rep)) {
      const std::string tag = std::string(b->label) + "_latency_" + std::to_string(rep);
      const std::uint32_t domain = domains.next();
      const LatencyRun run = std::string(b->label) == "inproc" ? latency_inproc(s, domain)
                                                               : latency_processes(o, *b, s, scenario, tag, domain);
      if (!run.ok) {
        fail(std::string(b->label) + " latency rep " + std::to_string(rep + 1) + ": " + run.why);
        continue;
      }
      const bench::LatencyReport& r = run.report;
      const Percentiles e2e = Percentiles::of(r.state_to_command_s);
      const Percentiles rt = Percentiles::of(r.round_trip_s);
      std::printf(
          "  rep %d %-8s chains %zu/%zu; state->command p50 %.3f p99 %.3f max %.3f ms; round trip p50 %.3f "
          "p99 %.3f ms; with the monitor: %.1f sim s/wall s end-to-end, steady %.1f\n",
          rep + 1, b->label, r.chains_complete, r.chains_expected, 1e3 * e2e.p50, 1e3 * e2e.p99, 1e3 * e2e.max,
          1e3 * rt.p50, 1e3 * rt.p99, run.end_to_end_speed, r.steady_speed.value_or(NAN));
      std::fflush(stdout);
      std::printf("    heard: %zu states, %zu vector measurements, %zu estimates, %zu commands\n", r.heard_state,
                  r.heard_vector, r.heard_estimate, r.heard_command);
      if (2 * r.chains_complete < r.chains_expected) {
        fail(std::string(b->label) + " latency rep " + std::to_string(rep + 1) + ": the monitor heard " +
             std::to_string(r.chains_complete) + " of " + std::to_string(r.chains_expected) + " chains");
      }
      speed_with_monitor[b->label].push_back(run.end_to_end_speed);
      if (r.steady_speed) {
        steady_with_monitor[b->label].push_back(*r.steady_speed);
      }
      reports[b->label].push_back(r);
    }
  }
  std::printf("\n  pooled over the reps (ms):\n");
  for (const Backend& b : kBackends) {
    const auto& rs = reports[b.label];
    if (rs.empty()) {
      continue;
    }
    const auto pool = [&rs](std::vector<double> bench::LatencyReport::*field) {
      std::vector<double> all;
      for (const bench::LatencyReport& r : rs) {
        all.insert(all.end(), (r.*field).begin(), (r.*field).end());
      }
      return Percentiles::of(all);
    };
    std::size_t expected = 0, complete = 0;
    for (const bench::LatencyReport& r : rs) {
      expected += r.chains_expected;
      complete += r.chains_complete;
    }
    std::printf(
        "  %s (%zu runs, %zu/%zu chains heard; with the monitor: %.1f sim s/wall s end-to-end, steady %.1f "
        "from the state stamps, medians)\n",
        b.label, rs.size(), complete, expected, median(speed_with_monitor[b.label]),
        median(steady_with_monitor[b.label]));
    print_percentiles("state -> vector", pool(&bench::LatencyReport::state_to_vector_s));
    print_percentiles("vector -> estimate", pool(&bench::LatencyReport::vector_to_estimate_s));
    print_percentiles("estimate -> command", pool(&bench::LatencyReport::estimate_to_command_s));
    print_percentiles("state -> command (e2e)", pool(&bench::LatencyReport::state_to_command_s));
    print_percentiles("state(k) -> next state", pool(&bench::LatencyReport::round_trip_s));
    // What the measurement-tick barriers cost of the run: mean round trip × barriers per run.
    std::vector<double> share;
    for (const bench::LatencyReport& r : rs) {
      if (r.steady_speed && !r.round_trip_s.empty()) {
        double sum = 0.0;
        for (const double x : r.round_trip_s) {
          sum += x;
        }
        const double barriers_s =
            sum / static_cast<double>(r.round_trip_s.size()) * static_cast<double>(r.chains_expected);
        share.push_back(barriers_s / (s.duration_s / *r.steady_speed));
      }
    }
    std::printf(
        "    the %zu measurement-tick round trips of a run: %.0f %% of its time at the steady speed (median; "
        "%.0f..%.0f %%)\n",
        rs.front().chains_expected, 100.0 * median(share), 100.0 * min_of(share), 100.0 * max_of(share));
  }
}

// --- jitter --------------------------------------------------------------------------------

fs::path write_jitter_scenario(const Options& o, const JitterVariant& v) {
  YAML::Node root = YAML::LoadFile(demo_path());
  root["duration_s"] = kJitterS;
  root["dynamics"]["tick_s"] = kJitterTickS;
  root["dynamics"]["lockstep"] = false;
  root["dynamics"]["real_time_factor"] = 1.0;
  root["dynamics"]["state_publish_every_ticks"] = 1;  // the load the "before" figures had
  if (v.spin_margin_s) {
    root["dynamics"]["spin_margin_s"] = *v.spin_margin_s;
  }
  if (v.fifo_priority) {
    root["dynamics"]["fifo_priority"] = *v.fifo_priority;
  }
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << root;
  fs::create_directories(o.work);
  const fs::path p = o.work / ("jitter_1khz_" + v.name + ".yaml");
  std::ofstream(p) << "# scenarios/demo.yaml with a 1 ms real-time tick (pipeline_bench, variant " << v.name << ")\n"
                   << e.c_str() << "\n";
  return p;
}

/// The machine's own baseline: this thread waiting for absolute 1 ms deadlines for kJitterS with
/// no work and no bus, the lateness of every tick as a fraction of the period. With a variant: the
/// dynamics' TickPacer with the variant's settings (the shipped scenario's for the keys it leaves
/// alone); without: std::this_thread::sleep_until, the dynamics' loop before the pacer.
std::vector<double> bare_tick_lateness(const std::optional<services::PacingOptions>& pacing) {
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kJitterTickS));
  const auto ticks = static_cast<std::size_t>(std::llround(kJitterS / kJitterTickS));
  std::vector<double> late;
  late.reserve(ticks);
  const auto log = services::make_service_logger("bare", spdlog::level::warn);
  std::optional<services::TickPacer> pacer;
  if (pacing) {
    pacer.emplace(*pacing, *log);
  }
  const Clock::time_point t0 = Clock::now();
  for (std::size_t k = 0; k < ticks; ++k) {
    const Clock::time_point due = t0 + static_cast<Clock::rep>(k) * period;
    if (pacer) {
      late.push_back(pacer->wait_until(due) / kJitterTickS);
    } else {
      std::this_thread::sleep_until(due);
      late.push_back(std::max(0.0, std::chrono::duration<double>(Clock::now() - due).count()) / kJitterTickS);
    }
  }
  return late;
}

services::PacingOptions bare_pacing(const JitterVariant& v) {
  const core::DynamicsConfig shipped = demo_scenario(0).dynamics;
  return services::PacingOptions{.spin_margin_s = v.spin_margin_s.value_or(shipped.spin_margin_s),
                                 .timer_slack_ns = 1,
                                 .fifo_priority = v.fifo_priority.value_or(shipped.fifo_priority)};
}

void jitter_part(const Options& o, Domains& domains) {
  std::printf("\n== 1 kHz real-time tick jitter: demo with tick 1 ms, RTF 1, %g s; launcher timer slack %s, %s ==\n",
              kJitterS,
              o.jitter_scheduling.timer_slack_ns > 0
                  ? (std::to_string(o.jitter_scheduling.timer_slack_ns) + " ns").c_str()
                  : "inherited",
              o.jitter_scheduling.fifo_priority > 0
                  ? ("SCHED_FIFO " + std::to_string(o.jitter_scheduling.fifo_priority)).c_str()
                  : "SCHED_OTHER");
  std::map<std::string, std::vector<double>> p50, p99, mx;
  std::vector<std::string> labels;
  std::map<std::string, std::string> variant_of;  // a qvsim run's label -> its pacing variant
  const auto add = [&](const std::string& label, double a, double b, double c) {
    if (!p50.contains(label)) {
      labels.push_back(label);
    }
    p50[label].push_back(a);
    p99[label].push_back(b);
    mx[label].push_back(c);
  };
  const auto bare = [&](int rep, const std::string& label, const std::optional<services::PacingOptions>& pacing) {
    const std::vector<double> late = bare_tick_lateness(pacing);
    const Percentiles p = Percentiles::of(late);
    add(label, p.p50, p.p99, p.max);
    std::printf("  rep %d %-24s %zu ticks: lateness p50 %.4f  p99 %.4f  max %.3f of the period (the bench's thread)\n",
                rep + 1, label.c_str(), late.size(), p.p50, p.p99, p.max);
    std::fflush(stdout);
  };
  for (int rep = 0; rep < o.reps; ++rep) {
    bare(rep, "bare sleep_until", std::nullopt);
    for (const JitterVariant& v : o.jitter_variants) {
      bare(rep, "bare " + v.name, bare_pacing(v));
      const fs::path scenario = write_jitter_scenario(o, v);
      for (const Backend* b : order(rep)) {
        const std::string label = std::string(b->label) + " " + v.name;
        variant_of[label] = v.name;
        variant_of[label + " +rec"] = v.name;
        const std::string tag = std::string(b->label) + "_jitter_" + v.name + "_" + std::to_string(rep);
        const std::uint32_t domain = domains.next();
        std::optional<bench::LatencyMonitor> monitor;  // inproc: its hub is in the launcher's process
        if (std::string(b->label) != "inproc") {
          bus::BusConfig config;
          config.backend = b->monitor;
          config.domain_id = domain;
          monitor.emplace(config, bus::QosSet::realtime);
        }
        const LaunchResult r = launch(o, tag, *b, scenario, kJitterS, domain, "warn", o.jitter_scheduling);
        if ((std::string(b->label) == "fastdds" || std::string(b->label) == "inproc") &&
            &v == &o.jitter_variants.front()) {
          // The same run recorded (issue 5: jitter with vs without the recorder; issue 17: both
          // in process and as processes).
          const LaunchResult rec = launch(o, tag + "_rec", *b, scenario, kJitterS, domains.next(), "warn",
                                          o.jitter_scheduling, true);
          if (const auto d = load_json(rec.dir / "dynamics.json"); rec.ok && d) {
            add(label + " +rec", d->at("tick_jitter_p50_s").get<double>() / kJitterTickS,
                d->at("tick_jitter_p99_s").get<double>() / kJitterTickS,
                d->at("tick_jitter_max_s").get<double>() / kJitterTickS);
            std::printf("  rep %d %-24s with the recorder: lateness p50 %.4f  p99 %.4f  max %.3f of the period\n",
                        rep + 1, label.c_str(), p50[label + " +rec"].back(), p99[label + " +rec"].back(),
                        mx[label + " +rec"].back());
          } else {
            fail(label + " +rec jitter rep " + std::to_string(rep + 1) + ": " + rec.why);
          }
        }
        const auto dyn = load_json(r.dir / "dynamics.json");
        if (!r.ok || !dyn) {
          fail(label + " jitter rep " + std::to_string(rep + 1) + ": " + r.why);
          continue;
        }
        const double a = dyn->at("tick_jitter_p50_s").get<double>() / kJitterTickS;
        const double c = dyn->at("tick_jitter_p99_s").get<double>() / kJitterTickS;
        const double m = dyn->at("tick_jitter_max_s").get<double>() / kJitterTickS;
        const auto steps = dyn->at("steps").get<std::uint64_t>();
        const auto stale = dyn->at("stale_command_ticks").get<std::uint64_t>();
        const std::string refused = dyn->contains("pacing") ? dyn->at("pacing").value("refused", std::string()) : std::string();
        add(label, a, c, m);
        std::printf(
            "  rep %d %-24s %llu ticks: lateness p50 %.4f  p99 %.4f  max %.3f of the period; %llu stale-command "
            "ticks%s%s\n",
            rep + 1, label.c_str(), static_cast<unsigned long long>(steps), a, c, m,
            static_cast<unsigned long long>(stale), refused.empty() ? "" : "; pacing refused: ", refused.c_str());
        if (monitor) {
          const bench::StateLateness sl = monitor->state_lateness(kJitterTickS, 1);
          std::string big;  // the stalls over 20 ms, where the p99 comes from when it is large
          for (std::size_t i = 0; i < sl.stall_sizes_s.size(); ++i) {
            if (sl.stall_sizes_s[i] > 0.020) {
              big += (big.empty() ? "" : ", ") +
                     std::to_string(static_cast<int>(std::lround(1e3 * sl.stall_sizes_s[i]))) + " ms at tick " +
                     std::to_string(sl.stall_ticks[i]);
            }
          }
          std::printf(
              "    from the state stamps (%zu ticks heard): %zu ticks > 1 period late in %zu stall(s), longest "
              "%.1f ms; stalls > 20 ms: %s\n",
              sl.ticks, sl.late_ticks, sl.stalls, 1e3 * sl.longest_stall_s, big.empty() ? "none" : big.c_str());
        }
        std::fflush(stdout);
      }
    }
  }
  std::printf("\n  %-24s %-26s %-26s %s\n", "run", "p50 / period (median, range)", "p99 / period", "max / period");
  for (const std::string& label : labels) {
    std::printf("  %-24s %.4f [%.4f..%.4f]     %.4f [%.4f..%.4f]    %.3f [%.3f..%.3f]   target p99 < %.2f: %s\n",
                label.c_str(), median(p50[label]), min_of(p50[label]), max_of(p50[label]), median(p99[label]),
                min_of(p99[label]), max_of(p99[label]), median(mx[label]), min_of(mx[label]), max_of(mx[label]),
                kTargetJitterP99, max_of(p99[label]) < kTargetJitterP99 ? "PASS" : "MISS");
  }
  // Issue 17's target, one this machine can judge: qvsim's lateness against the bare loop with
  // the same pacing (TickPacer settings, scheduling class) in the same run, medians over the reps.
  // A lateness under kLatenessFloor of the period counts as the floor: below a microsecond the
  // clock and the scheduler decide, and a ratio of two such numbers means nothing.
  constexpr double kLatenessFloor = 1e-3;
  const auto floored = [&](double x) { return std::max(x, kLatenessFloor); };
  std::printf("\n  qvsim / the bare loop of the same pacing (medians; lateness below %.0f us counts as %.0f us), "
              "target <= %.1f:\n",
              1e6 * kLatenessFloor * kJitterTickS, 1e6 * kLatenessFloor * kJitterTickS, kTargetPacingRatio);
  for (const JitterVariant& v : o.jitter_variants) {
    const std::string bare_label = "bare " + v.name;
    for (const std::string& label : labels) {
      if (!variant_of.contains(label) || variant_of.at(label) != v.name) {
        continue;
      }
      const double r50 = floored(median(p50[label])) / floored(median(p50[bare_label]));
      const double r99 = floored(median(p99[label])) / floored(median(p99[bare_label]));
      std::printf("  %-24s p50 %.2f  p99 %.2f  (bare %s p50 %.4f, p99 %.4f of the period): %s\n", label.c_str(), r50,
                  r99, v.name.c_str(), median(p50[bare_label]), median(p99[bare_label]),
                  r50 <= kTargetPacingRatio && r99 <= kTargetPacingRatio ? "PASS" : "MISS");
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipeline_bench: %s\n", e.what());
    return 2;
  }
  fs::create_directories(o.work);
  std::printf("pipeline_bench: %d rep(s), binaries %s, work dir %s, domains %u..%u\n", o.reps, o.bindir.c_str(),
              o.work.c_str(), o.domain_base, o.domain_base + o.domain_count - 1);
  std::fflush(stdout);
  Domains domains(o.domain_base, o.domain_count);
  g_backends = o.backends;
  try {
    std::map<std::string, double> steady;
    if (o.speed) {
      steady = speed_part(o, domains);
    }
    if (o.relay && !bench::relay_part({.bindir = o.bindir, .work = o.work, .reps = o.reps, .backends = o.backends,
                                       .next_domain = [&domains] { return domains.next(); }},
                                      steady, demo_scenario(0).controller.period_s)) {
      g_failed = true;
    }
    if (o.latency) {
      latency_part(o, domains);
    }
    if (o.jitter) {
      jitter_part(o, domains);
    }
    if (o.startup && !bench::startup_part({.bindir = o.bindir, .baseline_bindir = o.baseline_bindir, .work = o.work,
                                           .scenario = demo_path(), .reps = o.reps, .backends = o.backends,
                                           .next_domain = [&domains] { return domains.next(); }})) {
      g_failed = true;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipeline_bench: %s\n", e.what());
    return 1;
  }
  std::printf("\n%s\n", g_failed ? "some runs FAILED (logs kept in the work dir)" : "all runs complete");
  if (!g_failed) {
    fs::remove_all(o.work);
  }
  return g_failed ? 1 : 0;
}
