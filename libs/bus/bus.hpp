#pragma once
// The typed publish/subscribe API every service uses (docs/dds.md).
//
//   bus::BusConfig config;                     // inproc, domain 0, loopback, realtime QoS
//   config.backend = bus::BackendKind::cyclone;
//   config.service = "estimator";
//   bus::Bus bus(config);
//   auto state_out = bus.writer<messages::TruthState>();
//   auto meas_in = bus.reader<messages::VectorMeasurement>();
//   if (meas_in.wait(100ms)) for (auto& m : meas_in.take()) ...
//
// One Bus is one DDS participant (or one handle on the in-process hub of its domain id). Its
// Writers and Readers may outlive it: they keep the participant alive. Topic, type and QoS of an
// endpoint follow from T (bus/topics.hpp) and the bus's QoS profile; there is nothing else to
// choose. Services see only the domain types of libs/messages; vendor types stay in the
// backends.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>

#include "bus/backend.hpp"
#include "bus/bus_config.hpp"
#include "bus/qos_profile.hpp"
#include "bus/raw_reader.hpp"
#include "bus/reader.hpp"
#include "bus/writer.hpp"

namespace qvsim::bus {

class Bus final {
 public:
  /// Validates the config, loads the QoS profile and creates the participant. Throws BusError
  /// (bad config, vendor failure) or core::ConfigError (bad QoS file).
  explicit Bus(BusConfig config);

  template <TopicType T>
  Writer<T> writer() const {
    return writer<T>(config_.service);
  }
  /// A writer whose samples name `source` instead of the bus's service: a second writer of a
  /// topic in one participant needs its own (the recorder tracks seq per topic and source).
  template <TopicType T>
  Writer<T> writer(std::string source) const {
    return Writer<T>(backend_->create_writer(TopicOf<T>::id, qos_[TopicOf<T>::id]), std::move(source), config_.limits,
                     shim_);
  }

  template <TopicType T>
  Reader<T> reader(ReaderOptions<T> options = {}) const {
    const TopicQos& qos = qos_[TopicOf<T>::id];
    auto core = std::make_shared<detail::ReaderCore<T>>(
        static_cast<std::size_t>(qos.capacity()), qos.history == History::keep_all, config_.limits, std::move(options));
    auto endpoint = backend_->create_reader(TopicOf<T>::id, qos, core);
    return Reader<T>(std::move(core), std::move(endpoint));
  }

  /// Every sample of `topic` in its serialized form, handed to on_sample from the vendor's
  /// threads as it arrives, neither decoded nor validated (the recorder stores it as it came).
  /// The QoS of a typed reader of the topic except the history: keep_all of at least
  /// kRawReaderCapacity samples (history kind is not matched against writers, so this reader
  /// matches the same writers; it just never drops a sample to make room for the next). On
  /// Fast DDS a participant reads a topic either typed or raw, not both (BusError).
  RawReader raw_reader(TopicId topic, RawReader::Callback on_sample) const {
    TopicQos qos = qos_[topic];
    qos.max_samples = std::max(qos.capacity(), kRawReaderCapacity);
    qos.history = History::keep_all;
    auto sink = std::make_shared<detail::CallbackRawSink>(std::move(on_sample));
    return RawReader(topic, backend_->create_raw_reader(topic, qos, std::move(sink)));
  }
  static constexpr std::int32_t kRawReaderCapacity = 1000;

  const BusConfig& config() const { return config_; }
  const QosProfile& qos() const { return qos_; }
  /// The participant's transport as the vendor holds it (network rule, docs/dds.md).
  TransportReport transport() const { return backend_->transport(); }
  /// The remote participants discovered so far (backend.hpp); describe_peers() words them.
  std::vector<PeerReport> peers() const { return backend_->peers(); }
  /// The faults of this participant's publishing path (bus/fault_shim.hpp); its writers consult it.
  FaultShim& faults() const { return *shim_; }

 private:
  BusConfig config_;
  QosProfile qos_;
  std::shared_ptr<detail::Backend> backend_;
  std::shared_ptr<FaultShim> shim_ = std::make_shared<FaultShim>();
};

}  // namespace qvsim::bus
