#include "chain_relay.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <thread>

#include "pipeline_latency.hpp"
#include "process/spawn.hpp"

namespace qvsim::bench {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Assignment final {
  const char* label;                   // the speed part's backend label
  std::array<const char*, 5> vendors;  // head (dynamics), estimator, controller; the fan-out's sinks
};

// mixed: qvsim's mixed run is dynamics=fastdds, sensors=cyclone, estimator=fastdds, controller=cyclone,
// and its launcher monitor is Fast DDS (the vendor of most services, Fast DDS on a tie).
constexpr std::array<Assignment, 3> kAssignments = {{
    {"fastdds", {"fastdds", "fastdds", "fastdds", "fastdds", "fastdds"}},
    {"cyclone", {"cyclone", "cyclone", "cyclone", "cyclone", "cyclone"}},
    {"mixed", {"fastdds", "fastdds", "cyclone", "cyclone", "fastdds"}},
}};

struct Variant final {
  const char* name;
  const char* mode;  // chain_relay_child --mode
  bool fanout;       // with qvsim's other readers: the sensors (state) and the launcher's monitor
};
constexpr std::array<Variant, 3> kVariants = {{
    {"listener", "listener", false},
    {"wait", "wait", false},
    {"wait+fanout", "wait", true},
}};
// The processes: role and --topics of each (the last two only with the fan-out).
constexpr std::array<const char*, 5> kRoles = {"head", "estimator", "controller", "sink", "sink"};
constexpr std::array<const char*, 5> kSinkTopics = {"", "", "", "state", "state,estimate"};
constexpr double kGoalRatio = 2.0;

struct Run final {
  bool ok = false;
  bool stalled = false;  // a listener chain stopped (chain_relay_child's exit code 3)
  std::string why;
  std::vector<double> periods_s;
};

/// The three processes to completion, at most `bound`; each is SIGTERMed (then SIGKILLed) past it.
Run run_relay(const RelayOptions& o, const Assignment& a, const Variant& v, const std::string& tag,
              std::uint32_t domain) {
  const fs::path dir = o.work / tag;
  fs::create_directories(dir);
  const fs::path periods_file = dir / "periods.txt";
  std::array<pid_t, 5> pids{-1, -1, -1, -1, -1};
  const std::size_t processes = v.fanout ? 5 : 3;
  Run r;
  try {
    // The consumers first: the head's first state then finds its reader soonest.
    for (std::size_t i = processes; i-- > 0;) {
      std::vector<std::string> args{"--role",    kRoles[i], "--dds",    a.vendors[i], "--domain",
                                    std::to_string(domain), "--mode", v.mode, "--periods",
                                    std::to_string(o.periods), "--warmup", std::to_string(o.warmup)};
      if (i == 0) {
        args.insert(args.end(), {"--out", periods_file.string(), "--readers", v.fanout ? "3" : "1"});
      } else if (i == 1) {
        args.insert(args.end(), {"--readers", v.fanout ? "2" : "1"});
      } else if (i >= 3) {
        args.insert(args.end(), {"--topics", kSinkTopics[i]});
      }
      const std::string log = (dir / (std::to_string(i) + "_" + kRoles[i] + ".log")).string();
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd < 0) {
        throw std::runtime_error("cannot open " + log);
      }
      try {
        pids[i] = process::spawn(process::SpawnSpec{.program = (o.bindir / "chain_relay_child").string(),
                                                    .args = args,
                                                    .capture = false,
                                                    .log_fd = fd,
                                                    .service = true})
                      .pid;
      } catch (...) {
        ::close(fd);
        throw;
      }
      ::close(fd);
    }
  } catch (const std::exception& e) {
    r.why = e.what();
  }
  const Clock::time_point deadline = Clock::now() + std::chrono::seconds(60);
  bool all_zero = r.why.empty();
  bool stalled = false;
  for (const pid_t pid : pids) {
    if (pid < 0) {
      continue;
    }
    int status = 0;
    while (::waitpid(pid, &status, WNOHANG) == 0) {
      if (Clock::now() >= deadline) {
        ::kill(pid, SIGTERM);
        std::this_thread::sleep_for(std::chrono::seconds(2));
        if (::waitpid(pid, &status, WNOHANG) == 0) {
          ::kill(pid, SIGKILL);
          ::waitpid(pid, &status, 0);
        }
        r.why = "timed out";
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    all_zero = all_zero && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    stalled = stalled || (WIFEXITED(status) && WEXITSTATUS(status) == 3);
  }
  if (!all_zero) {
    r.stalled = stalled && std::string(v.mode) == "listener";
    r.why = (r.why.empty() ? "a relay process failed" : r.why) + ", see " + dir.string();
    return r;
  }
  std::ifstream in(periods_file);
  for (double ns = 0; in >> ns;) {
    r.periods_s.push_back(1e-9 * ns);
  }
  r.ok = r.periods_s.size() == o.periods;
  if (!r.ok) {
    r.why = "periods file " + periods_file.string() + " holds " + std::to_string(r.periods_s.size()) + " of " +
            std::to_string(o.periods);
  } else {
    fs::remove_all(dir);
  }
  return r;
}

double mean(const std::vector<double>& v) {
  return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

bool selected(const RelayOptions& o, const Assignment& a) {
  return o.backends.empty() || std::find(o.backends.begin(), o.backends.end(), a.label) != o.backends.end();
}

}  // namespace

bool relay_part(const RelayOptions& o, const std::map<std::string, double>& qvsim_steady_speed,
                double control_period_s) {
  std::printf(
      "\n== Vendor limit: 3-process relay state -> estimate -> command -> state (lockstep QoS, qvsim's sample sizes, "
      "no qvsim logic), %llu periods after %llu warm-up, period in us ==\n",
      static_cast<unsigned long long>(o.periods), static_cast<unsigned long long>(o.warmup));
  bool ok = true;
  std::map<std::string, std::vector<double>> means, p50s, p99s;  // key: label + " " + variant
  std::map<std::string, int> stalls;
  for (int rep = 0; rep < o.reps; ++rep) {
    for (std::size_t i = 0; i < kAssignments.size(); ++i) {
      const Assignment& a = kAssignments[(i + static_cast<std::size_t>(rep)) % kAssignments.size()];
      if (!selected(o, a)) {
        continue;
      }
      for (const Variant& v : kVariants) {
        const std::string key = std::string(a.label) + " " + v.name;
        const Run r = run_relay(o, a, v, std::string("relay_") + a.label + "_" + v.name + "_" + std::to_string(rep),
                                o.next_domain());
        if (r.stalled) {
          ++stalls[key];
          std::printf("  rep %d %-20s STALLED (a write inside the vendor's callback blocked): %s\n", rep + 1,
                      key.c_str(), r.why.c_str());
          continue;
        }
        if (!r.ok) {
          std::printf("  FAILED: relay %s rep %d: %s\n", key.c_str(), rep + 1, r.why.c_str());
          ok = false;
          continue;
        }
        const Percentiles p = Percentiles::of(r.periods_s);
        means[key].push_back(mean(r.periods_s));
        p50s[key].push_back(p.p50);
        p99s[key].push_back(p.p99);
        std::printf("  rep %d %-20s mean %7.1f  p50 %7.1f  p90 %7.1f  p99 %7.1f  max %8.1f\n", rep + 1, key.c_str(),
                    1e6 * means[key].back(), 1e6 * p.p50, 1e6 * p.p90, 1e6 * p.p99, 1e6 * p.max);
        std::fflush(stdout);
      }
    }
  }
  const auto med = [](const std::vector<double>& v) { return quantile(v, 0.5); };
  std::printf("\n  medians over the reps, us: relay mean / p50 / p99 per variant; qvsim = control period / steady speed\n");
  std::printf("  %-8s", "backend");
  for (const Variant& v : kVariants) {
    std::printf(" %-26s", v.name);
  }
  std::printf(" %-9s %-22s %s\n", "qvsim", "qvsim / relay mean", "qvsim / vendor limit, goal <= 2");
  for (const Assignment& a : kAssignments) {
    if (!selected(o, a)) {
      continue;
    }
    std::printf("  %-8s", a.label);
    // The vendor's limit: the faster of the two plain chains (listener, wait) over the runs that
    // completed; a listener chain may stall (chain_relay_child.cpp, kStalled).
    double limit_s = NAN;
    for (const Variant& v : kVariants) {
      const std::string key = std::string(a.label) + " " + v.name;
      if (means[key].empty()) {
        std::printf(" %-26s", "no run completed");
        continue;
      }
      std::printf(" %7.1f %7.1f %8.1f%s", 1e6 * med(means[key]), 1e6 * med(p50s[key]), 1e6 * med(p99s[key]),
                  stalls[key] > 0 ? (" s" + std::to_string(stalls[key])).c_str() : "   ");
      if (!v.fanout && (std::isnan(limit_s) || med(means[key]) < limit_s)) {
        limit_s = med(means[key]);
      }
    }
    const auto q = qvsim_steady_speed.find(a.label);
    const double qvsim_period_s = q == qvsim_steady_speed.end() ? NAN : control_period_s / q->second;
    std::printf(" %7.1f  ", 1e6 * qvsim_period_s);
    for (const Variant& v : kVariants) {
      const auto& m = means[std::string(a.label) + " " + v.name];
      std::printf("%s%5.2f", &v == &kVariants.front() ? " " : " / ", m.empty() ? NAN : qvsim_period_s / med(m));
    }
    const double ratio = qvsim_period_s / limit_s;
    std::printf("   %5.2f %s\n", ratio, std::isnan(ratio) ? "-" : (ratio <= kGoalRatio ? "PASS" : "FAIL"));
  }
  std::printf("  (sN: N runs of that variant stalled and are left out; vendor limit = the faster of listener and wait)\n");
  std::fflush(stdout);
  return ok;
}

}  // namespace qvsim::bench
