#pragma once
// Shared by the fault tests of tests/launch (restart_policy, fault_injector, fault_metrics): the
// demo scenario with faults of a test's own, a test clock, a FaultSink that records what the
// injector does, and an ObservedRun with synthetic series.
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/sim_scenario.hpp"
#include "launch/demo_scenario.hpp"
#include "launch/fault_injector.hpp"
#include "launch/fault_metrics.hpp"

namespace qvsim::launch::fault_testing {

using Clock = std::chrono::steady_clock;

/// An arbitrary origin for the tests' wall clock.
inline const Clock::time_point kT0 = Clock::time_point{} + std::chrono::hours(1);

inline Clock::time_point at(double seconds_after_t0) {
  return kT0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds_after_t0));
}

inline double since_t0(Clock::time_point t) { return std::chrono::duration<double>(t - kT0).count(); }

inline void replace_once(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t pos = text.find(from);
  ASSERT_NE(pos, std::string::npos) << from;
  text.replace(pos, from.size(), to);
}

/// scenarios/demo.yaml (tick 0.01 s, sensors every 1 s, lockstep) with `faults_yaml` (the lines
/// under `faults:`, indented) and, for `lockstep = false`, real time at 1×; `extra` appended.
inline core::SimScenario scenario_with(const std::string& faults_yaml, bool lockstep = false,
                                       const std::string& extra = "") {
  std::string yaml(demo_scenario_text());
  if (!lockstep) {
    replace_once(yaml, "lockstep: true", "lockstep: false");
    replace_once(yaml, "real_time_factor: 0 ", "real_time_factor: 1 ");
  }
  replace_once(yaml, "lockstep_timeout_s: 10", "lockstep_timeout_s: 30");  // room for the tests' outages
  if (!faults_yaml.empty()) {
    yaml += "faults:\n" + faults_yaml;
  }
  yaml += extra;
  return core::parse_sim_scenario(yaml, "test.yaml");
}

/// A FaultSink that records every action as one line ("kill estimator", "send 1 delay ...",
/// "event 100 fault '...' ...") on a clock the test sets.
class RecordingSink final : public FaultSink {
 public:
  Clock::time_point clock = kT0;
  MonitorProgress run;             ///< last_tick: none until the test starts the run
  std::set<std::string> stopped;   ///< services whose process does not run
  bool matched = true;             ///< the services' fault listeners
  bool send_ok = true;
  std::set<std::uint64_t> failing_rules;  ///< network fault ids whose nft call throws
  std::map<std::uint64_t, std::int64_t> dropped;
  std::vector<std::string> actions;
  std::vector<messages::FaultCommand> sent;
  std::vector<std::pair<messages::EventCode, std::string>> events;
  std::vector<Clock::time_point> event_stamps;  ///< the `at` of each event
  /// How long each action on a process or on nftables takes (the clock moves on by it): a
  /// loaded machine's SIGKILL or nft call.
  Clock::duration action_time{};
  std::vector<std::size_t> injected_faults;
  std::vector<std::size_t> kills;  ///< the fault index of each kill

  Clock::time_point now() override { return clock; }
  MonitorProgress progress() override { return run; }
  bool running(const std::string& service) override { return stopped.count(service) == 0; }
  void injected(std::size_t index, const FaultRecord& record) override {
    injected_faults.push_back(index);
    actions.push_back("injected " + record.spec.name);
  }
  Clock::time_point kill(const std::string& service, std::size_t index, std::optional<double>) override {
    kills.push_back(index);
    actions.push_back("kill " + service);
    clock += action_time;
    return clock;
  }
  void pause(const std::string& service) override {
    actions.push_back("pause " + service);
    clock += action_time;
  }
  void resume(const std::string& service) override {
    actions.push_back("resume " + service);
    clock += action_time;
  }
  bool listeners_matched() override { return matched; }
  bool send(const messages::FaultCommand& c) override {
    sent.push_back(c);
    actions.push_back(fmt::format("send {} {}", c.fault_id, messages::fault_kind_name(c.kind)));
    return send_ok;
  }
  void add_loss(std::uint64_t id, const std::string& host, const std::string& peer_host, double p) override {
    if (failing_rules.count(id) != 0) {
      throw std::runtime_error("nft: no such namespace");
    }
    actions.push_back(fmt::format("loss {} {} {} {}", id, host, peer_host, p));
    clock += action_time;
  }
  void add_partition(std::uint64_t id, const std::string& host) override {
    if (failing_rules.count(id) != 0) {
      throw std::runtime_error("nft: no such namespace");
    }
    actions.push_back(fmt::format("partition {} {}", id, host));
    clock += action_time;
  }
  void remove(std::uint64_t id) override {
    actions.push_back(fmt::format("remove {}", id));
    clock += action_time;
  }
  std::int64_t dropped_packets(std::uint64_t id) override { return dropped.count(id) ? dropped.at(id) : -1; }
  void publish(messages::EventKind, messages::EventCode code, const std::string& text, Clock::time_point at) override {
    events.emplace_back(code, text);
    event_stamps.push_back(at);
    actions.push_back(fmt::format("event {} {}", static_cast<std::uint32_t>(code), text));
  }
  void log(const std::string& text) override { logs.push_back(text); }
  void release_hold(std::uint64_t tick) override { actions.push_back(fmt::format("release {}", tick)); }

  std::vector<std::string> logs;

  /// The actions that start with `prefix`, in order.
  std::vector<std::string> only(const std::string& prefix) const {
    std::vector<std::string> out;
    for (const std::string& a : actions) {
      if (a.rfind(prefix, 0) == 0) {
        out.push_back(a);
      }
    }
    return out;
  }
};

/// kT0 + `ms` milliseconds: the metrics tests keep every time on whole milliseconds, and a sim
/// time of ms / 1000 s (real time at 1×), so that comparisons are exact.
inline Clock::time_point at_ms(long ms) { return kT0 + std::chrono::milliseconds(ms); }
inline double sim_of_ms(long ms) { return static_cast<double>(ms) / 1000.0; }

/// Synthetic series for fault_metrics, seen as of `now_ms` (what has arrived by then; series with
/// sim times up to now_ms / 1000 s): the tests give the whole run at once and move the clock.
class SyntheticRun final : public ObservedRun {
 public:
  long now_ms = 0;
  std::deque<Clock::time_point> truth;
  std::deque<Clock::time_point> estimates;
  std::map<std::string, std::deque<Clock::time_point>> status;
  std::vector<MonitorEvent> events;
  std::vector<std::pair<double, double>> errors;  ///< (sim time, deg)
  std::vector<std::pair<double, double>> sigmas;  ///< (sim time, deg)
  bus::ReaderStats stats;

  std::deque<Clock::time_point> truth_arrivals() const override { return seen(truth); }
  std::deque<Clock::time_point> estimate_arrivals() const override { return seen(estimates); }
  std::deque<Clock::time_point> status_arrivals(const std::string& source) const override {
    return status.count(source) ? seen(status.at(source)) : std::deque<Clock::time_point>{};
  }
  std::vector<MonitorEvent> service_events() const override {
    std::vector<MonitorEvent> out;
    for (const MonitorEvent& e : events) {
      if (e.received <= at_ms(now_ms)) {
        out.push_back(e);
      }
    }
    return out;
  }
  std::vector<std::pair<double, double>> attitude_errors() const override { return seen(errors); }
  std::vector<std::pair<double, double>> attitude_sigmas() const override { return seen(sigmas); }
  bus::ReaderStats status_stats() const override { return stats; }

  /// Arrivals every `period_ms` in [from_ms, to_ms).
  static void add(std::deque<Clock::time_point>& out, long from_ms, long to_ms, long period_ms) {
    for (long t = from_ms; t < to_ms; t += period_ms) {
      out.push_back(at_ms(t));
    }
  }
  /// Samples every `period_ms` in [from_ms, to_ms) of value(t_ms).
  template <class F>
  static void add(std::vector<std::pair<double, double>>& out, long from_ms, long to_ms, long period_ms, F value) {
    for (long t = from_ms; t < to_ms; t += period_ms) {
      out.emplace_back(sim_of_ms(t), value(t));
    }
  }

 private:
  std::deque<Clock::time_point> seen(const std::deque<Clock::time_point>& all) const {
    std::deque<Clock::time_point> out;
    for (const Clock::time_point t : all) {
      if (t <= at_ms(now_ms)) {
        out.push_back(t);
      }
    }
    return out;
  }
  std::vector<std::pair<double, double>> seen(const std::vector<std::pair<double, double>>& all) const {
    std::vector<std::pair<double, double>> out;
    for (const auto& s : all) {
      if (s.first <= sim_of_ms(now_ms)) {
        out.push_back(s);
      }
    }
    return out;
  }
};

}  // namespace qvsim::launch::fault_testing
