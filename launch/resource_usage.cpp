#include "launch/resource_usage.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace qvsim::launch {

std::optional<ProcessSample> read_process_sample(pid_t pid) {
  const std::string proc = "/proc/" + std::to_string(pid);
  std::ifstream status(proc + "/status");
  std::optional<std::uint64_t> rss_kb;
  for (std::string line; std::getline(status, line);) {
    if (line.starts_with("VmRSS:")) {
      rss_kb = std::stoull(line.substr(6));  // "VmRSS:\t  1234 kB"
      break;
    }
  }
  if (!rss_kb) {
    return std::nullopt;
  }
  ProcessSample s;
  s.rss_kb = *rss_kb;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(proc + "/fd", ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec)) {
    ++s.fds;
  }
  if (ec) {
    return std::nullopt;  // the process ended between the two reads
  }
  return s;
}

void ResourceTrack::add(const ProcessSample& sample) {
  peak_kb_ = std::max(peak_kb_, sample.rss_kb);
  last_t_s_ = sample.t_s;
  if (offered_++ % stride_ != 0) {
    return;
  }
  if (samples_.size() == kMaxSamples) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < samples_.size(); i += 2) {
      samples_[kept++] = samples_[i];
    }
    samples_.resize(kept);
    stride_ *= 2;
    if ((offered_ - 1) % stride_ != 0) {
      return;  // this sample falls between the new stride's points
    }
  }
  samples_.push_back(sample);
}

namespace {

template <class Get>
auto median_in(const std::vector<ProcessSample>& samples, double from_s, double to_s, Get get) {
  std::vector<decltype(get(samples.front()))> values;
  for (const ProcessSample& s : samples) {
    if (s.t_s >= from_s && s.t_s <= to_s) {
      values.push_back(get(s));
    }
  }
  if (values.empty()) {  // a window between two thinned samples: the nearest one before it
    const auto it = std::find_if(samples.rbegin(), samples.rend(), [&](const ProcessSample& s) { return s.t_s <= to_s; });
    return get(it == samples.rend() ? samples.front() : *it);
  }
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

}  // namespace

TrackFigures ResourceTrack::figures() const {
  TrackFigures f;
  f.life_s = last_t_s_;
  f.samples = samples_.size();
  f.rss_kb_peak = peak_kb_;
  f.verdict = f.life_s >= kMinLife_s && f.samples >= kMinSamples;
  if (samples_.empty()) {
    return f;
  }
  const double life = f.life_s;
  const auto rss = [](const ProcessSample& s) { return s.rss_kb; };
  const auto fds = [](const ProcessSample& s) { return s.fds; };
  f.rss_kb_warm = median_in(samples_, 0.2 * life, 0.3 * life, rss);
  f.rss_kb_final = median_in(samples_, 0.9 * life, life, rss);
  f.fds_warm = median_in(samples_, 0.2 * life, 0.3 * life, fds);
  f.fds_final = median_in(samples_, 0.9 * life, life, fds);
  if (f.rss_kb_warm > 0) {
    f.rss_growth_pct = 100.0 * (static_cast<double>(f.rss_kb_final) - static_cast<double>(f.rss_kb_warm)) /
                       static_cast<double>(f.rss_kb_warm);
  }
  return f;
}

void ResourceMonitor::sample(const std::string& name, pid_t pid, Clock::time_point now) {
  Entry& e = entries_[name];
  if (e.pid != pid) {
    e.pid = pid;
    e.began = now;
    ++e.processes;
    e.track = ResourceTrack{};
  }
  std::optional<ProcessSample> s = read_process_sample(pid);
  if (!s) {
    return;
  }
  s->t_s = std::chrono::duration<double>(now - e.began).count();
  e.track.add(*s);
}

std::optional<TrackFigures> ResourceMonitor::newest(const std::string& name) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) {
    return std::nullopt;
  }
  return it->second.track.figures();
}

core::Json ResourceMonitor::to_json() const {
  core::Json out = core::Json::object();
  for (const auto& [name, e] : entries_) {
    const TrackFigures f = e.track.figures();
    core::Json j = core::Json::object();
    j["processes"] = e.processes;
    j["sampled"] = f.samples > 0;
    if (f.samples == 0) {  // ended before its first sample: no figure to give, not zeros
      out[name] = j;
      continue;
    }
    j["life_s"] = f.life_s;
    j["samples"] = f.samples;
    j["verdict"] = f.verdict;
    j["rss_kb_warm"] = f.rss_kb_warm;
    j["rss_kb_final"] = f.rss_kb_final;
    j["rss_kb_peak"] = f.rss_kb_peak;
    j["rss_growth_pct"] = f.rss_growth_pct;
    j["fds_warm"] = f.fds_warm;
    j["fds_final"] = f.fds_final;
    out[name] = j;
  }
  return out;
}

}  // namespace qvsim::launch
