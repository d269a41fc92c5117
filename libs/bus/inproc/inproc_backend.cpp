#include "bus/inproc/inproc_backend.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <vector>

#include "bus/cdr_codec.hpp"

namespace qvsim::bus {
namespace {

/// A writer as the hub sees it: counted as a match, and able to replay its transient_local
/// history to a reader that joins later.
class WriterState {
 public:
  virtual ~WriterState() = default;
  virtual void replay(detail::SampleSink& sink) const = 0;
};

template <TopicType T>
class TypedWriterState final : public WriterState {
 public:
  explicit TypedWriterState(std::size_t depth) : depth_(depth) {}

  void remember(const T& sample) {
    if (depth_ == 0) {
      return;
    }
    const std::lock_guard lock(mutex_);
    if (history_.size() == depth_) {
      history_.pop_front();
    }
    history_.push_back(sample);
  }

  void replay(detail::SampleSink& sink) const override {
    std::deque<T> copy;
    {
      const std::lock_guard lock(mutex_);
      copy = history_;
    }
    for (const T& sample : copy) {
      sink.deliver(&sample);
    }
  }

 private:
  const std::size_t depth_;  // 0 unless transient_local
  mutable std::mutex mutex_;
  std::deque<T> history_;
};

/// All endpoints of one domain id in this process. Deliveries run outside the hub's lock, so a
/// reader's callback may itself write.
class Hub final {
 public:
  void add_writer(TopicId topic, const std::shared_ptr<WriterState>& writer) {
    const std::lock_guard lock(mutex_);
    writers_[index_of(topic)].push_back(writer);
  }

  void remove_writer(TopicId topic, const WriterState* writer) {
    const std::lock_guard lock(mutex_);
    std::erase_if(writers_[index_of(topic)], [writer](const auto& w) { return w.get() == writer; });
  }

  /// Registers the reader, then replays what transient_local writers hold.
  void add_reader(TopicId topic, const std::shared_ptr<detail::SampleSink>& sink) {
    std::vector<std::shared_ptr<WriterState>> writers;
    {
      const std::lock_guard lock(mutex_);
      readers_[index_of(topic)].push_back(sink);
      writers = writers_[index_of(topic)];
    }
    for (const auto& writer : writers) {
      writer->replay(*sink);
    }
  }

  void remove_reader(TopicId topic, const detail::SampleSink* sink) {
    const std::lock_guard lock(mutex_);
    std::erase_if(readers_[index_of(topic)], [sink](const auto& r) { return r.get() == sink; });
  }

  std::vector<std::shared_ptr<detail::SampleSink>> readers(TopicId topic) const {
    const std::lock_guard lock(mutex_);
    return readers_[index_of(topic)];
  }

  std::uint32_t reader_count(TopicId topic) const {
    const std::lock_guard lock(mutex_);
    return static_cast<std::uint32_t>(readers_[index_of(topic)].size());
  }

  std::uint32_t writer_count(TopicId topic) const {
    const std::lock_guard lock(mutex_);
    return static_cast<std::uint32_t>(writers_[index_of(topic)].size());
  }

 private:
  mutable std::mutex mutex_;
  std::array<std::vector<std::shared_ptr<WriterState>>, kTopicCount> writers_;
  std::array<std::vector<std::shared_ptr<detail::SampleSink>>, kTopicCount> readers_;
};

/// The hub of a domain id, shared by every Bus on it and kept while any endpoint uses it.
std::shared_ptr<Hub> hub_for(std::uint32_t domain_id) {
  static std::mutex mutex;
  static std::map<std::uint32_t, std::weak_ptr<Hub>> hubs;
  const std::lock_guard lock(mutex);
  std::shared_ptr<Hub> hub = hubs[domain_id].lock();
  if (!hub) {
    hub = std::make_shared<Hub>();
    hubs[domain_id] = hub;
  }
  return hub;
}

template <TopicType T>
class InprocWriter final : public detail::WriterEndpoint {
 public:
  InprocWriter(std::shared_ptr<Hub> hub, const TopicQos& qos)
      : hub_(std::move(hub)),
        state_(std::make_shared<TypedWriterState<T>>(
            qos.durability == Durability::transient_local ? static_cast<std::size_t>(qos.capacity()) : 0)) {
    hub_->add_writer(TopicOf<T>::id, state_);
  }
  ~InprocWriter() override { hub_->remove_writer(TopicOf<T>::id, state_.get()); }
  InprocWriter(const InprocWriter&) = delete;
  InprocWriter& operator=(const InprocWriter&) = delete;

  bool write(const void* sample) override {
    state_->remember(*static_cast<const T*>(sample));
    for (const auto& reader : hub_->readers(TopicOf<T>::id)) {
      reader->deliver(sample);
    }
    return true;
  }

  void fill(WriterStats& stats) const override { stats.matched_readers = hub_->reader_count(TopicOf<T>::id); }
  bool wait_acknowledged(std::chrono::milliseconds /*bound*/) override { return true; }  // delivered in write()

 private:
  std::shared_ptr<Hub> hub_;
  std::shared_ptr<TypedWriterState<T>> state_;
};

class InprocReader final : public detail::ReaderEndpoint {
 public:
  InprocReader(std::shared_ptr<Hub> hub, TopicId topic, const std::shared_ptr<detail::SampleSink>& sink)
      : hub_(std::move(hub)), topic_(topic), sink_(sink.get()) {
    hub_->add_reader(topic_, sink);
  }
  ~InprocReader() override { hub_->remove_reader(topic_, sink_); }
  InprocReader(const InprocReader&) = delete;
  InprocReader& operator=(const InprocReader&) = delete;

  void fill(ReaderStats& stats) const override { stats.matched_writers = hub_->writer_count(topic_); }

 private:
  std::shared_ptr<Hub> hub_;
  TopicId topic_;
  const detail::SampleSink* sink_;
};

/// The in-process bus carries domain samples; a raw reader gets them encoded as DDS would send them.
template <TopicType T>
class EncodingSink final : public detail::SampleSink {
 public:
  explicit EncodingSink(std::shared_ptr<detail::RawSampleSink> raw) : raw_(std::move(raw)) {}
  void deliver(const void* sample) override { raw_->deliver(encode_cdr(*static_cast<const T*>(sample))); }

 private:
  std::shared_ptr<detail::RawSampleSink> raw_;
};

class InprocBackend final : public detail::Backend {
 public:
  explicit InprocBackend(std::shared_ptr<Hub> hub) : hub_(std::move(hub)) {}

  std::unique_ptr<detail::WriterEndpoint> create_writer(TopicId topic, const TopicQos& qos) override {
    return visit_topic(topic, [&](auto tag) -> std::unique_ptr<detail::WriterEndpoint> {
      using T = typename decltype(tag)::type;
      return std::make_unique<InprocWriter<T>>(hub_, qos);
    });
  }

  std::unique_ptr<detail::ReaderEndpoint> create_reader(TopicId topic, const TopicQos& /*qos*/,
                                                        std::shared_ptr<detail::SampleSink> sink) override {
    return std::make_unique<InprocReader>(hub_, topic, sink);
  }

  std::unique_ptr<detail::ReaderEndpoint> create_raw_reader(TopicId topic, const TopicQos& /*qos*/,
                                                            std::shared_ptr<detail::RawSampleSink> sink) override {
    return visit_topic(topic, [&](auto tag) -> std::unique_ptr<detail::ReaderEndpoint> {
      using T = typename decltype(tag)::type;
      return std::make_unique<InprocReader>(hub_, topic, std::make_shared<EncodingSink<T>>(std::move(sink)));
    });
  }

  TransportReport transport() const override { return TransportReport{}; }

 private:
  std::shared_ptr<Hub> hub_;
};

}  // namespace

std::shared_ptr<detail::Backend> make_inproc_backend(const BusConfig& config) {
  return std::make_shared<InprocBackend>(hub_for(config.domain_id));
}

}  // namespace qvsim::bus
