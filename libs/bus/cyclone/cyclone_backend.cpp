#include "bus/cyclone/cyclone_backend.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include "bus/cyclone/cyclone_conversions.hpp"
#include "bus/cyclone/cyclone_discovery.hpp"
#include "bus/cyclone/cyclone_security.hpp"

namespace qvsim::bus {
namespace {

/// Wire type and topic descriptor of each domain type.
template <class T>
struct CycloneWire;
template <>
struct CycloneWire<messages::TruthState> {
  using Type = qvsim_TruthState;
  static const dds_topic_descriptor_t* desc() { return &qvsim_TruthState_desc; }
};
template <>
struct CycloneWire<messages::VectorMeasurement> {
  using Type = qvsim_VectorMeasurement;
  static const dds_topic_descriptor_t* desc() { return &qvsim_VectorMeasurement_desc; }
};
template <>
struct CycloneWire<messages::GyroMeasurement> {
  using Type = qvsim_GyroMeasurement;
  static const dds_topic_descriptor_t* desc() { return &qvsim_GyroMeasurement_desc; }
};
template <>
struct CycloneWire<messages::ActuatorCommand> {
  using Type = qvsim_ActuatorCommand;
  static const dds_topic_descriptor_t* desc() { return &qvsim_ActuatorCommand_desc; }
};
template <>
struct CycloneWire<messages::AttitudeEstimate> {
  using Type = qvsim_AttitudeEstimate;
  static const dds_topic_descriptor_t* desc() { return &qvsim_AttitudeEstimate_desc; }
};
template <>
struct CycloneWire<messages::ServiceStatus> {
  using Type = qvsim_ServiceStatus;
  static const dds_topic_descriptor_t* desc() { return &qvsim_ServiceStatus_desc; }
};
template <>
struct CycloneWire<messages::Event> {
  using Type = qvsim_Event;
  static const dds_topic_descriptor_t* desc() { return &qvsim_Event_desc; }
};
template <>
struct CycloneWire<messages::FaultCommand> {
  using Type = qvsim_FaultCommand;
  static const dds_topic_descriptor_t* desc() { return &qvsim_FaultCommand_desc; }
};

std::string error_text(dds_return_t rc) { return dds_strretcode(rc); }

/// Owns a dds_qos_t.
class Qos final {
 public:
  Qos() : qos_(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(qos_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

/// Endpoint QoS, set explicitly (vendor defaults differ, dds_notes.md §1); writer and reader of a
/// topic get the same settings.
void fill_qos(const TopicQos& in, Qos& q) {
  dds_qset_reliability(q.get(),
                       in.reliability == Reliability::reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(in.max_blocking.count()));
  const dds_history_kind_t history = in.history == History::keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST;
  const std::int32_t depth = in.history == History::keep_all ? 1 : in.depth;
  dds_qset_history(q.get(), history, depth);
  dds_qset_resource_limits(q.get(), in.capacity(), DDS_LENGTH_UNLIMITED, in.capacity());
  if (in.durability == Durability::transient_local) {
    dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
    // Cyclone keeps transient-local data for late joiners by the durability-service history: the
    // newest capacity() samples, what Fast DDS's writer history holds too. Keep-last even for a
    // keep-all topic: a keep-all durability service made Cyclone keep every sample of the run,
    // and its 3-hop lockstep chain took 2.5x as long (p50 213-255 us -> 71-97 us, issue 17,
    // docs/performance.md "The vendors' own chain"). Unacknowledged samples stay either way
    // (the writer's keep-all history): reliability and the tick-0 delivery do not depend on it.
    dds_qset_durability_service(q.get(), 0, DDS_HISTORY_KEEP_LAST, in.capacity(), in.capacity(), DDS_LENGTH_UNLIMITED,
                                in.capacity());
  } else {
    dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  }
  if (in.deadline) {
    dds_qset_deadline(q.get(), DDS_MSECS(in.deadline->count()));
  }
  if (in.liveliness_lease) {
    dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(in.liveliness_lease->count()));
  }
  // XCDR1 only: what Fast DDS 2.9 speaks (dds_notes.md §3).
  dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q.get(), 1, &xcdr1);
}

/// A Cyclone domain of this process. Cyclone allows one per domain id, configured once, so Buses
/// on the same id share it; a second Bus asking for other interfaces is an error.
class CycloneDomain final {
 public:
  static std::shared_ptr<CycloneDomain> acquire(std::uint32_t id, const std::string& config) {
    // A domain being deleted on another thread still exists for a moment: retry briefly.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    for (;;) {
      {
        const std::lock_guard lock(registry_mutex());
        std::weak_ptr<CycloneDomain>& slot = registry()[id];
        if (std::shared_ptr<CycloneDomain> existing = slot.lock()) {
          if (existing->config_ != config) {
            throw BusError("cyclone: domain " + std::to_string(id) +
                           " is already in use in this process with another configuration");
          }
          return existing;
        }
        const dds_entity_t domain = dds_create_domain(static_cast<dds_domainid_t>(id), config.c_str());
        if (domain >= 0) {
          auto created = std::shared_ptr<CycloneDomain>(new CycloneDomain(id, domain, config));
          slot = created;
          return created;
        }
        if (domain != DDS_RETCODE_PRECONDITION_NOT_MET || std::chrono::steady_clock::now() > give_up) {
          throw BusError("cyclone: cannot create domain " + std::to_string(id) + ": " + error_text(domain));
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  ~CycloneDomain() { dds_delete(domain_); }
  CycloneDomain(const CycloneDomain&) = delete;
  CycloneDomain& operator=(const CycloneDomain&) = delete;

  std::uint32_t id() const { return id_; }

 private:
  CycloneDomain(std::uint32_t id, dds_entity_t domain, std::string config)
      : id_(id), domain_(domain), config_(std::move(config)) {}

  static std::mutex& registry_mutex() {
    static std::mutex mutex;
    return mutex;
  }
  static std::map<std::uint32_t, std::weak_ptr<CycloneDomain>>& registry() {
    static std::map<std::uint32_t, std::weak_ptr<CycloneDomain>> domains;
    return domains;
  }

  std::uint32_t id_;
  dds_entity_t domain_;
  std::string config_;
};

class CycloneParticipant final {
 public:
  explicit CycloneParticipant(std::shared_ptr<CycloneDomain> domain) : domain_(std::move(domain)) {
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain_->id()), nullptr, nullptr);
    if (participant_ < 0) {
      throw BusError("cyclone: cannot create a participant: " + error_text(participant_));
    }
  }
  ~CycloneParticipant() { dds_delete(participant_); }
  CycloneParticipant(const CycloneParticipant&) = delete;
  CycloneParticipant& operator=(const CycloneParticipant&) = delete;

  dds_entity_t handle() const { return participant_; }

  template <class T>
  dds_entity_t topic() {
    const std::lock_guard lock(mutex_);
    dds_entity_t& t = topics_[index_of(TopicOf<T>::id)];
    if (t == 0) {
      const std::string name(topic_name(TopicOf<T>::id));
      const dds_entity_t created =
          dds_create_topic(participant_, CycloneWire<T>::desc(), name.c_str(), nullptr, nullptr);
      if (created < 0) {
        throw BusError("cyclone: cannot create topic " + name + ": " + error_text(created));
      }
      t = created;
    }
    return t;
  }

 private:
  std::shared_ptr<CycloneDomain> domain_;  // deleted after the participant
  dds_entity_t participant_ = 0;
  std::mutex mutex_;
  std::array<dds_entity_t, kTopicCount> topics_{};
};

template <TopicType T>
class CycloneWriter final : public detail::WriterEndpoint {
 public:
  CycloneWriter(std::shared_ptr<CycloneParticipant> participant, const TopicQos& qos)
      : participant_(std::move(participant)) {
    Qos q;
    fill_qos(qos, q);
    writer_ = dds_create_writer(participant_->handle(), participant_->template topic<T>(), q.get(), nullptr);
    if (writer_ < 0) {
      throw BusError("cyclone: cannot create a writer for " + std::string(topic_name(TopicOf<T>::id)) + ": " +
                     error_text(writer_));
    }
  }
  ~CycloneWriter() override { dds_delete(writer_); }
  CycloneWriter(const CycloneWriter&) = delete;
  CycloneWriter& operator=(const CycloneWriter&) = delete;

  bool write(const void* sample) override {
    typename CycloneWire<T>::Type wire{};
    const T& in = *static_cast<const T*>(sample);
    if constexpr (std::is_same_v<T, messages::ActuatorCommand> || std::is_same_v<T, messages::AttitudeEstimate>) {
      cyclone::to_wire(in, wire, scratch_);
    } else {
      cyclone::to_wire(in, wire);
    }
    return dds_write(writer_, &wire) == DDS_RETCODE_OK;
  }

  bool wait_acknowledged(std::chrono::milliseconds bound) override {
    return dds_wait_for_acks(writer_, DDS_MSECS(bound.count())) == DDS_RETCODE_OK;
  }

  void fill(WriterStats& stats) const override {
    dds_publication_matched_status_t matched{};
    dds_get_publication_matched_status(writer_, &matched);
    stats.matched_readers = matched.current_count;
    dds_offered_deadline_missed_status_t deadline{};
    dds_get_offered_deadline_missed_status(writer_, &deadline);
    stats.deadline_missed = deadline.total_count;
    dds_liveliness_lost_status_t lost{};
    dds_get_liveliness_lost_status(writer_, &lost);
    stats.liveliness_lost = lost.total_count;
  }

 private:
  std::shared_ptr<CycloneParticipant> participant_;
  dds_entity_t writer_ = 0;
  std::vector<double> scratch_;  // sequence storage the wire sample borrows during write
};

/// The vendor's counters of a reader, except liveliness_changes (counted by its listener).
void fill_reader_stats(dds_entity_t reader, ReaderStats& stats) {
  dds_subscription_matched_status_t matched{};
  dds_get_subscription_matched_status(reader, &matched);
  stats.matched_writers = matched.current_count;
  dds_requested_deadline_missed_status_t deadline{};
  dds_get_requested_deadline_missed_status(reader, &deadline);
  stats.deadline_missed = deadline.total_count;
  dds_liveliness_changed_status_t liveliness{};
  dds_get_liveliness_changed_status(reader, &liveliness);
  stats.writers_alive = static_cast<std::int32_t>(liveliness.alive_count);
  stats.writers_not_alive = static_cast<std::int32_t>(liveliness.not_alive_count);
  dds_sample_lost_status_t lost{};
  dds_get_sample_lost_status(reader, &lost);
  stats.samples_lost = lost.total_count;
}

template <TopicType T>
class CycloneReader final : public detail::ReaderEndpoint {
 public:
  CycloneReader(std::shared_ptr<CycloneParticipant> participant, const TopicQos& qos,
                std::shared_ptr<detail::SampleSink> sink)
      : participant_(std::move(participant)), sink_(std::move(sink)) {
    Qos q;
    fill_qos(qos, q);
    dds_listener_t* listener = dds_create_listener(this);
    dds_lset_data_available(listener, &CycloneReader::on_data_available);
    dds_lset_liveliness_changed(listener, &CycloneReader::on_liveliness_changed);
    reader_ = dds_create_reader(participant_->handle(), participant_->template topic<T>(), q.get(), listener);
    dds_delete_listener(listener);
    if (reader_ < 0) {
      throw BusError("cyclone: cannot create a reader for " + std::string(topic_name(TopicOf<T>::id)) + ": " +
                     error_text(reader_));
    }
  }
  // dds_delete waits for a listener call in progress, so none runs after this.
  ~CycloneReader() override { dds_delete(reader_); }
  CycloneReader(const CycloneReader&) = delete;
  CycloneReader& operator=(const CycloneReader&) = delete;

  void fill(ReaderStats& stats) const override {
    fill_reader_stats(reader_, stats);
    stats.liveliness_changes = liveliness_changes_.load();
  }

 private:
  static void on_data_available(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    constexpr int kBatch = 16;
    for (;;) {
      std::array<void*, kBatch> samples{};
      std::array<dds_sample_info_t, kBatch> infos{};
      const dds_return_t n = dds_take(reader, samples.data(), infos.data(), kBatch, kBatch);  // loaned
      if (n <= 0) {
        return;
      }
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[static_cast<std::size_t>(i)].valid_data) {
          continue;  // an instance state change, not a sample
        }
        T sample;
        cyclone::from_wire(*static_cast<const typename CycloneWire<T>::Type*>(samples[static_cast<std::size_t>(i)]),
                           sample);
        self->sink_->deliver(&sample);
      }
      dds_return_loan(reader, samples.data(), n);
    }
  }

  static void on_liveliness_changed(dds_entity_t /*reader*/, const dds_liveliness_changed_status_t /*status*/,
                                    void* arg) {
    ++static_cast<CycloneReader*>(arg)->liveliness_changes_;
  }

  std::shared_ptr<CycloneParticipant> participant_;
  std::shared_ptr<detail::SampleSink> sink_;
  std::atomic<std::uint64_t> liveliness_changes_{0};
  dds_entity_t reader_ = 0;
};

/// Takes serialized samples (dds_takecdr): the serdata holds the payload as received, its
/// encapsulation header included.
class CycloneRawReader final : public detail::ReaderEndpoint {
 public:
  CycloneRawReader(std::shared_ptr<CycloneParticipant> participant, dds_entity_t topic, TopicId id, const TopicQos& qos,
                   std::shared_ptr<detail::RawSampleSink> sink)
      : participant_(std::move(participant)), sink_(std::move(sink)) {
    Qos q;
    fill_qos(qos, q);
    dds_listener_t* listener = dds_create_listener(this);
    dds_lset_data_available(listener, &CycloneRawReader::on_data_available);
    dds_lset_liveliness_changed(listener, &CycloneRawReader::on_liveliness_changed);
    reader_ = dds_create_reader(participant_->handle(), topic, q.get(), listener);
    dds_delete_listener(listener);
    if (reader_ < 0) {
      throw BusError("cyclone: cannot create a raw reader for " + std::string(topic_name(id)) + ": " +
                     error_text(reader_));
    }
  }
  // dds_delete waits for a listener call in progress, so none runs after this.
  ~CycloneRawReader() override { dds_delete(reader_); }
  CycloneRawReader(const CycloneRawReader&) = delete;
  CycloneRawReader& operator=(const CycloneRawReader&) = delete;

  void fill(ReaderStats& stats) const override {
    fill_reader_stats(reader_, stats);
    stats.liveliness_changes = liveliness_changes_.load();
  }

 private:
  static void on_data_available(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycloneRawReader*>(arg);
    for (;;) {
      ddsi_serdata* serdata = nullptr;
      dds_sample_info_t info{};
      if (dds_takecdr(reader, &serdata, 1, &info, DDS_ANY_STATE) <= 0) {
        return;
      }
      if (info.valid_data) {
        std::vector<std::uint8_t> cdr(ddsi_serdata_size(serdata));
        ddsi_serdata_to_ser(serdata, 0, cdr.size(), cdr.data());
        self->sink_->deliver(cdr);
      }
      ddsi_serdata_unref(serdata);
    }
  }

  static void on_liveliness_changed(dds_entity_t /*reader*/, const dds_liveliness_changed_status_t /*status*/,
                                    void* arg) {
    ++static_cast<CycloneRawReader*>(arg)->liveliness_changes_;
  }

  std::shared_ptr<CycloneParticipant> participant_;
  std::shared_ptr<detail::RawSampleSink> sink_;
  std::atomic<std::uint64_t> liveliness_changes_{0};
  dds_entity_t reader_ = 0;
};

class CycloneBackend final : public detail::Backend {
 public:
  explicit CycloneBackend(const BusConfig& config)
      : config_(cyclone_domain_config(config)),
        interfaces_(config.interfaces),
        participant_(std::make_shared<CycloneParticipant>(CycloneDomain::acquire(config.domain_id, config_))) {}

  std::unique_ptr<detail::WriterEndpoint> create_writer(TopicId topic, const TopicQos& qos) override {
    return visit_topic(topic, [&](auto tag) -> std::unique_ptr<detail::WriterEndpoint> {
      using T = typename decltype(tag)::type;
      return std::make_unique<CycloneWriter<T>>(participant_, qos);
    });
  }

  std::unique_ptr<detail::ReaderEndpoint> create_reader(TopicId topic, const TopicQos& qos,
                                                        std::shared_ptr<detail::SampleSink> sink) override {
    return visit_topic(topic, [&](auto tag) -> std::unique_ptr<detail::ReaderEndpoint> {
      using T = typename decltype(tag)::type;
      return std::make_unique<CycloneReader<T>>(participant_, qos, std::move(sink));
    });
  }

  std::unique_ptr<detail::ReaderEndpoint> create_raw_reader(TopicId topic, const TopicQos& qos,
                                                            std::shared_ptr<detail::RawSampleSink> sink) override {
    const dds_entity_t t = visit_topic(topic, [&](auto tag) {
      using T = typename decltype(tag)::type;
      return participant_->template topic<T>();
    });
    return std::make_unique<CycloneRawReader>(participant_, t, topic, qos, std::move(sink));
  }

  // Cyclone has no API to read a domain's configuration back; this is what it was given.
  TransportReport transport() const override {
    TransportReport report;
    report.backend = BackendKind::cyclone;
    report.interfaces = interfaces_;
    report.vendor_config = config_;
    return report;
  }

 private:
  std::string config_;
  std::vector<std::string> interfaces_;
  std::shared_ptr<CycloneParticipant> participant_;
};

}  // namespace

std::string cyclone_domain_config(const BusConfig& config) {
  std::string xml = "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>";
  for (const std::string& address : config.interfaces) {
    // Linux's lo lacks the MULTICAST flag, so Cyclone turns multicast off there and discovers by
    // unicast to the ports of a few participant indices only. Seen here: Cyclone<->Fast discovery
    // then failed once a process had created several Fast DDS participants. Loopback delivers
    // multicast regardless (Fast DDS relies on it), so make Cyclone use it too.
    const char* multicast = is_loopback_ipv4(address) ? "true" : "default";
    xml += "<NetworkInterface address=\"" + address + "\" multicast=\"" + multicast + "\"/>";
  }
  // A participant that dies without saying goodbye (kill -9) is dropped after this lease, and
  // with it its readers, which reliable writers would otherwise keep waiting for (default 10 s).
  xml += "</Interfaces></General><Discovery><LeaseDuration>" + std::to_string(kParticipantLease.count()) +
         "s</LeaseDuration></Discovery></Domain></CycloneDDS>";
  xml += cyclone_discovery_config(config);
  xml += cyclone_security_config(config);
  return xml;
}

std::shared_ptr<detail::Backend> make_cyclone_backend(const BusConfig& config) {
  return std::make_shared<CycloneBackend>(config);
}

}  // namespace qvsim::bus
