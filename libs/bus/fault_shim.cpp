#include "bus/fault_shim.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace qvsim::bus {
namespace {

using messages::FaultKind;

double uniform(std::mt19937_64& rng) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng); }

void run_all(const std::vector<FaultShim::Send>& sends, bool& ok) {
  for (const FaultShim::Send& s : sends) {
    ok = s() && ok;
  }
}

}  // namespace

FaultShim::~FaultShim() {
  if (timer_.joinable()) {
    timer_.request_stop();
    wake_.notify_all();
    timer_.join();
  }
  for (const auto& [due, q] : queue_) {
    ++slots_[index_of(q.topic)].stats.discarded;
    ++by_fault_[q.fault_id].discarded;
  }
}

void FaultShim::set(TopicId topic, const TopicFault& fault) {
  if (!messages::is_topic_fault(fault.kind)) {
    throw std::invalid_argument(std::string("fault shim: '") + messages::fault_kind_name(fault.kind) +
                                "' is not a topic fault");
  }
  const double max = fault.kind == FaultKind::delay ? messages::kMaxFaultDelay_s : 1.0;
  if (!std::isfinite(fault.magnitude) || fault.magnitude < 0.0 || fault.magnitude > max) {
    throw std::invalid_argument("fault shim: magnitude " + std::to_string(fault.magnitude) + " outside [0, " +
                                std::to_string(max) + "]");
  }
  std::vector<Send> now;
  {
    const std::lock_guard lock(mutex_);
    Slot& slot = slots_[index_of(topic)];
    for (std::size_t i = 0; i < slot.faults.size(); ++i) {
      if (slot.faults[i].fault.fault_id == fault.fault_id) {
        end_locked(slot, i, topic, FaultTransition::What::cleared, now);
        break;
      }
    }
    Armed armed;
    armed.fault = fault;
    if (fault.start_tick != 0) {
      armed.start = fault.start_tick;
    }
    armed.rng.seed(fault.seed);
    slot.faults.push_back(std::move(armed));
    by_fault_.try_emplace(fault.fault_id);
    ensure_timer_locked();
    update_mask_locked();
  }
  bool ok = true;
  run_all(now, ok);
}

bool FaultShim::clear(TopicId topic, std::optional<std::uint64_t> fault_id) {
  std::vector<Send> now;
  bool any = false;
  {
    const std::lock_guard lock(mutex_);
    Slot& slot = slots_[index_of(topic)];
    for (std::size_t i = slot.faults.size(); i-- > 0;) {
      if (!fault_id || slot.faults[i].fault.fault_id == *fault_id) {
        end_locked(slot, i, topic, FaultTransition::What::cleared, now);
        any = true;
      }
    }
    update_mask_locked();
  }
  bool ok = true;
  run_all(now, ok);
  return any;
}

void FaultShim::end_locked(Slot& slot, std::size_t i, TopicId topic, FaultTransition::What what,
                           std::vector<Send>& now) {
  if (slot.held) {
    now.push_back(std::move(*slot.held));
    slot.held.reset();
  }
  transitions_.push_back(FaultTransition{topic, slot.faults[i].fault, what, slot.last_tick});
  slot.faults.erase(slot.faults.begin() + static_cast<std::ptrdiff_t>(i));
}

void FaultShim::update_mask_locked() {
  std::uint32_t mask = 0;
  for (const TopicId t : kAllTopics) {
    if (!slots_[index_of(t)].faults.empty()) {
      mask |= 1U << index_of(t);
    }
  }
  mask_.store(mask, std::memory_order_relaxed);
}

void FaultShim::ensure_timer_locked() {
  if (!timer_.joinable()) {
    timer_ = std::jthread([this](std::stop_token stop) { timer_loop(stop); });
  }
}

bool FaultShim::route(TopicId topic, std::uint64_t tick, const Send& send) {
  std::vector<Send> now;
  {
    const std::lock_guard lock(mutex_);
    Slot& slot = slots_[index_of(topic)];
    slot.last_tick = tick;
    // Resolve "from now" starts; end the faults whose window this sample is past.
    for (std::size_t i = slot.faults.size(); i-- > 0;) {
      Armed& a = slot.faults[i];
      if (!a.start) {
        a.start = tick;
      }
      if (a.fault.duration_ticks != 0 && tick >= *a.start + a.fault.duration_ticks) {
        end_locked(slot, i, topic, FaultTransition::What::expired, now);
      }
    }
    update_mask_locked();
    const auto hit = std::find_if(slot.faults.begin(), slot.faults.end(), [&](const Armed& a) { return *a.start <= tick; });
    if (!slot.faults.empty()) {
      ++slot.stats.routed;
    }
    if (hit == slot.faults.end()) {
      now.push_back(send);  // none has begun (or all were cleared since the caller looked)
    } else {
      Armed& a = *hit;
      const TopicFault& f = a.fault;
      TopicFaultStats& per_fault = by_fault_[f.fault_id];
      ++per_fault.routed;
      if (!a.active) {
        a.active = true;
        transitions_.push_back(FaultTransition{topic, f, FaultTransition::What::activated, tick});
      }
      const double u = uniform(a.rng);
      const auto count = [&](std::uint64_t TopicFaultStats::*member) {
        ++(slot.stats.*member);
        ++(per_fault.*member);
      };
      switch (f.kind) {
        case FaultKind::drop:
          if (u < f.magnitude) {
            count(&TopicFaultStats::dropped);
          } else {
            now.push_back(send);
          }
          break;
        case FaultKind::duplicate:
          now.push_back(send);
          if (u < f.magnitude) {
            count(&TopicFaultStats::duplicated);
            now.push_back(send);
          }
          break;
        case FaultKind::reorder:
          if (slot.held) {
            now.push_back(send);
            now.push_back(std::move(*slot.held));
            slot.held.reset();
            count(&TopicFaultStats::reordered);
          } else if (u < f.magnitude) {
            slot.held = send;
            slot.held_since = Clock::now();
            ++wakes_;
            wake_.notify_all();
          } else {
            now.push_back(send);
          }
          break;
        case FaultKind::delay: {
          count(&TopicFaultStats::delayed);
          const Clock::time_point due = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                           std::chrono::duration<double>(f.magnitude));
          queue_.emplace(due, Queued{due, topic, f.fault_id, send});
          ++wakes_;
          wake_.notify_all();
          break;
        }
        default:
          now.push_back(send);
          break;
      }
    }
  }
  bool ok = true;
  run_all(now, ok);
  return ok;
}

void FaultShim::timer_loop(std::stop_token stop) {
  std::unique_lock lock(mutex_);
  while (!stop.stop_requested()) {
    Clock::time_point next = Clock::time_point::max();
    if (!queue_.empty()) {
      next = queue_.begin()->first;
    }
    for (const Slot& s : slots_) {
      if (s.held) {
        next = std::min(next, s.held_since + kReorderHold);
      }
    }
    if (next > Clock::now()) {
      const std::uint64_t seen = wakes_;
      const auto woken = [&] { return wakes_ != seen; };
      if (next == Clock::time_point::max()) {
        wake_.wait(lock, stop, woken);
      } else {
        wake_.wait_until(lock, stop, next, woken);
      }
      continue;
    }
    std::vector<Send> due;
    const Clock::time_point now = Clock::now();
    while (!queue_.empty() && queue_.begin()->first <= now) {
      due.push_back(std::move(queue_.begin()->second.send));
      queue_.erase(queue_.begin());
    }
    for (Slot& s : slots_) {
      if (s.held && s.held_since + kReorderHold <= now) {
        due.push_back(std::move(*s.held));
        s.held.reset();
      }
    }
    lock.unlock();
    bool ok = true;
    run_all(due, ok);  // outside the lock: a reliable write may block
    lock.lock();
  }
}

std::vector<TopicFault> FaultShim::faults(TopicId topic) const {
  const std::lock_guard lock(mutex_);
  std::vector<TopicFault> out;
  for (const Armed& a : slots_[index_of(topic)].faults) {
    out.push_back(a.fault);
  }
  return out;
}

TopicFaultStats FaultShim::fault_stats(std::uint64_t fault_id) const {
  const std::lock_guard lock(mutex_);
  const auto it = by_fault_.find(fault_id);
  return it == by_fault_.end() ? TopicFaultStats{} : it->second;
}

TopicFaultStats FaultShim::stats(TopicId topic) const {
  const std::lock_guard lock(mutex_);
  return slots_[index_of(topic)].stats;
}

std::vector<FaultTransition> FaultShim::take_transitions() {
  const std::lock_guard lock(mutex_);
  std::vector<FaultTransition> out;
  out.swap(transitions_);
  return out;
}

}  // namespace qvsim::bus
