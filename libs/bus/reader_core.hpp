#pragma once
// The vendor-independent half of a reader: every sample a backend delivers is validated here;
// invalid ones are counted by reason and never handed out, valid ones go to the service's
// callback or to a bounded queue for take()/wait(). All three backends share it, so they reject
// exactly the same samples.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

#include "bus/backend.hpp"
#include "bus/topics.hpp"

namespace qvsim::bus {

/// How a reader hands out samples. With on_sample set the reader is in callback mode: it is
/// called on a vendor thread (in-process backend: the writer's thread), one call at a time per
/// reader, and must not block; take()/wait() then see nothing. on_reject sees every rejection.
template <TopicType T>
struct ReaderOptions final {
  std::function<void(const T&)> on_sample = {};
  std::function<void(const messages::Verdict&)> on_reject = {};
  /// A service that rejoins a lockstep run at this tick (--rejoin-tick): the durable history of
  /// earlier ticks, which a transient-local writer sends a late joiner first (up to its
  /// max_samples), is dropped here, counted as ReaderStats::history_skipped. Queued, it would
  /// fill a keep-all queue, whose overflow drops the newest sample: the rejoin tick's own.
  std::optional<std::uint64_t> from_tick = std::nullopt;
};

namespace detail {

template <TopicType T>
class ReaderCore final : public SampleSink {
 public:
  /// capacity: most queued samples; keep_all drops the newest beyond it, keep_last the oldest.
  ReaderCore(std::size_t capacity, bool keep_all, const messages::ValidationLimits& limits, ReaderOptions<T> options)
      : capacity_(capacity), keep_all_(keep_all), limits_(limits), options_(std::move(options)) {}

  void deliver(const void* sample) override {
    const std::lock_guard delivery(delivery_mutex_);
    if (closed_) {
      return;
    }
    const T& s = *static_cast<const T*>(sample);
    const messages::Verdict verdict = messages::validate(s, limits_);
    if (!verdict.ok()) {
      {
        const std::lock_guard lock(mutex_);
        ++stats_.rejected[static_cast<std::size_t>(verdict.reason)];
        stats_.last_rejection = verdict;
      }
      if (options_.on_reject) {
        options_.on_reject(verdict);
      }
      return;
    }
    if (options_.from_tick && s.header.tick < *options_.from_tick) {
      const std::lock_guard lock(mutex_);
      ++stats_.history_skipped;
      return;
    }
    if (options_.on_sample) {
      {
        const std::lock_guard lock(mutex_);
        ++stats_.accepted;
      }
      options_.on_sample(s);
      return;
    }
    {
      const std::lock_guard lock(mutex_);
      ++stats_.accepted;
      if (queue_.size() >= capacity_) {
        ++stats_.queue_overflow;
        if (keep_all_) {
          return;
        }
        queue_.pop_front();
      }
      queue_.push_back(s);
    }
    ready_.notify_all();
  }

  /// Every queued sample, oldest first.
  std::vector<T> take() {
    const std::lock_guard lock(mutex_);
    std::vector<T> out(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
    queue_.clear();
    return out;
  }

  std::optional<T> take_one() {
    const std::lock_guard lock(mutex_);
    if (queue_.empty()) {
      return std::nullopt;
    }
    T out = std::move(queue_.front());
    queue_.pop_front();
    return out;
  }

  /// True as soon as a sample is queued; false after the timeout.
  bool wait(std::chrono::nanoseconds timeout) {
    std::unique_lock lock(mutex_);
    return ready_.wait_for(lock, timeout, [this] { return !queue_.empty(); });
  }

  /// No delivery is running or starts after this returns.
  void close() {
    const std::lock_guard delivery(delivery_mutex_);
    closed_ = true;
  }

  ReaderStats stats() const {
    const std::lock_guard lock(mutex_);
    return stats_;
  }

 private:
  const std::size_t capacity_;
  const bool keep_all_;
  const messages::ValidationLimits limits_;
  const ReaderOptions<T> options_;
  // Recursive: a callback may publish on a topic it also reads (the in-process backend then
  // delivers on the same thread).
  std::recursive_mutex delivery_mutex_;
  bool closed_ = false;
  mutable std::mutex mutex_;  // queue_ and stats_
  std::condition_variable ready_;
  std::deque<T> queue_;
  ReaderStats stats_;
};

}  // namespace detail
}  // namespace qvsim::bus
