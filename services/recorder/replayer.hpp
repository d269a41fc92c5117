#pragma once
// Replay of a recording (docs/recording.md): the recorded samples of chosen topics published
// again, decoded from their CDR and written unchanged (Writer::write_raw: the recorded headers,
// seq and stamps included, no re-validation), in log-time order with the recorded spacing divided
// by `rate` (rate 0: as fast as the bus takes them). Replaying the measurement topics of a
// lockstep recording into a fresh estimator therefore reproduces the recorded estimates exactly
// (tests/system/replay_test.cpp): the estimator's outputs depend on the measurements, not on
// when they arrive.
//
// The bus should use the recording's QoS set (metadata qvsim.versions/qos_set; qvsim replay does
// so) so that its writers match the original run's readers.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <stop_token>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "bus/bus.hpp"
#include "bus/cdr_codec.hpp"
#include "core/json_file.hpp"
#include "mcap/mcap_reader.hpp"

namespace qvsim::services {

struct RecordedSample final {
  bus::TopicId topic = bus::TopicId::state;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  bus::CdrBytes cdr;
};

struct Recording final {
  std::vector<RecordedSample> samples;  ///< qvsim topics only, in log-time order (stable)
  std::map<std::string, mcap::KeyValues> metadata;
  std::uint64_t foreign_messages = 0;  ///< on channels that are not qvsim topics (skipped)
  mcap::ScanStatus status;
};

/// Reads a recording's parts in order as one (mcap/split_parts.hpp: a split recording is FILE and
/// mcap::recording_parts(FILE)); strict mode throws mcap::McapError (offset and reason, naming
/// the part) on any defect.
Recording read_recording(const std::vector<std::filesystem::path>& parts, mcap::ReadMode mode = mcap::ReadMode::strict);

/// "state", "qvsim/state", "measurement/vector", "measurements" (both measurement topics), ...
/// Throws std::invalid_argument naming the unknown entry.
std::set<bus::TopicId> parse_topic_list(const std::string& list);

struct ReplaySummary final {
  std::map<std::string, std::uint64_t> published;  ///< by topic
  std::uint64_t undecodable = 0;
  std::uint64_t refused = 0;  ///< the vendor did not take a sample
  double wall_time_s = 0.0;
  double max_lag_s = 0.0;     ///< worst delay behind the recorded schedule
  bool stopped = false;
};

class Replayer final {
 public:
  /// Makes one writer per topic in `topics` that the recording holds.
  Replayer(const bus::Bus& bus, std::shared_ptr<spdlog::logger> log, const Recording& recording,
           std::set<bus::TopicId> topics);

  /// Waits up to `timeout` until every writer has at least n matched readers; false otherwise.
  bool wait_for_readers(std::uint32_t n, std::chrono::nanoseconds timeout) const;

  ReplaySummary run(double rate, std::stop_token stop);

 private:
  struct AnyWriter;
  std::shared_ptr<spdlog::logger> log_;
  const Recording& recording_;
  std::set<bus::TopicId> topics_;
  std::map<bus::TopicId, std::shared_ptr<AnyWriter>> writers_;
};

core::Json to_json(const ReplaySummary& summary);

}  // namespace qvsim::services
