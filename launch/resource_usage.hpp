#pragma once
// Memory and descriptor use of the launcher's service processes over a run (`qvsim run`, service
// processes only): the evidence a soak run needs that nothing grows without bound.
//
// The launcher samples every child once a second: resident set size (VmRSS of
// /proc/<pid>/status, kB) and open file descriptors (entries of /proc/<pid>/fd). Each process of
// a service (a restart is a new process) is one track. A track's figures compare its warm state
// with its end, both as medians so one noisy sample moves neither:
//   warm   median of the samples in [20 %, 30 %] of the track's life (start-up allocation —
//          DDS participants, history caches, the first chunk buffers — is over by then);
//   final  median of the samples in the last 10 % of the life;
//   growth (final − warm) / warm, in percent.
// A track shorter than kMinLife or with fewer than kMinSamples samples has no verdict (its
// figures say so): a process killed after a few seconds says nothing about leaks.
// Memory is bounded: when a track holds kMaxSamples, every other sample is dropped and the
// sampling stride doubles, so a run of any length keeps ≤ kMaxSamples evenly spaced samples.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json_file.hpp"

namespace qvsim::launch {

struct ProcessSample final {
  double t_s = 0.0;           ///< seconds since the track began
  std::uint64_t rss_kb = 0;   ///< VmRSS
  std::uint32_t fds = 0;      ///< open descriptors
};

/// Reads one sample of a live process (t_s left 0); nothing if the process is gone or /proc
/// cannot be read (a zombie has no VmRSS line).
std::optional<ProcessSample> read_process_sample(pid_t pid);

struct TrackFigures final {
  double life_s = 0.0;
  std::size_t samples = 0;
  bool verdict = false;  ///< long enough for the comparison below
  std::uint64_t rss_kb_warm = 0;
  std::uint64_t rss_kb_final = 0;
  std::uint64_t rss_kb_peak = 0;
  double rss_growth_pct = 0.0;
  std::uint32_t fds_warm = 0;
  std::uint32_t fds_final = 0;
};

/// The samples of one process, thinned as described above.
class ResourceTrack final {
 public:
  static constexpr std::size_t kMaxSamples = 2048;
  static constexpr double kMinLife_s = 10.0;
  static constexpr std::size_t kMinSamples = 10;

  /// Adds a sample taken t_s after the track began (t_s non-decreasing).
  void add(const ProcessSample& sample);
  TrackFigures figures() const;

 private:
  std::vector<ProcessSample> samples_;
  std::uint64_t peak_kb_ = 0;
  std::uint64_t offered_ = 0;  // samples offered; one in stride_ is kept
  std::uint64_t stride_ = 1;
  double last_t_s_ = 0.0;
};

/// The tracks of every named process of a run.
class ResourceMonitor final {
 public:
  using Clock = std::chrono::steady_clock;

  /// Samples `pid` as the current process of `name`; a pid other than the last one seen for
  /// that name starts a new track (the service was restarted).
  void sample(const std::string& name, pid_t pid, Clock::time_point now);

  /// {name: {"processes": n, last process's TrackFigures...}} for the summary.
  core::Json to_json() const;
  /// Figures of the newest track of `name`, if any.
  std::optional<TrackFigures> newest(const std::string& name) const;

 private:
  struct Entry final {
    pid_t pid = -1;
    Clock::time_point began;
    std::uint32_t processes = 0;
    ResourceTrack track;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace qvsim::launch
