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
  std::array<const char*, 3> vendors;  // head (dynamics), estimator, controller
};

// mixed: qvsim's mixed run is dynamics=fastdds, sensors=cyclone, estimator=fastdds, controller=cyclone.
constexpr std::array<Assignment, 3> kAssignments = {{
    {"fastdds", {"fastdds", "fastdds", "fastdds"}},
    {"cyclone", {"cyclone", "cyclone", "cyclone"}},
    {"mixed", {"fastdds", "fastdds", "cyclone"}},
}};
constexpr std::array<const char*, 2> kModes = {"listener", "wait"};
constexpr std::array<const char*, 3> kRoles = {"head", "estimator", "controller"};
constexpr double kGoalRatio = 2.0;

struct Run final {
  bool ok = false;
  std::string why;
  std::vector<double> periods_s;
};

/// The three processes to completion, at most `bound`; each is SIGTERMed (then SIGKILLed) past it.
Run run_relay(const RelayOptions& o, const Assignment& a, const char* mode, const std::string& tag,
              std::uint32_t domain) {
  const fs::path dir = o.work / tag;
  fs::create_directories(dir);
  const fs::path periods_file = dir / "periods.txt";
  std::array<pid_t, 3> pids{-1, -1, -1};
  Run r;
  try {
    // The consumers first: the head's first state then finds its reader soonest.
    for (std::size_t i = kRoles.size(); i-- > 0;) {
      std::vector<std::string> args{"--role",    kRoles[i], "--dds",    a.vendors[i], "--domain",
                                    std::to_string(domain), "--mode", mode, "--periods",
                                    std::to_string(o.periods), "--warmup", std::to_string(o.warmup)};
      if (i == 0) {
        args.insert(args.end(), {"--out", periods_file.string()});
      }
      const std::string log = (dir / (std::string(kRoles[i]) + ".log")).string();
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
  }
  if (!all_zero) {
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
  std::map<std::string, std::vector<double>> means, p50s, p99s;  // key: label + " " + mode
  for (int rep = 0; rep < o.reps; ++rep) {
    for (std::size_t i = 0; i < kAssignments.size(); ++i) {
      const Assignment& a = kAssignments[(i + static_cast<std::size_t>(rep)) % kAssignments.size()];
      if (!selected(o, a)) {
        continue;
      }
      for (const char* mode : kModes) {
        const std::string key = std::string(a.label) + " " + mode;
        const Run r = run_relay(o, a, mode, std::string("relay_") + a.label + "_" + mode + "_" + std::to_string(rep),
                                o.next_domain());
        if (!r.ok) {
          std::printf("  FAILED: relay %s rep %d: %s\n", key.c_str(), rep + 1, r.why.c_str());
          ok = false;
          continue;
        }
        const Percentiles p = Percentiles::of(r.periods_s);
        means[key].push_back(mean(r.periods_s));
        p50s[key].push_back(p.p50);
        p99s[key].push_back(p.p99);
        std::printf("  rep %d %-18s mean %7.1f  p50 %7.1f  p90 %7.1f  p99 %7.1f  max %8.1f\n", rep + 1, key.c_str(),
                    1e6 * means[key].back(), 1e6 * p.p50, 1e6 * p.p90, 1e6 * p.p99, 1e6 * p.max);
        std::fflush(stdout);
      }
    }
  }
  const auto med = [](const std::vector<double>& v) { return quantile(v, 0.5); };
  std::printf("\n  %-8s %-28s %-28s %-14s %-22s %s\n", "backend", "listener mean/p50/p99 (med)",
              "wait mean/p50/p99 (med)", "qvsim period", "qvsim / relay mean", "goal <= 2x listener");
  for (const Assignment& a : kAssignments) {
    const std::string l = std::string(a.label) + " listener", w = std::string(a.label) + " wait";
    if (!selected(o, a) || means[l].empty() || means[w].empty()) {
      continue;
    }
    const auto q = qvsim_steady_speed.find(a.label);
    const double qvsim_period_s = q == qvsim_steady_speed.end() ? NAN : control_period_s / q->second;
    const double vs_listener = qvsim_period_s / med(means[l]);
    std::printf("  %-8s %7.1f %7.1f %7.1f       %7.1f %7.1f %7.1f       %7.1f us     %5.2f (wait %5.2f)       %s\n",
                a.label, 1e6 * med(means[l]), 1e6 * med(p50s[l]), 1e6 * med(p99s[l]), 1e6 * med(means[w]),
                1e6 * med(p50s[w]), 1e6 * med(p99s[w]), 1e6 * qvsim_period_s, vs_listener,
                qvsim_period_s / med(means[w]),
                std::isnan(vs_listener) ? "-" : (vs_listener <= kGoalRatio ? "PASS" : "FAIL"));
  }
  std::fflush(stdout);
  return ok;
}

}  // namespace qvsim::bench
