#include "bus/fastdds/fastdds_backend.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "bus/fastdds/fastdds_conversions.hpp"
#include "bus/fastdds/fastdds_discovery.hpp"
#include "bus/fastdds/fastdds_peers.hpp"
#include "bus/fastdds/fastdds_security.hpp"
#include "bus/fastdds/fastdds_wire.hpp"

namespace qvsim::bus {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::types::ReturnCode_t;
using fastdds::FastWire;

Duration_t duration(std::chrono::milliseconds ms) {
  return Duration_t(static_cast<std::int32_t>(ms.count() / 1000),
                    static_cast<std::uint32_t>((ms.count() % 1000) * 1000000));
}

// How long a reliable writer waits for acknowledgements when it is deleted (Cyclone's default
// WriterLingerDuration).
constexpr std::chrono::milliseconds kLinger{1000};
// Reliable writers' heartbeat period (Cyclone's adapts from 100 ms by itself).
constexpr std::chrono::milliseconds kHeartbeatPeriod{100};

/// The QoS both endpoint kinds share, set explicitly (vendor defaults differ, dds_notes.md §1).
template <class Q>
void apply_common(const TopicQos& in, Q& q) {
  q.reliability().kind =
      in.reliability == Reliability::reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.reliability().max_blocking_time = duration(in.max_blocking);
  q.history().kind = in.history == History::keep_all ? dds::KEEP_ALL_HISTORY_QOS : dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = in.history == History::keep_all ? 1 : in.depth;
  q.durability().kind =
      in.durability == Durability::transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  // Keyless topics hold one instance; its sample limit is the topic's capacity.
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples = in.capacity();
  q.resource_limits().max_samples_per_instance = in.capacity();
  q.resource_limits().allocated_samples = std::min(in.capacity(), 100);
  if (in.deadline) {
    q.deadline().period = duration(*in.deadline);
  }
  if (in.liveliness_lease) {
    q.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = duration(*in.liveliness_lease);
  }
  // Data sharing bypasses the transports for plain types (dds_notes.md §6); qvsim traffic always
  // goes through the configured transport.
  q.data_sharing().off();
}

dds::DataWriterQos writer_qos(const TopicQos& in) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  apply_common(in, q);
  if (in.liveliness_lease) {
    q.liveliness().announcement_period = duration(*in.liveliness_lease / 3);
  }
  q.representation().m_value = {dds::XCDR_DATA_REPRESENTATION};
  q.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  // Fast DDS heartbeats every 3 s by default, so a reliable sample a reader missed (e.g. sent
  // while that reader was still discovering the writer) waited up to 3 s for repair.
  q.reliable_writer_qos().times.heartbeatPeriod = duration(kHeartbeatPeriod);
  return q;
}

dds::DataReaderQos reader_qos(const TopicQos& in) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  apply_common(in, q);
  q.type_consistency().representation.m_value = {dds::XCDR_DATA_REPRESENTATION};
  return q;
}

/// Built from compiled defaults, never from a profiles file or the environment (network rule).
dds::DomainParticipantQos participant_qos(const BusConfig& config) {
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  q.name(config.service);
  // A participant that dies without saying goodbye (kill -9) is dropped after this lease, and
  // with it its readers, which reliable writers would otherwise keep waiting for (default 20 s).
  q.wire_protocol().builtin.discovery_config.leaseDuration =
      Duration_t(static_cast<std::int32_t>(kParticipantLease.count()), 0);
  q.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod =
      Duration_t(static_cast<std::int32_t>(kParticipantLease.count() / 5), 0);
  // Start-up (issue 17, docs/performance.md "Start-up"): a Fast DDS participant does not answer
  // another's first SPDP, so one that started after a peer's initial announcements (default 5 at
  // 100 ms) learnt of it only at its next periodic one, 1 s later: the dynamics of a Fast DDS run
  // matched the launcher's or the recorder's readers ~1 s late in 2 of 3 starts. Announcing every
  // 50 ms for the first second covers the whole start of a run (deploy/qos/fastdds_profiles.xml).
  q.wire_protocol().builtin.discovery_config.initial_announcements.count = kInitialAnnouncements;
  q.wire_protocol().builtin.discovery_config.initial_announcements.period =
      Duration_t(0, static_cast<std::uint32_t>(kInitialAnnouncementPeriod.count()) * 1'000'000u);
  q.transport().use_builtin_transports = false;
  auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = config.interfaces;
  q.transport().user_transports.push_back(udp);
  if (config.fastdds_shared_memory) {
    q.transport().user_transports.push_back(std::make_shared<rtps::SharedMemTransportDescriptor>());
  }
  fastdds::apply_discovery(config, q);
  fastdds::apply_security(config, q);
  return q;
}

enum class TypeForm { typed, raw };

/// The serialized form of a topic's type: (de)serializing copies the payload — encapsulation
/// header and CDR body — to and from a byte vector. Registered under the generated type's name
/// with its maximum size, so it matches the typed endpoints of either vendor.
class RawPubSubType final : public dds::TopicDataType {
 public:
  using Buffer = std::vector<std::uint8_t>;

  explicit RawPubSubType(const dds::TopicDataType& generated) {
    setName(generated.getName());
    m_typeSize = generated.m_typeSize;
    m_isGetKeyDefined = false;  // qvsim topics are keyless
  }

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const Buffer& in = *static_cast<const Buffer*>(data);
    if (in.size() > payload->max_size || in.size() < 2) {
      return false;
    }
    std::memcpy(payload->data, in.data(), in.size());
    payload->length = static_cast<std::uint32_t>(in.size());
    payload->encapsulation = in[1] == 0 ? CDR_BE : CDR_LE;
    return true;
  }

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    static_cast<Buffer*>(data)->assign(payload->data, payload->data + payload->length);
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto size = static_cast<std::uint32_t>(static_cast<const Buffer*>(data)->size());
    return [size] { return size; };
  }

  void* createData() override { return new Buffer(); }
  void deleteData(void* data) override { delete static_cast<Buffer*>(data); }
  bool getKey(void* /*data*/, eprosima::fastrtps::rtps::InstanceHandle_t* /*handle*/, bool /*force_md5*/) override { return false; }
};

/// The vendor's counters of a reader, except liveliness_changes (counted by its listener).
void fill_reader_stats(dds::DataReader& reader, ReaderStats& stats) {
  dds::SubscriptionMatchedStatus matched;
  reader.get_subscription_matched_status(matched);
  stats.matched_writers = static_cast<std::uint32_t>(std::max(0, matched.current_count));
  dds::RequestedDeadlineMissedStatus deadline;
  reader.get_requested_deadline_missed_status(deadline);
  stats.deadline_missed = static_cast<std::uint64_t>(deadline.total_count);
  dds::LivelinessChangedStatus liveliness;
  reader.get_liveliness_changed_status(liveliness);
  stats.writers_alive = liveliness.alive_count;
  stats.writers_not_alive = liveliness.not_alive_count;
  dds::SampleLostStatus lost;
  reader.get_sample_lost_status(lost);
  stats.samples_lost = static_cast<std::uint64_t>(lost.total_count);
}

class FastParticipant final {
 public:
  explicit FastParticipant(const BusConfig& config) : peer_listener_(config.security.has_value()) {
    // Fast DDS 2.9 turns a SIMPLE participant into a discovery-server client when this is set,
    // which would send discovery to whatever address it names.
    const char* server = std::getenv("ROS_DISCOVERY_SERVER");
    if (server != nullptr && *server != '\0') {
      throw BusError(
          "fastdds: ROS_DISCOVERY_SERVER is set; qvsim participants do not use discovery servers "
          "(unset it)");
    }
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<dds::DomainId_t>(config.domain_id), participant_qos(config), &peer_listener_,
        dds::StatusMask::none());  // discovery callbacks only: no reader or writer status reaches it
    if (participant_ == nullptr) {
      throw BusError("fastdds: cannot create a participant on domain " + std::to_string(config.domain_id));
    }
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      destroy();
      throw BusError("fastdds: cannot create publisher/subscriber");
    }
  }
  ~FastParticipant() { destroy(); }
  FastParticipant(const FastParticipant&) = delete;
  FastParticipant& operator=(const FastParticipant&) = delete;

  /// The topic, registering its type on first use: the generated type, or RawPubSubType under
  /// the same name for raw readers. Fast DDS allows one type object per name in a participant.
  dds::Topic* topic(TopicId id, TypeForm form) {
    const std::lock_guard lock(mutex_);
    TopicSlot& slot = topics_[index_of(id)];
    if (slot.topic != nullptr) {
      if (slot.form != form) {
        throw BusError("fastdds: topic " + std::string(topic_name(id)) +
                       " is already read or written in another form in this participant (typed and raw "
                       "endpoints of one topic need two participants)");
      }
      return slot.topic;
    }
    dds::TypeSupport type(make_type(id, form));
    // Cyclone 0.10 rejects a Fast DDS reader's discovery data that carries type information
    // (dds_notes.md §3); the code is generated without -typeobject, and this keeps it off.
    type->auto_fill_type_information(false);
    type->auto_fill_type_object(false);
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw BusError("fastdds: cannot register type " + type.get_type_name());
    }
    slot.topic = participant_->create_topic(std::string(topic_name(id)), type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (slot.topic == nullptr) {
      throw BusError("fastdds: cannot create topic " + std::string(topic_name(id)));
    }
    slot.form = form;
    return slot.topic;
  }

  dds::Publisher* publisher() const { return publisher_; }
  dds::Subscriber* subscriber() const { return subscriber_; }
  const dds::DomainParticipant* participant() const { return participant_; }
  std::vector<PeerReport> peers() const { return peer_listener_.peers(); }

 private:
  void destroy() {
    if (participant_ != nullptr) {
      participant_->delete_contained_entities();
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
      participant_ = nullptr;
    }
  }

  fastdds::PeerListener peer_listener_;  // outlives the participant, which calls it
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  struct TopicSlot final {
    dds::Topic* topic = nullptr;
    TypeForm form = TypeForm::typed;
  };
  static dds::TopicDataType* make_type(TopicId id, TypeForm form) {
    return visit_topic(id, [form](auto tag) -> dds::TopicDataType* {
      using T = typename decltype(tag)::type;
      auto* generated = new typename FastWire<T>::PubSub();
      if (form == TypeForm::typed) {
        return generated;
      }
      auto* raw = new RawPubSubType(*generated);
      delete generated;
      return raw;
    });
  }

  std::mutex mutex_;
  std::array<TopicSlot, kTopicCount> topics_{};
};

template <TopicType T>
class FastWriter final : public detail::WriterEndpoint {
 public:
  FastWriter(std::shared_ptr<FastParticipant> participant, const TopicQos& qos)
      : participant_(std::move(participant)), reliable_(qos.reliability == Reliability::reliable) {
    writer_ = participant_->publisher()->create_datawriter(participant_->topic(TopicOf<T>::id, TypeForm::typed), writer_qos(qos));
    if (writer_ == nullptr) {
      throw BusError("fastdds: cannot create a writer for " + std::string(topic_name(TopicOf<T>::id)));
    }
  }
  // Like Cyclone's writer linger: a service that publishes its last samples and exits must not
  // take them along unsent — a reliable writer first waits (bounded) until every matched reader
  // has acknowledged them. Seen without it: a recorder as a second reader, and the estimator
  // missed the sensors' final measurement, sent just before the sensors process ended.
  ~FastWriter() override {
    if (reliable_) {
      writer_->wait_for_acknowledgments(duration(kLinger));
    }
    participant_->publisher()->delete_datawriter(writer_);
  }
  FastWriter(const FastWriter&) = delete;
  FastWriter& operator=(const FastWriter&) = delete;

  bool wait_acknowledged(std::chrono::milliseconds bound) override {
    return !reliable_ || writer_->wait_for_acknowledgments(duration(bound)) == ReturnCode_t::RETCODE_OK;
  }

  bool write(const void* sample) override {
    typename FastWire<T>::Type wire;
    fastdds::to_wire(*static_cast<const T*>(sample), wire);
    return writer_->write(&wire);
  }

  void fill(WriterStats& stats) const override {
    dds::PublicationMatchedStatus matched;
    writer_->get_publication_matched_status(matched);
    stats.matched_readers = static_cast<std::uint32_t>(std::max(0, matched.current_count));
    dds::OfferedDeadlineMissedStatus deadline;
    writer_->get_offered_deadline_missed_status(deadline);
    stats.deadline_missed = static_cast<std::uint64_t>(deadline.total_count);
    dds::LivelinessLostStatus lost;
    writer_->get_liveliness_lost_status(lost);
    stats.liveliness_lost = static_cast<std::uint64_t>(lost.total_count);
  }

 private:
  std::shared_ptr<FastParticipant> participant_;
  bool reliable_;
  dds::DataWriter* writer_ = nullptr;
};

template <TopicType T>
class FastReader final : public detail::ReaderEndpoint, private dds::DataReaderListener {
 public:
  FastReader(std::shared_ptr<FastParticipant> participant, const TopicQos& qos,
             std::shared_ptr<detail::SampleSink> sink)
      : participant_(std::move(participant)), sink_(std::move(sink)) {
    dds::StatusMask mask = dds::StatusMask::data_available() << dds::StatusMask::liveliness_changed();
    reader_ =
        participant_->subscriber()->create_datareader(participant_->topic(TopicOf<T>::id, TypeForm::typed), reader_qos(qos), this, mask);
    if (reader_ == nullptr) {
      throw BusError("fastdds: cannot create a reader for " + std::string(topic_name(TopicOf<T>::id)));
    }
  }
  ~FastReader() override {
    reader_->set_listener(nullptr);
    participant_->subscriber()->delete_datareader(reader_);
  }
  FastReader(const FastReader&) = delete;
  FastReader& operator=(const FastReader&) = delete;

  void fill(ReaderStats& stats) const override {
    fill_reader_stats(*reader_, stats);
    stats.liveliness_changes = liveliness_changes_.load();
  }

 private:
  void on_data_available(dds::DataReader* reader) override {
    typename FastWire<T>::Type wire;
    dds::SampleInfo info;
    while (reader->take_next_sample(&wire, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) {
        continue;  // an instance state change, not a sample
      }
      T sample;
      fastdds::from_wire(wire, sample);
      sink_->deliver(&sample);
    }
  }

  void on_liveliness_changed(dds::DataReader* /*reader*/, const dds::LivelinessChangedStatus& /*status*/) override {
    ++liveliness_changes_;
  }

  std::shared_ptr<FastParticipant> participant_;
  std::shared_ptr<detail::SampleSink> sink_;
  std::atomic<std::uint64_t> liveliness_changes_{0};
  dds::DataReader* reader_ = nullptr;
};

class FastRawReader final : public detail::ReaderEndpoint, private dds::DataReaderListener {
 public:
  FastRawReader(std::shared_ptr<FastParticipant> participant, TopicId topic, const TopicQos& qos,
                std::shared_ptr<detail::RawSampleSink> sink)
      : participant_(std::move(participant)), sink_(std::move(sink)) {
    dds::StatusMask mask = dds::StatusMask::data_available() << dds::StatusMask::liveliness_changed();
    reader_ = participant_->subscriber()->create_datareader(participant_->topic(topic, TypeForm::raw),
                                                            reader_qos(qos), this, mask);
    if (reader_ == nullptr) {
      throw BusError("fastdds: cannot create a raw reader for " + std::string(topic_name(topic)));
    }
  }
  ~FastRawReader() override {
    reader_->set_listener(nullptr);
    participant_->subscriber()->delete_datareader(reader_);
  }
  FastRawReader(const FastRawReader&) = delete;
  FastRawReader& operator=(const FastRawReader&) = delete;

  void fill(ReaderStats& stats) const override {
    fill_reader_stats(*reader_, stats);
    stats.liveliness_changes = liveliness_changes_.load();
  }

 private:
  void on_data_available(dds::DataReader* reader) override {
    RawPubSubType::Buffer cdr;
    dds::SampleInfo info;
    while (reader->take_next_sample(&cdr, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        sink_->deliver(cdr);
      }
    }
  }

  void on_liveliness_changed(dds::DataReader* /*reader*/, const dds::LivelinessChangedStatus& /*status*/) override {
    ++liveliness_changes_;
  }

  std::shared_ptr<FastParticipant> participant_;
  std::shared_ptr<detail::RawSampleSink> sink_;
  std::atomic<std::uint64_t> liveliness_changes_{0};
  dds::DataReader* reader_ = nullptr;
};

class FastBackend final : public detail::Backend {
 public:
  explicit FastBackend(const BusConfig& config) : participant_(std::make_shared<FastParticipant>(config)) {}

  std::unique_ptr<detail::WriterEndpoint> create_writer(TopicId topic, const TopicQos& qos) override {
    return visit_topic(topic, [&](auto tag) -> std::unique_ptr<detail::WriterEndpoint> {
      using T = typename decltype(tag)::type;
      return std::make_unique<FastWriter<T>>(participant_, qos);
    });
  }

  std::unique_ptr<detail::ReaderEndpoint> create_reader(TopicId topic, const TopicQos& qos,
                                                        std::shared_ptr<detail::SampleSink> sink) override {
    return visit_topic(topic, [&](auto tag) -> std::unique_ptr<detail::ReaderEndpoint> {
      using T = typename decltype(tag)::type;
      return std::make_unique<FastReader<T>>(participant_, qos, std::move(sink));
    });
  }

  std::unique_ptr<detail::ReaderEndpoint> create_raw_reader(TopicId topic, const TopicQos& qos,
                                                            std::shared_ptr<detail::RawSampleSink> sink) override {
    return std::make_unique<FastRawReader>(participant_, topic, qos, std::move(sink));
  }

  TransportReport transport() const override {
    TransportReport report;
    report.backend = BackendKind::fastdds;
    const dds::DomainParticipantQos qos = participant_->participant()->get_qos();
    report.builtin_transports = qos.transport().use_builtin_transports;
    for (const auto& descriptor : qos.transport().user_transports) {
      if (const auto udp = std::dynamic_pointer_cast<rtps::UDPv4TransportDescriptor>(descriptor)) {
        if (udp->interfaceWhiteList.empty()) {
          report.interfaces.push_back("0.0.0.0");  // no whitelist: every interface
        }
        report.interfaces.insert(report.interfaces.end(), udp->interfaceWhiteList.begin(),
                                 udp->interfaceWhiteList.end());
      } else if (std::dynamic_pointer_cast<rtps::SharedMemTransportDescriptor>(descriptor)) {
        report.shared_memory = true;
      } else {
        report.interfaces.push_back("unknown-transport");
      }
    }
    return report;
  }

  std::vector<PeerReport> peers() const override { return participant_->peers(); }

 private:
  std::shared_ptr<FastParticipant> participant_;
};

}  // namespace

std::shared_ptr<detail::Backend> make_fastdds_backend(const BusConfig& config) {
  return std::make_shared<FastBackend>(config);
}

}  // namespace qvsim::bus
