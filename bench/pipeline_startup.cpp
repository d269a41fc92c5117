#include "pipeline_startup.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <string>

#include "common/startup_marks.hpp"
#include "core/json_file.hpp"
#include "pipeline_child.hpp"
#include "pipeline_latency.hpp"

namespace qvsim::bench {
namespace {

namespace fs = std::filesystem;

constexpr double kTargetFirstTickS = 0.6;  // issue 17
constexpr std::array<const char*, 4> kServiceNames = {"estimator", "controller", "sensors", "dynamics"};

struct StartupBackend final {
  const char* label;
  const char* dds;  // qvsim run --dds
};

// The mixed assignment of pipeline_bench's other parts.
constexpr std::array<StartupBackend, 3> kStartupBackends = {{
    {"fastdds", "fastdds"},
    {"cyclone", "cyclone"},
    {"mixed", "dynamics=fastdds,sensors=cyclone,estimator=fastdds,controller=cyclone"},
}};

/// One run's marks, seconds since the fork of qvsim run, by "process: mark".
struct StartupRun final {
  bool ok = false;
  std::string why;
  std::map<std::string, double> marks;
  double first_tick_s = NAN;
  double first_loop_s = NAN;  ///< the dynamics applied its first command (tick 0's loop closed)
  double shutdown_s = NAN;  ///< the dynamics' last tick → qvsim run reaped
  std::string sha;
};

std::string load_avg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " / " + b + " / " + c;
}

std::optional<core::Json> read_json(const fs::path& p) {
  try {
    return core::read_json_file_if_present(p);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void take_marks(const core::Json& summary, const std::string& who, double t_fork, StartupRun& run) {
  if (!summary.contains("startup_s") || !summary.at("startup_s").is_object()) {
    return;
  }
  for (const auto& [name, t] : summary.at("startup_s").items()) {
    run.marks[who + ": " + name] = t.get<double>() - t_fork;
  }
}

StartupRun run_once(const StartupBenchOptions& o, const fs::path& bindir, const StartupBackend& b, const fs::path& dir) {
  StartupRun r;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int timeout_s = 360;  // the 300 s demo runs at several hundred sim s per wall s
  std::vector<std::string> args{"run",   o.scenario.string(), "--dds",       b.dds,  "--domain", std::to_string(o.next_domain()),
                                "--out", dir.string(),        "--log-level", "warn", "--timeout", std::to_string(timeout_s)};
  if (o.duration_s > 0) {
    args.insert(args.end(), {"--duration", std::to_string(o.duration_s)});
  }
  const double t_fork = services::monotonic_s();
  const ChildResult c = run_child((bindir / "qvsim").string(), args, (dir / "log.txt").string(),
                                  std::chrono::seconds(timeout_s + 30));
  const double t_reaped = services::monotonic_s();
  const std::optional<core::Json> summary = read_json(dir / "summary.json");
  if (c.timed_out || c.exit_code != 0 || !summary || !summary->value("complete", false)) {
    r.why = "exit " + std::to_string(c.exit_code) + (c.timed_out ? " (timed out)" : "") + ", see " +
            (dir / "log.txt").string();
    return r;
  }
  if (summary->contains("recording") && summary->at("recording").value("lost", std::uint64_t{1}) != 0) {
    r.why = "the recording lost samples, see " + (dir / "recorder.json").string();
    return r;
  }
  take_marks(*summary, "launcher", t_fork, r);
  for (const char* s : kServiceNames) {
    if (const std::optional<core::Json> j = read_json(dir / (std::string(s) + ".json"))) {
      take_marks(*j, s, t_fork, r);
    }
  }
  r.marks["bench: qvsim run reaped"] = t_reaped - t_fork;
  const auto first = r.marks.find("dynamics: first_tick");
  const auto last = r.marks.find("dynamics: last_tick");
  if (first == r.marks.end() || last == r.marks.end()) {
    r.why = "no first/last tick marks in " + (dir / "dynamics.json").string() + " (a build without them?)";
    return r;
  }
  r.first_tick_s = first->second;
  if (const auto loop = r.marks.find("dynamics: first_command"); loop != r.marks.end()) {
    r.first_loop_s = loop->second;
  }
  r.shutdown_s = (t_reaped - t_fork) - last->second;
  r.sha = summary->value("truth_sha256", std::string());
  r.ok = true;
  return r;
}

double median_of(std::vector<double> v) { return quantile(std::move(v), 0.5); }

struct Series final {
  std::vector<StartupRun> runs;
  std::vector<double> first_tick, first_loop, shutdown;
};

/// The median timeline of a series, in time order, and which peer held each service longest.
void print_series(const std::string& title, const Series& s) {
  if (s.runs.empty()) {
    std::printf("  %s: no complete run\n", title.c_str());
    return;
  }
  const double ft = median_of(s.first_tick);
  std::printf("  %s (%zu runs): first tick %.3f s [%.3f..%.3f] (target <= %.1f s: %s); first closed loop %.3f s; "
              "shut-down %.3f s [%.3f..%.3f]\n",
              title.c_str(), s.runs.size(), ft, *std::min_element(s.first_tick.begin(), s.first_tick.end()),
              *std::max_element(s.first_tick.begin(), s.first_tick.end()), kTargetFirstTickS,
              ft <= kTargetFirstTickS ? "PASS" : "FAIL", median_of(s.first_loop), median_of(s.shutdown),
              *std::min_element(s.shutdown.begin(), s.shutdown.end()),
              *std::max_element(s.shutdown.begin(), s.shutdown.end()));
  std::map<std::string, std::vector<double>> by_mark;
  for (const StartupRun& r : s.runs) {
    for (const auto& [name, t] : r.marks) {
      by_mark[name].push_back(t);
    }
  }
  std::vector<std::pair<double, std::string>> timeline;
  for (const auto& [name, ts] : by_mark) {
    timeline.emplace_back(median_of(ts), name);
  }
  std::sort(timeline.begin(), timeline.end());
  for (const auto& [t, name] : timeline) {
    std::printf("    %8.3f  %s%s\n", t, name.c_str(),
                by_mark[name].size() < s.runs.size() ? " (not in every run)" : "");
  }
  for (const char* service : kServiceNames) {
    const std::string prefix = std::string(service) + ": ";
    std::optional<std::pair<double, std::string>> last;
    for (const auto& [t, name] : timeline) {
      if (name.rfind(prefix, 0) == 0 && name.find('/') != std::string::npos && (!last || t > last->first)) {
        last.emplace(t, name.substr(prefix.size()));
      }
    }
    if (last) {
      std::printf("    %s waited longest for: %s (%.3f s)\n", service, last->second.c_str(), last->first);
    }
  }
}

}  // namespace

bool startup_part(const StartupBenchOptions& o) {
  const bool ab = !o.baseline_bindir.empty();
  std::printf("\n== Start-up and shut-down: qvsim run of %s, %g s of sim time (0: its own), recorded, lockstep; %d rep(s)%s; "
              "load %s ==\n",
              o.scenario.c_str(), o.duration_s, o.reps, ab ? ", baseline and this build back to back" : "",
              load_avg().c_str());
  std::fflush(stdout);
  struct Build final {
    const char* name;
    fs::path bindir;
  };
  std::vector<Build> builds;
  if (ab) {
    builds.push_back({"before", o.baseline_bindir});
  }
  builds.push_back({ab ? "after" : "this build", o.bindir});
  std::map<std::string, Series> series;  // "label|build"
  std::vector<std::string> shas;
  bool ok = true;
  for (int rep = 0; rep < o.reps; ++rep) {
    for (const StartupBackend& b : kStartupBackends) {
      if (!o.backends.empty() && std::find(o.backends.begin(), o.backends.end(), b.label) == o.backends.end()) {
        continue;
      }
      for (std::size_t i = 0; i < builds.size(); ++i) {
        const Build& build = builds[(i + static_cast<std::size_t>(rep)) % builds.size()];  // alternate who goes first
        const fs::path dir = o.work / ("startup_" + std::string(b.label) + "_" + build.name + "_" + std::to_string(rep));
        StartupRun r = run_once(o, build.bindir, b, dir);
        if (!r.ok) {
          std::printf("  FAILED: %s %s rep %d: %s\n", b.label, build.name, rep + 1, r.why.c_str());
          ok = false;
          continue;
        }
        std::printf("  rep %d %-8s %-10s first tick %.3f s, first closed loop %.3f s, shut-down %.3f s\n", rep + 1,
                    b.label, build.name, r.first_tick_s, r.first_loop_s, r.shutdown_s);
        std::fflush(stdout);
        Series& s = series[std::string(b.label) + "|" + build.name];
        s.first_tick.push_back(r.first_tick_s);
        s.first_loop.push_back(r.first_loop_s);
        s.shutdown.push_back(r.shutdown_s);
        shas.push_back(r.sha);
        s.runs.push_back(std::move(r));
        fs::remove_all(dir);
      }
    }
  }
  std::printf("\n  (seconds since the fork of qvsim run, medians over the reps)\n");
  for (const StartupBackend& b : kStartupBackends) {
    for (const Build& build : builds) {
      if (const auto it = series.find(std::string(b.label) + "|" + build.name); it != series.end()) {
        print_series(std::string(b.label) + ", " + build.name, it->second);
      }
    }
  }
  if (ab) {
    std::printf("\n  %-8s %-30s %-30s %-30s\n", "backend", "first tick after/before", "first loop after/before",
                "shut-down after/before");
    for (const StartupBackend& b : kStartupBackends) {
      const auto before = series.find(std::string(b.label) + "|before");
      const auto after = series.find(std::string(b.label) + "|after");
      if (before != series.end() && after != series.end()) {
        const double f0 = median_of(before->second.first_tick), f1 = median_of(after->second.first_tick);
        const double l0 = median_of(before->second.first_loop), l1 = median_of(after->second.first_loop);
        const double s0 = median_of(before->second.shutdown), s1 = median_of(after->second.shutdown);
        std::printf("  %-8s %.3f -> %.3f s = %.2f          %.3f -> %.3f s = %.2f          %.3f -> %.3f s = %.2f\n",
                    b.label, f0, f1, f1 / f0, l0, l1, l1 / l0, s0, s1, s1 / s0);
      }
    }
  }
  const bool same = std::all_of(shas.begin(), shas.end(), [&](const std::string& x) { return x == shas.front(); });
  if (!shas.empty()) {
    std::printf("  truth_sha256 of all %zu runs: %s\n", shas.size(), same ? shas.front().c_str() : "DIFFER");
  }
  std::printf("  load at the end: %s\n", load_avg().c_str());
  return ok && same;
}

}  // namespace qvsim::bench
