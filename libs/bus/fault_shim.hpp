#pragma once
// FaultShim: faults in one participant's publishing path (docs/services.md, "Faults"). The
// kernel here has no netem, so delay, drop, duplicate and reorder of a topic are made in the
// application: Writer<T>::write hands a stamped, validated sample to the shim instead of the
// vendor when a fault is set on its topic. One shim per Bus; every Writer of the bus shares it.
//
// Hot path: with no fault set on the topic, Writer::write costs one relaxed atomic load more
// (engaged()). The mask may lag a set() by a sample or two; nothing relies on it being exact.
//
// A fault acts on the samples whose header.tick lies in [start, start + duration_ticks):
// start = start_tick, or, for start_tick 0, the tick of the first sample routed after set();
// duration_ticks 0 = until clear(). So a fault set ahead of time acts on the same samples in
// every lockstep run. A sample past the window ends the fault (a transition "expired"). A topic
// may hold several faults (distinct fault_id; set() with a known id replaces that one); a sample
// gets the first one, in the order they were set, whose window has begun. Each
// decision draws from the fault's own random stream (std::mt19937_64 seeded with TopicFault::seed,
// which the caller derives from the scenario's seed, the service and the topic), one draw per
// sample routed, so the same samples are hit in every run that writes the same samples.
//   drop       the sample is not sent (probability p); the writer's seq still advances, so a
//              receiver sees a gap;
//   duplicate  the sample is sent twice (probability p), with the same header;
//   reorder    the sample is held back (probability p) and sent right after the next sample of
//              the topic, or after kReorderHold of wall clock if none comes (a lockstep peer
//              waits for the held sample before the next one is written);
//   delay      every sample is sent `magnitude` seconds of wall clock later, by the shim's timer
//              thread, with its header as stamped (a receiver sees it late: a constant delay
//              keeps the order; samples written after the fault ends may overtake queued ones).
// Samples still queued when the shim is destroyed are discarded (counted).
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <stop_token>
#include <thread>
#include <vector>

#include "bus/topics.hpp"
#include "core/json_fields.hpp"

namespace qvsim::bus {

/// One topic fault as the shim applies it (messages::FaultCommand's topic kinds).
struct TopicFault final {
  messages::FaultKind kind = messages::FaultKind::drop;  ///< drop | delay | duplicate | reorder
  double magnitude = 0.0;            ///< probability in [0, 1], or the delay in seconds
  std::uint64_t start_tick = 0;      ///< 0: from the first sample routed
  std::uint64_t duration_ticks = 0;  ///< 0: until cleared
  std::uint64_t fault_id = 0;
  std::uint64_t seed = 0;            ///< the decisions' random stream
};

/// What the shim did to one topic's samples, over every fault set on it.
struct TopicFaultStats final {
  std::uint64_t routed = 0;      ///< samples written while a fault was set
  std::uint64_t dropped = 0;
  std::uint64_t delayed = 0;
  std::uint64_t duplicated = 0;  ///< extra copies sent
  std::uint64_t reordered = 0;   ///< held samples sent behind a later one
  std::uint64_t discarded = 0;   ///< still queued when the shim went away
};

/// The counters as the services' summaries write them (core/json_fields.hpp).
template <core::FieldsOf<TopicFaultStats> S, class Visit>
void fields(S& s, Visit& v) {
  v("routed", s.routed);
  v("dropped", s.dropped);
  v("delayed", s.delayed);
  v("duplicated", s.duplicated);
  v("reordered", s.reordered);
  v("discarded", s.discarded);
}

/// A change of a fault's state, for its owner to announce (services/common/fault_listener.hpp).
struct FaultTransition final {
  enum class What { activated, expired, cleared };
  TopicId topic = TopicId::state;
  TopicFault fault;
  What what = What::activated;
  std::uint64_t tick = 0;  ///< the sample's that caused it (cleared: the last routed)
};

class FaultShim final {
 public:
  using Clock = std::chrono::steady_clock;
  /// Sends one sample to the vendor; false if the vendor refused it.
  using Send = std::function<bool()>;
  /// Longest a reordered sample waits for a later one.
  static constexpr std::chrono::milliseconds kReorderHold = messages::kReorderHold;

  FaultShim() = default;
  ~FaultShim();
  FaultShim(const FaultShim&) = delete;
  FaultShim& operator=(const FaultShim&) = delete;

  /// Adds a fault to `topic` (replacing one of the same fault_id). Throws std::invalid_argument
  /// for a kind that is not a topic fault or a magnitude outside its range.
  void set(TopicId topic, const TopicFault& fault);
  /// Ends the faults of `topic` (only `fault_id`'s if given; a held sample is sent at once);
  /// false if none matched.
  bool clear(TopicId topic, std::optional<std::uint64_t> fault_id = std::nullopt);
  /// A fault is set on `topic` (the hot path: one relaxed load).
  bool engaged(TopicId topic) const {
    return ((mask_.load(std::memory_order_relaxed) >> index_of(topic)) & 1U) != 0;
  }
  /// Applies the topic's fault to one sample of tick `tick`; `send` publishes it (now, later,
  /// twice, or never). Returns false only if a send made here failed.
  bool route(TopicId topic, std::uint64_t tick, const Send& send);

  /// The faults set on `topic`, in the order they were set.
  std::vector<TopicFault> faults(TopicId topic) const;
  /// Over every fault of the topic / of one fault id (zeros if unknown).
  TopicFaultStats stats(TopicId topic) const;
  TopicFaultStats fault_stats(std::uint64_t fault_id) const;
  /// The transitions since the last call, oldest first.
  std::vector<FaultTransition> take_transitions();

 private:
  struct Armed {
    TopicFault fault;
    std::optional<std::uint64_t> start;  // resolved window start
    bool active = false;                 // a sample inside the window has been routed
    std::mt19937_64 rng;
  };
  struct Slot {
    std::vector<Armed> faults;
    std::uint64_t last_tick = 0;
    std::optional<Send> held;            // reorder
    Clock::time_point held_since;
    TopicFaultStats stats;
  };
  struct Queued {
    Clock::time_point due;
    TopicId topic;
    std::uint64_t fault_id;
    Send send;
  };

  /// Removes slot.faults[i], announcing `what`; a held sample goes out with it.
  void end_locked(Slot& slot, std::size_t i, TopicId topic, FaultTransition::What what, std::vector<Send>& now);
  void update_mask_locked();
  void ensure_timer_locked();
  void timer_loop(std::stop_token stop);

  mutable std::mutex mutex_;
  std::condition_variable_any wake_;
  std::uint64_t wakes_ = 0;  // bumped with every notify: the timer's wait predicate
  std::array<Slot, kTopicCount> slots_{};
  std::multimap<Clock::time_point, Queued> queue_;  // by due time; equal times keep insertion order
  std::vector<FaultTransition> transitions_;
  std::map<std::uint64_t, TopicFaultStats> by_fault_;
  std::atomic<std::uint32_t> mask_{0};
  std::jthread timer_;  // started with the first fault; last member: joined first
};

}  // namespace qvsim::bus
