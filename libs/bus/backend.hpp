#pragma once
// The seam between the typed API (Writer<T>, Reader<T>) and the three backends. Vendor-free:
// samples cross it as `const void*` to the domain type of the endpoint's topic, and each backend
// turns the TopicId back into its typed templates with visit_topic(). Not for services.
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "bus/bus_config.hpp"
#include "bus/peer_report.hpp"
#include "bus/qos_profile.hpp"
#include "bus/stats.hpp"
#include "bus/topics.hpp"

namespace qvsim::bus {

/// What a participant is actually configured with, read back from the vendor's objects where
/// the vendor allows it (the network-rule test checks this).
struct TransportReport final {
  BackendKind backend = BackendKind::inproc;
  std::vector<std::string> interfaces;  ///< addresses the participant is restricted to
  bool builtin_transports = false;      ///< Fast DDS built-ins (UDP on every interface, SHM)
  bool shared_memory = false;
  std::string vendor_config;  ///< Cyclone: the XML given to dds_create_domain
};

namespace detail {

/// Where a backend reader hands each decoded sample (ReaderCore<T> implements it).
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// *sample is the domain type of the reader's topic; called from vendor threads.
  virtual void deliver(const void* sample) = 0;
};

/// Where a raw reader hands each sample in its serialized form (bus/cdr_codec.hpp).
class RawSampleSink {
 public:
  virtual ~RawSampleSink() = default;
  /// Called from vendor threads; `cdr` is valid only during the call.
  virtual void deliver(std::span<const std::uint8_t> cdr) = 0;
};

class WriterEndpoint {
 public:
  virtual ~WriterEndpoint() = default;
  /// *sample is the domain type of the writer's topic. False if the vendor did not take it.
  virtual bool write(const void* sample) = 0;
  /// Adds the vendor's counters (deadline, liveliness, matches).
  virtual void fill(WriterStats& stats) const = 0;
  /// Until every matched reader has acknowledged every sample written so far (true) or `bound`
  /// has passed (false). A best-effort writer's samples need no acknowledgment.
  virtual bool wait_acknowledged(std::chrono::milliseconds bound) = 0;
};

class ReaderEndpoint {
 public:
  virtual ~ReaderEndpoint() = default;
  virtual void fill(ReaderStats& stats) const = 0;
};

/// One participant. Its endpoints keep the vendor participant alive, so the Bus may go first.
class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::unique_ptr<WriterEndpoint> create_writer(TopicId topic, const TopicQos& qos) = 0;
  /// After this returns, samples of matched writers reach sink until the endpoint is destroyed;
  /// no delivery is in progress or starts once the endpoint's destructor has returned.
  virtual std::unique_ptr<ReaderEndpoint> create_reader(TopicId topic, const TopicQos& qos,
                                                        std::shared_ptr<SampleSink> sink) = 0;
  /// As create_reader, but samples arrive serialized and undecoded: on Fast DDS and Cyclone the
  /// payload exactly as received, on the in-process bus encode_cdr of the sample.
  virtual std::unique_ptr<ReaderEndpoint> create_raw_reader(TopicId topic, const TopicQos& qos,
                                                            std::shared_ptr<RawSampleSink> sink) = 0;
  virtual TransportReport transport() const = 0;
  /// The remote participants this one discovered, in the order found. Fast DDS reports them
  /// (and their authentication); Cyclone's and the in-process backend report none.
  virtual std::vector<PeerReport> peers() const { return {}; }
};

}  // namespace detail
}  // namespace qvsim::bus
