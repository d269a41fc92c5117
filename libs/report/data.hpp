#pragma once
// What `qvsim report` reads out of a recording (docs/recording.md): one linear scan of the MCAP
// file — or of every part of a split recording in order, as one (mcap/split_parts.hpp) — with
// libs/mcap's validating reader, every message of a qvsim topic decoded with bus::decode_cdr and
// judged by messages::validate, kept per topic with its MCAP log and publish times, plus the
// run's metadata.
//
// A message is kept only if it decodes and its validator passes (what a bus reader would hand
// a service); every other one is counted on its channel and the first few are listed with the
// reason, so the report can say what it left out without ever plotting it. A channel whose topic
// is not a qvsim topic is counted and not decoded. A channel of a qvsim topic must say message
// encoding "cdr" and, if it has a schema, name the topic's type (bus::type_name); otherwise its
// messages count as decode failures, since the bytes are not what decode_cdr reads.
//
// Strict mode: the scan throws mcap::McapError (offset, reason) at the first problem, including
// a file that ends before its Footer, and nothing is returned. Tolerant mode returns what the
// valid prefix holds and says where the scan stopped in `status`.
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "bus/topics.hpp"
#include "mcap/mcap_reader.hpp"

namespace qvsim::report {

/// A kept sample with the times the MCAP Message record carries.
template <class T>
struct Received final {
  using Sample = T;
  T sample;
  std::uint64_t log_time_ns = 0;      ///< recorder receipt
  std::uint64_t publish_time_ns = 0;  ///< the sample's header.wall_time_ns
};

/// One channel of the file and what became of its messages.
struct ChannelTally final {
  std::string topic;
  std::string schema_name;  ///< "" without a schema
  std::string message_encoding;
  std::optional<bus::TopicId> id;    ///< nullopt: not a qvsim topic (counted, not decoded)
  std::uint64_t messages = 0;        ///< Message records on the channel
  std::uint64_t kept = 0;            ///< decoded and valid
  std::uint64_t decode_failures = 0; ///< did not decode (or the channel's encoding/schema is not ours)
  std::uint64_t invalid = 0;         ///< decoded, but the topic's validator refused it
  std::uint64_t first_log_time_ns = 0;
  std::uint64_t last_log_time_ns = 0;
  /// (log − publish) time of every message on the channel, ms: the recording latency.
  std::vector<double> latency_ms;
};

/// A message left out of the report, and why.
struct Rejected final {
  std::string topic;
  std::uint64_t file_offset = 0;  ///< of its Message record (in its part of a split recording)
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::string reason;
};

struct Recording final {
  std::filesystem::path file;               ///< the first part
  std::vector<std::filesystem::path> parts;  ///< every part read, in order (file alone if not split)
  std::vector<Received<messages::TruthState>> truth;
  std::vector<Received<messages::VectorMeasurement>> vectors;
  std::vector<Received<messages::GyroMeasurement>> gyros;
  std::vector<Received<messages::ActuatorCommand>> commands;
  std::vector<Received<messages::AttitudeEstimate>> estimates;
  std::vector<Received<messages::ServiceStatus>> statuses;
  std::vector<Received<messages::Event>> events;
  std::vector<Received<messages::FaultCommand>> faults;

  std::map<mcap::ChannelId, ChannelTally> channels;
  std::uint64_t messages = 0;              ///< every Message record
  std::uint64_t rejected_count = 0;        ///< decode failures + invalid, all channels
  std::vector<Rejected> rejected;          ///< the first kMaxListedRejections of them
  std::vector<mcap::Metadata> metadata;    ///< file order
  std::optional<mcap::Statistics> statistics;  ///< the summary sections', if every part has one
  std::uint64_t chunks = 0;
  mcap::ScanStatus status;  ///< of all parts together (PartsReader::status)

  /// The "yaml" entry of the first "qvsim.scenario" metadata record, if any.
  std::optional<std::string> scenario_yaml() const;
  /// The entries of the first metadata record called `name`, if any.
  std::optional<mcap::KeyValues> metadata_named(const std::string& name) const;
};

inline constexpr std::size_t kMaxListedRejections = 20;

/// Calls fn(v) with the kept samples of topic `id`, v a (const) std::vector<Received<T>>&.
template <class R, class Fn>
requires std::same_as<std::remove_const_t<R>, Recording>
decltype(auto) visit_series(R& r, bus::TopicId id, Fn&& fn) {
  switch (id) {
    case bus::TopicId::state:
      return fn(r.truth);
    case bus::TopicId::vector_measurement:
      return fn(r.vectors);
    case bus::TopicId::gyro_measurement:
      return fn(r.gyros);
    case bus::TopicId::command:
      return fn(r.commands);
    case bus::TopicId::estimate:
      return fn(r.estimates);
    case bus::TopicId::status:
      return fn(r.statuses);
    case bus::TopicId::event:
      return fn(r.events);
    case bus::TopicId::fault:
      break;
  }
  return fn(r.faults);
}

/// Called now and then during the scan with the bytes read so far and the size of all parts.
using ScanProgress = std::function<void(std::uint64_t bytes_done, std::uint64_t bytes_total)>;

/// Scans and decodes the parts of one recording in order (mcap::recording_parts lists a split
/// one's). Throws std::system_error if a part cannot be opened, mcap::McapError for a bad file
/// (strict mode: any problem, its reason naming the part; tolerant mode: a first part that is
/// not MCAP at all).
Recording load_recording(const std::vector<std::filesystem::path>& parts, mcap::ReadMode mode,
                         const ScanProgress& progress = {});
/// load_recording of `file` alone.
Recording load_recording(const std::filesystem::path& file, mcap::ReadMode mode, const ScanProgress& progress = {});

}  // namespace qvsim::report
