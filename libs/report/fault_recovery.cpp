#include "report/fault_recovery.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include "messages/event_codes.hpp"
#include "messages/topology.hpp"
#include "physics/quaternion.hpp"

namespace qvsim::report {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr std::uint64_t kNever = std::numeric_limits<std::uint64_t>::max();

double seconds(std::uint64_t from_ns, std::uint64_t to_ns) {
  // In integers first: as doubles, epoch nanoseconds are 256 ns apart.
  return static_cast<double>(static_cast<std::int64_t>(to_ns - from_ns)) * 1e-9;
}

bool from_launcher(const Received<messages::Event>& e, messages::EventCode code) {
  return e.sample.header.source == "launcher" && e.sample.code == messages::code_value(code);
}

std::vector<std::string> words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) {
    out.push_back(w);
  }
  return out;
}

/// "(S)" → "S"; "" if `word` is not parenthesised.
std::string in_parentheses(const std::string& word) {
  return word.size() > 2 && word.front() == '(' && word.back() == ')' ? word.substr(1, word.size() - 2) : "";
}

/// Kind, target and skip reason of an injection text after "fault 'NAME': " (the header's forms).
void parse_injection(const std::string& rest, FaultRecovery& f) {
  const std::vector<std::string> w = words(rest);
  if (w.size() < 2) {
    f.skipped = "unrecognised injection text";
    return;
  }
  if (rest.find(" skipped: ") != std::string::npos) {
    f.kind = w[0];
    f.target = w[1];
    f.skipped = rest.substr(rest.find(" skipped: ") + 10);
    return;
  }
  if ((w[0] == "kill" || w[0] == "pause") && w.size() >= 3) {
    f.kind = w[0];
    f.target = w[2];  // after "(SIGKILL)" / "(SIGSTOP)"
    return;
  }
  if (w[1] == "on" && w.size() >= 3) {
    f.kind = w[0];
    f.target = w[2];
    f.skipped = "topic fault (its samples are altered, not interrupted)";
    return;
  }
  f.kind = rest.find("packet loss") != std::string::npos ? "loss"
           : w[0] == "partition"                          ? "partition"
                                                          : w[0];
  for (const std::string& word : w) {
    if (const std::string s = in_parentheses(word); !s.empty()) {
      f.target = s;
      return;
    }
  }
  f.skipped = "unrecognised injection text";
}

/// The samples of `topic` from `source`, as marks, in receipt (file) order.
std::vector<StreamMark> marks_of(const Recording& r, messages::TopicId topic, const std::string& source) {
  std::vector<StreamMark> out;
  visit_series(r, topic, [&](const auto& kept) {
    for (const auto& k : kept) {
      if (k.sample.header.source == source) {
        out.push_back({k.sample.header.tick, k.sample.header.sim_time_s, k.log_time_ns, k.publish_time_ns});
      }
    }
  });
  return out;
}

std::optional<StreamOutage> outage_of(const std::string& topic, const std::vector<StreamMark>& marks,
                                      std::uint64_t t_inj_ns) {
  std::vector<StreamMark> before;
  for (const StreamMark& m : marks) {
    if (m.publish_time_ns < t_inj_ns) {
      before.push_back(m);
    }
  }
  if (before.empty()) {
    return std::nullopt;  // not a stream of this target before the fault
  }
  std::stable_sort(before.begin(), before.end(),
                   [](const StreamMark& a, const StreamMark& b) { return a.publish_time_ns < b.publish_time_ns; });
  StreamOutage o;
  o.topic = topic;
  o.last_before = before.back();
  const std::size_t from = before.size() > kPeriodSamples ? before.size() - kPeriodSamples : 0;
  for (std::size_t i = from + 1; i < before.size(); ++i) {
    o.step_sim_s = std::max(o.step_sim_s, before[i].sim_time_s - before[i - 1].sim_time_s);
  }
  for (const StreamMark& m : marks) {
    if (m.publish_time_ns >= t_inj_ns) {
      o.first_after = m;
      break;
    }
  }
  if (o.first_after) {
    o.silent_s = seconds(o.last_before.log_time_ns, o.first_after->log_time_ns);
    o.sim_gap_s = o.first_after->sim_time_s - o.last_before.sim_time_s;
    o.resumed_after_s = seconds(t_inj_ns, o.first_after->log_time_ns);
  }
  return o;
}

/// The first receipt after `t_ns` of any sample in `samples` (kNever if none).
template <class T>
std::uint64_t first_received_after(const std::vector<Received<T>>& samples, std::uint64_t t_ns) {
  std::uint64_t out = kNever;
  for (const Received<T>& s : samples) {
    if (s.log_time_ns > t_ns) {
      out = std::min(out, s.log_time_ns);
    }
  }
  return out;
}

/// The first time by which an estimate of a tick after `after_sim_s` (the truth's sim time: the
/// estimator stamps the estimates between two measurements with the earlier one's time) within
/// kConvergedDeg of the truth of its tick had been received, with that truth (kNever if none).
std::uint64_t first_good_estimate(const Recording& r, double after_sim_s) {
  std::map<std::uint64_t, const Received<messages::TruthState>*> truth;  // first received per tick
  for (const auto& t : r.truth) {
    const auto it = truth.find(t.sample.header.tick);
    if (it == truth.end() || t.log_time_ns < it->second->log_time_ns) {
      truth[t.sample.header.tick] = &t;
    }
  }
  std::uint64_t out = kNever;
  for (const auto& e : r.estimates) {
    const auto t = truth.find(e.sample.header.tick);
    if (t != truth.end() && t->second->sample.header.sim_time_s > after_sim_s &&
        physics::angle_between(t->second->sample.q_BN, e.sample.q_BN) * kDegPerRad < kConvergedDeg) {
      out = std::min(out, std::max(e.log_time_ns, t->second->log_time_ns));
    }
  }
  return out;
}

/// The Event of the fault's return, the first published after t_inj (kill, pause: S restarted or
/// resumed; network: its healed Event); null if there is none.
const Received<messages::Event>* return_event(const Recording& r, const FaultRecovery& f) {
  const bool network = f.kind == "loss" || f.kind == "partition";
  const Received<messages::Event>* out = nullptr;
  for (const auto& e : r.events) {
    if (e.publish_time_ns < f.injected_ns || (out && e.publish_time_ns >= out->publish_time_ns)) {
      continue;
    }
    const std::string& text = e.sample.text;
    const bool match =
        network ? from_launcher(e, messages::EventCode::healed) && fault_name_of(text) == f.name
                : (from_launcher(e, messages::EventCode::restarted) && text.starts_with(f.target + " restarted")) ||
                      (from_launcher(e, messages::EventCode::resumed) && text.starts_with(f.target + " resumed"));
    if (match) {
      out = &e;
    }
  }
  return out;
}

void measure(const Recording& r, FaultRecovery& f) {
  const std::optional<messages::ServiceId> service = messages::service_from_name(f.target);
  if (!service) {
    f.skipped = "target '" + f.target + "' is not a service";
    return;
  }
  for (const messages::TopicId topic : messages::published_topics(*service)) {
    if (topic == messages::TopicId::event) {
      continue;
    }
    if (auto o = outage_of(std::string(messages::topic_name(topic)), marks_of(r, topic, f.target), f.injected_ns)) {
      f.streams.push_back(*o);
    }
  }
  double latest = 0.0;
  bool all_back = !f.streams.empty();
  for (const StreamOutage& o : f.streams) {
    all_back = all_back && o.resumed_after_s.has_value();
    latest = std::max(latest, o.resumed_after_s.value_or(0.0));
  }
  if (all_back) {
    f.streams_back_after_s = latest;
  }
  for (const auto& e : r.events) {
    if (from_launcher(e, messages::EventCode::recovered) && e.sample.text.starts_with("fault '" + f.name + "': recovered")) {
      f.launcher_recovered_after_s = seconds(f.injected_ns, e.publish_time_ns);
      break;
    }
  }
  const Received<messages::Event>* back = return_event(r, f);
  if (!back) {
    return;
  }
  const std::uint64_t t_back = back->publish_time_ns;
  f.back_after_s = seconds(f.injected_ns, t_back);
  f.back_sim_s = back->sample.header.sim_time_s;
  std::uint64_t t = std::max(first_received_after(r.truth, t_back), first_received_after(r.estimates, t_back));
  if (f.target == "estimator" || f.target == "sensors") {
    t = std::max(t, first_good_estimate(r, *f.back_sim_s));
  }
  if (f.kind == "loss" || f.kind == "partition") {
    for (const StreamOutage& o : f.streams) {
      std::uint64_t stream_back = kNever;
      for (const StreamMark& m : marks_of(r, *messages::topic_from_name(o.topic), f.target)) {
        if (m.log_time_ns > t_back) {
          stream_back = std::min(stream_back, m.log_time_ns);
        }
      }
      t = std::max(t, stream_back);
    }
  }
  if (t != kNever) {
    f.recovered_after_s = seconds(f.injected_ns, t);
  }
}

}  // namespace

std::optional<std::string> fault_name_of(const std::string& text) {
  static const std::string kPrefix = "fault '";
  if (!text.starts_with(kPrefix)) {
    return std::nullopt;
  }
  const std::size_t end = text.find('\'', kPrefix.size());
  if (end == std::string::npos) {
    return std::nullopt;
  }
  return text.substr(kPrefix.size(), end - kPrefix.size());
}

std::vector<FaultRecovery> fault_recoveries(const Recording& r) {
  std::vector<FaultRecovery> out;
  for (const auto& e : r.events) {
    if (!from_launcher(e, messages::EventCode::injected)) {
      continue;
    }
    const std::optional<std::string> name = fault_name_of(e.sample.text);
    const std::string head = name ? "fault '" + *name + "': " : "";
    FaultRecovery f;
    f.name = name.value_or("");
    f.injected_tick = e.sample.header.tick;
    f.injected_sim_s = e.sample.header.sim_time_s;
    f.injected_ns = e.publish_time_ns;
    if (!name || !e.sample.text.starts_with(head)) {
      f.skipped = "unrecognised injection text";
    } else {
      parse_injection(e.sample.text.substr(head.size()), f);
    }
    if (f.skipped.empty()) {
      measure(r, f);
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace qvsim::report
