#pragma once
// Reader<T>: the valid samples of one topic (see Bus::reader). Move-only; destroying it stops
// deliveries before it returns.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "bus/reader_core.hpp"

namespace qvsim::bus {

template <TopicType T>
class Reader final {
 public:
  Reader(std::shared_ptr<detail::ReaderCore<T>> core, std::unique_ptr<detail::ReaderEndpoint> endpoint)
      : core_(std::move(core)), endpoint_(std::move(endpoint)) {}
  ~Reader() { release(); }
  Reader(Reader&& other) noexcept = default;
  Reader& operator=(Reader&& other) noexcept {
    if (this != &other) {
      release();
      core_ = std::move(other.core_);
      endpoint_ = std::move(other.endpoint_);
    }
    return *this;
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  static constexpr TopicId topic() { return TopicOf<T>::id; }

  /// Every valid sample received since the last take, oldest first (queue mode).
  std::vector<T> take() { return core_->take(); }
  std::optional<T> take_one() { return core_->take_one(); }
  /// Blocks until a valid sample is queued (true) or the timeout passes (false).
  bool wait(std::chrono::nanoseconds timeout) { return core_->wait(timeout); }

  ReaderStats stats() const {
    ReaderStats s = core_->stats();
    endpoint_->fill(s);
    return s;
  }

  /// Polls until at least n writers are matched (true) or the timeout passes (false).
  bool wait_for_writers(std::uint32_t n, std::chrono::nanoseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (stats().matched_writers < n) {
      if (std::chrono::steady_clock::now() >= deadline) {
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

 private:
  void release() {
    endpoint_.reset();  // the vendor stops calling in ...
    if (core_) {
      core_->close();  // ... and an in-process delivery still running finishes first
    }
  }

  std::shared_ptr<detail::ReaderCore<T>> core_;
  std::unique_ptr<detail::ReaderEndpoint> endpoint_;
};

}  // namespace qvsim::bus
