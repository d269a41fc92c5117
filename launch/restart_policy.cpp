#include "launch/restart_policy.hpp"

#include <algorithm>
#include <cmath>

#include "messages/topology.hpp"

namespace qvsim::launch {
namespace {

RestartPolicy::Clock::time_point after(RestartPolicy::Clock::time_point t, double s) {
  return t + std::chrono::duration_cast<RestartPolicy::Clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

RestartPolicy::RestartPolicy(core::SupervisionConfig config) : config_(config) {}

double RestartPolicy::backoff_s(std::uint32_t restarts) const {
  return std::min(config_.backoff_max_s, config_.backoff_s * std::pow(2.0, static_cast<double>(restarts)));
}

void RestartPolicy::expect_kill(const std::string& service, std::size_t fault, std::optional<double> restart_after_s,
                                Clock::time_point killed_at) {
  expected_kills_.push_back(ExpectedKill{service, fault, restart_after_s, killed_at});
}

RestartDecision RestartPolicy::on_exit(const std::string& service, std::uint32_t restarts, int code, bool run_over,
                                       Clock::time_point now) {
  RestartDecision d;
  const auto restart = [&](Clock::time_point due, double delay_s) {
    d.action = RestartDecision::Action::restart;
    d.due = due;
    d.delay_s = delay_s;
    scheduled_.push_back(Scheduled{service, due, d.fault});
    return d;
  };
  const auto kill = std::find_if(expected_kills_.begin(), expected_kills_.end(),
                                 [&](const ExpectedKill& k) { return k.service == service; });
  if (kill != expected_kills_.end()) {
    const ExpectedKill k = *kill;
    expected_kills_.erase(kill);
    d.fault = k.fault;
    if (run_over) {
      d.action = RestartDecision::Action::run_over;
      return d;
    }
    if (k.restart_after_s) {
      const Clock::time_point due = after(k.killed_at, *k.restart_after_s);
      return restart(due, std::chrono::duration<double>(due - now).count());
    }
    if (config_.restart_on_failure && restarts < config_.max_restarts) {
      return restart(after(now, backoff_s(restarts)), backoff_s(restarts));
    }
    d.action = RestartDecision::Action::stay_down;
    return d;
  }
  if (code == 0 || run_over || !config_.restart_on_failure) {
    return d;  // the end of its run, or no restarts wanted: exit
  }
  if (restarts >= config_.max_restarts) {
    d.action = RestartDecision::Action::give_up;
    return d;
  }
  return restart(after(now, backoff_s(restarts)), backoff_s(restarts));
}

bool RestartPolicy::pending(const std::string& service) const {
  return std::any_of(scheduled_.begin(), scheduled_.end(), [&](const Scheduled& s) { return s.service == service; });
}

std::vector<DueRestart> RestartPolicy::take_due(Clock::time_point now, bool run_over) {
  std::vector<DueRestart> due;
  std::erase_if(scheduled_, [&](const Scheduled& s) {
    if (run_over) {
      return true;  // no restarts once the run is over
    }
    if (s.due <= now) {
      due.push_back(DueRestart{s.service, s.fault});
      return true;
    }
    return false;
  });
  return due;
}

RestartArgs RestartPolicy::restart_args(const std::string& service, std::optional<std::uint64_t> fault_hold_tick) {
  RestartArgs args;
  args.resume = messages::service_from_name(service) == messages::ServiceId::dynamics;
  // The dynamics resumes from its checkpoint of the held tick instead of joining there.
  if (!args.resume) {
    args.rejoin_tick = fault_hold_tick;
  }
  return args;
}

}  // namespace qvsim::launch
