#include "launch/fault_injector.hpp"

#include <cmath>
#include <exception>

#include <fmt/format.h>

#include "messages/topology.hpp"

namespace qvsim::launch {
namespace {

using core::FaultSpec;
using Clock = std::chrono::steady_clock;

bool is_service(const std::string& name) { return messages::service_from_name(name).has_value(); }

/// `s` seconds after `t`; no end (max) for a duration of 0 or less: until cleared or the run ends.
Clock::time_point after(Clock::time_point t, double s) {
  if (s <= 0.0 || !std::isfinite(s)) {
    return Clock::time_point::max();
  }
  return t + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double seconds_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

}  // namespace

FaultInjector::FaultInjector(const core::SimScenario& scenario, const Deployment* deployment)
    : tick_s_(scenario.dynamics.tick_s), deployment_(deployment) {
  for (std::size_t i = 0; i < scenario.faults.size(); ++i) {
    FaultRecord f;
    f.spec = scenario.faults[i];
    f.hold_tick = core::lockstep_fault_tick(scenario, f.spec);
    f.fault_id = i + 1;
    faults_.push_back(f);
  }
}

void FaultInjector::step(Clock::time_point now, double sim_s, bool run_over,
                         const std::vector<messages::FaultCommand>& commands, const std::set<std::uint64_t>& holds,
                         FaultSink& sink) {
  if (!run_over) {
    take_commands(commands, sink);
    arm_topic_faults(sink);
    for (const std::uint64_t k : holds) {
      for (std::size_t i = 0; i < faults_.size(); ++i) {
        if (!faults_[i].injected && faults_[i].hold_tick == k) {
          inject(i, sink, core::tick_time(k, tick_s_));
        }
      }
      sink.release_hold(k);  // also a hold whose faults are done: a restarted dynamics asks again
    }
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      // Lockstep kills and pauses wait for the dynamics' hold at their tick (above).
      if (!faults_[i].injected && !faults_[i].hold_tick && sim_s >= faults_[i].spec.at_s) {
        inject(i, sink);
      }
    }
  }
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].heal_due && (*faults_[i].heal_due <= now || run_over)) {
      heal(i, sink);
    }
  }
  for (FaultRecord& f : faults_) {
    // At the end of the run a paused service is resumed at once (so that it can end).
    if (f.resume_due && (*f.resume_due <= now || run_over)) {
      f.resume_due.reset();
      sink.resume(f.spec.target);
      f.back_at = sink.now();
      f.back_sim_s = sink.progress().sim_time_s;
      sink.publish(messages::EventKind::resumed, messages::EventCode::resumed, f.spec.target + " resumed (SIGCONT)",
                   *f.back_at);
    }
  }
}

void FaultInjector::heal_all(FaultSink& sink) {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].heal_due) {
      heal(i, sink);
    }
  }
}

void FaultInjector::service_back(std::size_t index, Clock::time_point at, double sim_s) {
  faults_.at(index).back_at = at;
  faults_.at(index).back_sim_s = sim_s;
}

void FaultInjector::service_lost(std::size_t index) { faults_.at(index).lost = true; }

bool FaultInjector::paused(const std::string& service) const {
  for (const FaultRecord& f : faults_) {
    if (f.resume_due && f.spec.target == service) {
      return true;
    }
  }
  return false;
}

void FaultInjector::inject(std::size_t index, FaultSink& sink, std::optional<double> at_sim_s) {
  FaultRecord& f = faults_[index];
  f.injected = true;
  f.injected_at = sink.now();
  f.injected_sim_s = at_sim_s.value_or(sink.progress().sim_time_s);
  sink.injected(index, f);
  if (messages::is_topic_fault(f.spec.type)) {
    arm_topic_faults(sink);
    sink.publish(messages::EventKind::fault, messages::EventCode::injected,
                 fmt::format("fault '{}': {} on {} {} from sim {:.2f} s for {} s of sim time ({}; applied by {}'s "
                             "shim by sample tick)",
                             f.spec.name, messages::fault_kind_name(f.spec.type), f.spec.target, f.spec.topic, f.spec.at_s,
                             f.spec.duration_s,
                             f.spec.type == messages::FaultKind::delay ? fmt::format("{} s", f.spec.delay_s)
                                                                   : fmt::format("p = {}", f.spec.probability),
                             f.spec.target),
                 f.injected_at);
    return;
  }
  if (messages::is_network_fault(f.spec.type)) {
    inject_network(index, sink);
    return;
  }
  if (!sink.running(f.spec.target)) {
    sink.publish(messages::EventKind::fault, messages::EventCode::injected,
                 fmt::format("fault '{}': {} {} skipped: not running", f.spec.name, messages::fault_kind_name(f.spec.type),
                             f.spec.target),
                 f.injected_at);
    f.lost = true;
    return;
  }
  // A kill or pause begins once its signal is sent: a sample the service published between the
  // decision and the signal is still a sample of before (under ASan + UBSan load, an estimate 4 ms
  // after a reading taken before the SIGKILL counted as "published again").
  if (f.spec.type == messages::FaultKind::kill) {
    f.injected_at = sink.kill(f.spec.target, index, f.spec.restart_after_s);
    sink.publish(messages::EventKind::fault, messages::EventCode::injected,
                 fmt::format("fault '{}': kill (SIGKILL) {} at sim {:.2f} s{}", f.spec.name, f.spec.target,
                             f.injected_sim_s,
                             f.spec.restart_after_s ? fmt::format(", restart after {} s", *f.spec.restart_after_s)
                                                    : ""),
                 f.injected_at);
  } else {
    sink.pause(f.spec.target);
    f.injected_at = sink.now();
    f.resume_due = after(f.injected_at, f.spec.duration_s);
    sink.publish(messages::EventKind::fault, messages::EventCode::injected,
                 fmt::format("fault '{}': pause (SIGSTOP) {} at sim {:.2f} s {}", f.spec.name, f.spec.target,
                             f.injected_sim_s,
                             f.spec.duration_s > 0.0 ? fmt::format("for {} s", f.spec.duration_s) : "until cleared"),
                 f.injected_at);
  }
}

void FaultInjector::inject_network(std::size_t index, FaultSink& sink) {
  FaultRecord& f = faults_[index];
  const auto skip = [&](const std::string& why) {
    f.skipped = why;
    sink.publish(messages::EventKind::info, messages::EventCode::skipped,
                 fmt::format("fault '{}': {} skipped: {}", f.spec.name, messages::fault_kind_name(f.spec.type), why),
                 sink.now());
  };
  if (!deployment_) {
    skip("no --deployment (network faults need emulated hosts: qvsim hosts up 3, qvsim run --deployment FILE)");
    return;
  }
  const std::string host = deployment_->services.at(f.spec.target).host;
  const std::uint64_t id = index + 1;
  try {
    if (f.spec.type == messages::FaultKind::loss) {
      const std::string peer_host = deployment_->services.at(f.spec.peer).host;
      if (peer_host == host) {
        skip(fmt::format("{} and {} share host {}", f.spec.target, f.spec.peer, host));
        return;
      }
      sink.add_loss(id, host, peer_host, f.spec.probability);
      f.injected_at = sink.now();  // the fault starts when its rules are in (nft: tens of ms a call)
      sink.publish(messages::EventKind::fault, messages::EventCode::injected,
                   fmt::format("fault '{}': {:.0f}% packet loss between {} ({}) and {} ({}) at sim {:.2f} s for {} s",
                               f.spec.name, 100.0 * f.spec.probability, host, f.spec.target, peer_host, f.spec.peer,
                               f.injected_sim_s, f.spec.duration_s),
                   f.injected_at);
    } else {
      if (host == deployment_->launcher_host) {
        skip(fmt::format("{} is the launcher's host (the launcher would be cut off from the run)", host));
        return;
      }
      sink.add_partition(id, host);
      f.injected_at = sink.now();
      sink.publish(messages::EventKind::fault, messages::EventCode::injected,
                   fmt::format("fault '{}': partition of host {} ({}) at sim {:.2f} s for {} s", f.spec.name, host,
                               f.spec.target, f.injected_sim_s, f.spec.duration_s),
                   f.injected_at);
    }
  } catch (const std::exception& e) {
    skip(e.what());
    sink.remove(id);
    return;
  }
  // The watchdog measures silences from injected_at, when the rules were in.
  f.heal_due = after(f.injected_at, f.spec.duration_s);
}

void FaultInjector::heal(std::size_t index, FaultSink& sink) {
  FaultRecord& f = faults_[index];
  f.heal_due.reset();
  f.dropped_packets = sink.dropped_packets(index + 1);
  try {
    sink.remove(index + 1);
  } catch (const std::exception& e) {
    sink.log(std::string("warning: ") + e.what());
  }
  f.back_at = sink.now();
  f.back_sim_s = sink.progress().sim_time_s;
  sink.publish(messages::EventKind::resumed, messages::EventCode::healed,
               fmt::format("fault '{}': {} removed after {:.2f} s ({} packets dropped)", f.spec.name,
                           messages::fault_kind_name(f.spec.type), seconds_between(f.injected_at, *f.back_at), f.dropped_packets),
               *f.back_at);
}

messages::FaultCommand FaultInjector::topic_command(const FaultRecord& f, double tick_s, std::uint64_t tick,
                                                    double sim_s) {
  messages::FaultCommand c;
  c.header.tick = tick;
  c.header.sim_time_s = sim_s;
  c.fault_id = f.fault_id;
  c.target = f.spec.target;
  c.topic = f.spec.topic;
  c.kind = f.spec.type;
  if (f.spec.type == messages::FaultKind::delay) {
    c.delay_s = f.spec.delay_s;
  } else {
    c.probability = f.spec.probability;
  }
  c.start_tick = core::ticks_per(f.spec.at_s, tick_s);
  c.duration_ticks = core::ticks_per(f.spec.duration_s, tick_s);
  if (c.start_tick == 0) {
    c.start_tick = 1;  // 0 would mean "from the first sample after arrival"; tick 0 has passed
  }
  return c;
}

void FaultInjector::arm_topic_faults(FaultSink& sink) {
  const MonitorProgress p = sink.progress();
  if (!p.last_tick || !sink.listeners_matched()) {
    return;  // not started yet: the services' listeners may not be matched
  }
  for (FaultRecord& f : faults_) {
    if (f.armed || f.runtime || !messages::is_topic_fault(f.spec.type)) {
      continue;
    }
    const messages::FaultCommand c = topic_command(f, tick_s_, *p.last_tick, p.sim_time_s);
    f.armed = sink.send(c);
    sink.log(fmt::format("fault '{}': FaultCommand {} for {} {} ticks [{}, {}){}", f.spec.name, f.fault_id,
                         f.spec.target, f.spec.topic, c.start_tick, c.start_tick + c.duration_ticks,
                         f.armed ? "" : " NOT published"));
  }
}

std::optional<FaultRecord> FaultInjector::runtime_fault(const messages::FaultCommand& c, double sim_s, double tick_s) {
  FaultRecord f;
  f.runtime = true;
  f.fault_id = c.fault_id;
  f.spec.name = fmt::format("runtime-{}-{}", c.fault_id, messages::fault_kind_name(c.kind));
  f.spec.target = c.target;
  f.spec.at_s = sim_s;
  const double duration_s = core::tick_time(c.duration_ticks, tick_s);  // wall clock, as in the scenario
  bool ok = is_service(c.target);
  switch (c.kind) {
    case messages::FaultKind::kill:
      f.spec.type = messages::FaultKind::kill;
      if (c.restart_after_s > 0.0) {
        f.spec.restart_after_s = c.restart_after_s;
      }
      break;
    case messages::FaultKind::pause:
      f.spec.type = messages::FaultKind::pause;
      f.spec.duration_s = duration_s;
      break;
    case messages::FaultKind::loss:
      f.spec.type = messages::FaultKind::loss;
      f.spec.peer = c.peer;
      f.spec.probability = c.probability;
      f.spec.duration_s = duration_s;
      ok = ok && is_service(c.peer) && c.peer != c.target;
      break;
    case messages::FaultKind::partition:
      f.spec.type = messages::FaultKind::partition;
      f.spec.duration_s = duration_s;
      break;
    default:
      ok = false;
      break;
  }
  if (!ok) {
    return std::nullopt;
  }
  return f;
}

void FaultInjector::take_commands(const std::vector<messages::FaultCommand>& commands, FaultSink& sink) {
  for (const messages::FaultCommand& c : commands) {
    const std::string kind = messages::fault_kind_name(c.kind);
    if (c.kind == messages::FaultKind::clear) {
      for (std::size_t i = 0; i < faults_.size(); ++i) {
        FaultRecord& f = faults_[i];
        const bool match = (c.fault_id == 0 || f.fault_id == c.fault_id) && (c.target == "*" || c.target == f.spec.target);
        if (match && f.heal_due) {
          heal(i, sink);
        }
        if (match && f.resume_due) {
          f.resume_due = sink.now();  // SIGCONT at the next poll
        }
      }
      sink.log(fmt::format("qvsim/fault: clear {} at {} applied", c.fault_id, c.target));
      continue;
    }
    std::optional<FaultRecord> f = runtime_fault(c, sink.progress().sim_time_s, tick_s_);
    if (!f) {
      sink.publish(messages::EventKind::info, messages::EventCode::skipped,
                   fmt::format("qvsim/fault {}: {} for '{}'/'{}' refused (target and peer must be services)",
                               c.fault_id, kind, c.target, c.peer),
                   sink.now());
      continue;
    }
    sink.log(fmt::format("qvsim/fault from {}: {} {} (fault {})", c.header.source, kind, c.target, c.fault_id));
    faults_.push_back(*f);
    inject(faults_.size() - 1, sink);
  }
}

}  // namespace qvsim::launch
