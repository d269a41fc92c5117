#include "launch/supervision.hpp"

#include <ctime>

#include <fmt/format.h>

#include "messages/topology.hpp"
#include "process/child_process.hpp"

namespace qvsim::launch {
namespace {

using Clock = std::chrono::steady_clock;

int wait_signal(const sigset_t& set, std::chrono::milliseconds timeout) {
  const timespec ts{static_cast<time_t>(timeout.count() / 1000), static_cast<long>(timeout.count() % 1000) * 1'000'000};
  const int sig = sigtimedwait(&set, nullptr, &ts);
  return sig > 0 ? sig : 0;
}

/// Adds the CPU time of the slot's runner, which has just ended, to the slot's.
void add_cpu(ServiceSlot& slot) {
  if (const std::optional<double> cpu = slot.runner->cpu_s()) {
    slot.cpu_s = slot.cpu_s.value_or(0.0) + *cpu;
  }
}

}  // namespace

SupervisionResult supervise(std::vector<ServiceSlot>& slots, const sigset_t& signals, const SupervisionLimits& limits,
                            const SupervisionHooks& hooks) {
  FaultSupervisor* const faults = hooks.faults;
  SupervisionResult result;
  result.exit_codes.assign(slots.size(), -1);
  const auto pending = [&](const ServiceSlot& slot) { return faults != nullptr && faults->pending(slot); };
  // Which runner of each slot has had its end dealt with: restarts + 1 (0: none yet).
  std::vector<std::uint32_t> handled(slots.size(), 0);
  const Clock::time_point start = Clock::now();
  Clock::time_point last_progress = start;
  std::optional<Clock::time_point> dynamics_done;
  bool stopping = false;
  const auto stop_all = [&](const std::string& why) {
    process::print_line("[qvsim run] " + why + ": stopping the services");
    if (faults != nullptr) {
      faults->heal_all();  // a partitioned service could not hear its peers say goodbye
    }
    for (ServiceSlot& slot : slots) {
      slot.runner->request_stop();
    }
    stopping = true;
  };
  while (true) {
    bool all_done = true;
    for (std::size_t i = 0; i < slots.size(); ++i) {
      ServiceSlot& slot = slots[i];
      if (handled[i] == slot.restarts + 1) {
        all_done = all_done && !pending(slot);
        continue;
      }
      const std::optional<int> code = slot.runner->poll();
      if (!code) {
        all_done = false;
        continue;
      }
      handled[i] = slot.restarts + 1;
      result.exit_codes[i] = *code;
      add_cpu(slot);
      process::print_line(fmt::format("[qvsim run] {} exited with code {}", slot.name, *code));
      const bool dealt_with = faults != nullptr && !stopping && faults->on_exit(slot, *code, dynamics_done.has_value());
      if (pending(slot)) {
        all_done = false;
        continue;
      }
      if (slot.name == messages::service_name(messages::ServiceId::dynamics)) {
        dynamics_done = Clock::now();
      }
      if (*code != 0 && !stopping && !dealt_with) {
        stop_all(slot.name + " failed");
      }
    }
    if (all_done) {
      break;
    }
    if (stopping) {
      // Bounded: a process left after the grace period gets SIGKILL.
      for (std::size_t i = 0; i < slots.size(); ++i) {
        if (!slots[i].runner->poll()) {
          result.exit_codes[i] = slots[i].runner->finish(limits.stop_grace);
          add_cpu(slots[i]);
          process::print_line(fmt::format("[qvsim run] {} exited with code {}", slots[i].name, result.exit_codes[i]));
        }
      }
      break;
    }
    if (faults != nullptr) {
      faults->step(slots, dynamics_done.has_value());
    }
    if (const int sig = wait_signal(signals, limits.poll); sig != 0) {
      result.stopped = true;
      stop_all(sig == SIGINT ? "SIGINT" : "SIGTERM");
      continue;
    }
    const Clock::time_point now = Clock::now();
    if (limits.timeout_s && now - start > std::chrono::duration<double>(*limits.timeout_s)) {
      result.stopped = true;
      stop_all("--timeout passed");
      continue;
    }
    if (dynamics_done && now - *dynamics_done > limits.end_grace) {
      std::string running;
      for (const ServiceSlot& slot : slots) {
        if (!slot.runner->poll()) {
          running += (running.empty() ? "" : ", ") + slot.name;
        }
      }
      stop_all(fmt::format("the run is over {:.0f} s ago but {} still running",
                           std::chrono::duration<double>(limits.end_grace).count(), running));
      continue;
    }
    if (now - last_progress >= std::chrono::seconds(1)) {
      if (hooks.progress) {
        hooks.progress();
      }
      last_progress = now;
      for (const ServiceSlot& slot : slots) {
        if (const std::optional<pid_t> pid = slot.runner->pid(); pid && hooks.resources) {
          hooks.resources->sample(slot.name, *pid, now);
        }
      }
      for (const auto& [name, pid] : hooks.extra_pids) {
        if (hooks.resources) {
          hooks.resources->sample(name, pid, now);
        }
      }
    }
  }
  if (faults != nullptr) {
    faults->heal_all();  // network faults never outlive the run (a throw unwinds through NetFaults too)
  }
  return result;
}

}  // namespace qvsim::launch
