#pragma once
// Writer<T>: publishes samples of one topic (see Bus::writer). Move-only. write() may be called
// from one thread at a time; stats() from any thread. With a fault set on the topic in the bus's
// FaultShim (bus/fault_shim.hpp), write() hands the stamped sample to the shim, which sends it
// now, later (from its timer thread: the endpoint and counters are shared with it), twice, or
// never.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include "bus/backend.hpp"
#include "bus/fault_shim.hpp"

namespace qvsim::bus {

template <TopicType T>
class Writer final {
 public:
  Writer(std::unique_ptr<detail::WriterEndpoint> endpoint, std::string service,
         const messages::ValidationLimits& limits, std::shared_ptr<FaultShim> shim = nullptr)
      : endpoint_(std::move(endpoint)),
        service_(std::move(service)),
        limits_(limits),
        counters_(std::make_shared<Counters>()),
        shim_(std::move(shim)) {}

  static constexpr TopicId topic() { return TopicOf<T>::id; }

  /// Stamps the header (seq = previous + 1, source = the bus's service, wall clock = now; the
  /// caller sets tick and sim time), validates, and publishes. An invalid sample is not sent:
  /// false, counted in stats().refused by reason. False also if the vendor refused it. A sample
  /// the fault shim drops or delays counts as written (its seq is used).
  bool write(T sample) { return write(std::move(sample), std::chrono::system_clock::now()); }
  /// The same, with the wall clock of an instant the caller read before (a launcher Event stamped
  /// with the time of the step it reports, so that a recording's figures are the summary's).
  bool write(T sample, std::chrono::system_clock::time_point stamp) {
    sample.header.seq = seq_ + 1;
    sample.header.source = service_;
    sample.header.wall_time_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(stamp.time_since_epoch()).count();
    const messages::Verdict verdict = messages::validate(sample, limits_);
    if (!verdict.ok()) {
      ++counters_->refused[static_cast<std::size_t>(verdict.reason)];
      return false;
    }
    if (shim_ && shim_->engaged(topic())) [[unlikely]] {
      ++seq_;
      const std::uint64_t tick = sample.header.tick;
      return shim_->route(topic(), tick, [endpoint = endpoint_, counters = counters_, s = std::move(sample)] {
        return send(*endpoint, *counters, s);
      });
    }
    if (!write_raw(sample)) {
      return false;
    }
    ++seq_;
    return true;
  }

  /// Publishes the sample exactly as given: no stamping, no validation (replay, fault injection
  /// and tests). Texts longer than the wire bound are cut to it by the DDS backends.
  bool write_raw(const T& sample) { return send(*endpoint_, *counters_, sample); }

  WriterStats stats() const {
    WriterStats s;
    s.published = counters_->published.load();
    s.transport_failures = counters_->transport_failures.load();
    for (std::size_t i = 0; i < s.refused.size(); ++i) {
      s.refused[i] = counters_->refused[i].load();
    }
    endpoint_->fill(s);
    return s;
  }

  /// Until every matched reader has acknowledged every sample written so far (true) or `bound`
  /// passes (false). Matching is one-sided: a reader this writer has matched may not have matched
  /// it yet and so not have its samples; an acknowledgment says it has them.
  bool wait_acknowledged(std::chrono::milliseconds bound) const { return endpoint_->wait_acknowledged(bound); }

  /// Polls until at least n readers are matched (true) or the timeout passes (false).
  bool wait_for_readers(std::uint32_t n, std::chrono::nanoseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (stats().matched_readers < n) {
      if (std::chrono::steady_clock::now() >= deadline) {
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

 private:
  struct Counters final {
    std::atomic<std::uint64_t> published{0};
    std::atomic<std::uint64_t> transport_failures{0};
    std::array<std::atomic<std::uint64_t>, messages::kReasonCount> refused{};
  };

  static bool send(detail::WriterEndpoint& endpoint, Counters& counters, const T& sample) {
    if (!endpoint.write(&sample)) {
      ++counters.transport_failures;
      return false;
    }
    ++counters.published;
    return true;
  }

  std::shared_ptr<detail::WriterEndpoint> endpoint_;  // shared with samples the shim holds
  std::string service_;
  messages::ValidationLimits limits_;
  std::uint64_t seq_ = 0;
  std::shared_ptr<Counters> counters_;  // atomics do not move; the Writer does
  std::shared_ptr<FaultShim> shim_;     // null: no faults (a Writer not made by a Bus)
};

}  // namespace qvsim::bus
