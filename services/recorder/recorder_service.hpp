#pragma once
// The recorder service (docs/recording.md): every qvsim topic, on either vendor, into one MCAP
// file that Foxglove and our own tools read — crash-safe, with exact loss accounting.
//
// What it writes (libs/mcap/mcap_writer.hpp for the file layout and the crash-safety argument):
//  * one channel per topic (bus::topic_name), schema encoding "omgidl", schema name the IDL type's
//    scoped name (bus::type_name), schema data the whole idl/qvsim.idl (bus::idl_schema_text);
//  * message encoding "cdr": each sample's serialized payload exactly as the vendor received it,
//    encapsulation header included (Bus::raw_reader); sequence = header.seq (low 32 bits),
//    publish time = header.wall_time_ns (the writer's stamp), log time = receipt (system clock);
//    a payload that does not decode is recorded all the same (publish time = log time) and counted;
//  * metadata "qvsim.scenario" {path, yaml} and "qvsim.versions" at the start, "qvsim.recorder"
//    (the counts below) at a clean close.
// Chunks are closed at least every flush_period (1 s) — also when traffic stops, since the
// writer thread wakes every 100 ms — so a kill -9 loses at most the last second; each is
// compressed as options.writer.compression says (the process: the scenario's
// recording.compression, or --compression).
//
// Loss accounting: one SequenceTracker per (topic, source): seqs missing between the first and
// last seen of each writer incarnation, late arrivals subtracted — `lost` on topics whose QoS
// promises every sample (reliable keep_all), `missing_allowed` on the others (qvsim/status keeps
// only its latest sample); samples the recorder itself had to drop (queue full: the disk could
// not keep up) are counted as queue_dropped.
// At most kMaxTrackedWriters sources per topic are tracked (a qvsim run has one or two per topic):
// on an open bus anyone may publish under ever new source names, and the trackers must not grow
// without bound. Samples of the sources beyond are still recorded, counted as `untracked`, and
// logged once per topic.
//
// Threads: the vendors' threads only copy each payload with its receipt time into a bounded queue;
// one thread (run()) decodes headers, tracks and writes. On stop it keeps draining until no sample
// has arrived for drain_quiet (bounded by drain_max), then closes the file.
#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <set>
#include <memory>
#include <mutex>
#include <condition_variable>
#include <stop_token>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/logger.h>

#include "bus/bus.hpp"
#include "bus/cdr_codec.hpp"
#include "core/json_fields.hpp"
#include "core/sim_scenario.hpp"
#include "mcap/mcap_writer.hpp"
#include "recorder/sequence_tracker.hpp"

namespace qvsim::services {

struct RecorderOptions final {
  std::filesystem::path file = "run.mcap";
  mcap::WriterOptions writer{};
  std::string scenario_path;  ///< for the metadata
  std::string scenario_yaml;  ///< the scenario text as run
  std::size_t max_queue = 100'000;  ///< samples between the vendor threads and the writer
  std::chrono::milliseconds drain_quiet{300};
  std::chrono::milliseconds drain_max{3000};
  std::chrono::seconds progress_period{10};
  std::set<bus::TopicId> expect_writers;  ///< topics that must have a matched writer before
  std::filesystem::path matched_file;     ///< ... this file is written (empty: no file)
};

struct TopicRecord final {
  std::uint64_t messages = 0;     ///< written to the file (duplicates included: what crossed the bus)
  std::uint64_t bytes = 0;        ///< payload bytes written
  /// Sequence gaps, over all writers, on a topic whose QoS promises every sample (reliable and
  /// keep_all): a real loss.
  std::uint64_t lost = 0;
  /// Sequence gaps on a topic whose QoS does not (keep_last or best_effort, e.g. qvsim/status):
  /// the writer's history replaced them or the network dropped them, as that QoS allows.
  std::uint64_t missing_allowed = 0;
  std::uint64_t late = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t before_start = 0;
  std::uint64_t undecodable = 0;
  std::uint64_t queue_dropped = 0;
  std::uint64_t untracked = 0;    ///< samples of sources beyond kMaxTrackedWriters (recorded, not tracked)
  std::uint32_t writers = 0;      ///< distinct sources tracked
  std::uint32_t restarts = 0;     ///< writer incarnations after the first
  std::uint32_t matched_writers = 0;  ///< the vendor's count when recording stopped
};

struct RecorderSummary final {
  bool ok = true;
  std::string error;
  std::vector<std::filesystem::path> files;
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t chunks = 0;
  std::uint64_t lost = 0;             ///< TopicRecord::lost + queue_dropped, every topic
  std::uint64_t missing_allowed = 0;  ///< TopicRecord::missing_allowed, every topic
  double wall_time_s = 0.0;
  std::map<std::string, TopicRecord> topics;  ///< by topic name, every topic present
  std::map<std::string, SequenceTracker> writers;  ///< by "topic source"
};

template <core::FieldsOf<TopicRecord> S, class Visit>
void fields(S& r, Visit& v) {
  v("messages", r.messages);
  v("bytes", r.bytes);
  v("lost", r.lost);
  v("missing_allowed", r.missing_allowed);
  v("late", r.late);
  v("duplicates", r.duplicates);
  v("before_start", r.before_start);
  v("undecodable", r.undecodable);
  v("queue_dropped", r.queue_dropped);
  v("untracked", r.untracked);
  v("writers", r.writers);
  v("restarts", r.restarts);
  v("matched_writers", r.matched_writers);
}

/// The files as one comma-separated text ("run.mcap,run_001.mcap").
struct RecordingFilesCodec final {
  static core::Json to(const std::vector<std::filesystem::path>& files);
  static bool from(const core::Json& in, std::vector<std::filesystem::path>& files);
};

/// {"topic source": {"received", "lost", "restarts"}, ...}: the sequence trackers' figures.
core::Json writers_json(const std::map<std::string, SequenceTracker>& writers);

/// recorder.json's members ("ok" is the envelope's, run_service_main), for writing and reading
/// back (core/json_fields.hpp). The per-writer trackers and the error are written only.
template <core::FieldsOf<RecorderSummary> S, class Visit>
void fields(S& s, Visit& v) {
  v("files", s.files, RecordingFilesCodec{});
  v("messages", s.messages);
  v("bytes", s.bytes);
  v("chunks", s.chunks);
  v("lost", s.lost);
  v("missing_allowed", s.missing_allowed);
  v("wall_time_s", s.wall_time_s);
  v("topics", s.topics);
  v.derived("writers", writers_json(s.writers));
  v.derived("error", s.error.empty() ? std::nullopt : std::optional<std::string>(s.error));
}

class RecorderService final {
 public:
  static constexpr std::uint32_t kMaxTrackedWriters = 64;  ///< per topic

  /// Opens the file, writes schemas, channels and the start metadata, and subscribes to every
  /// topic: once this returns, every sample that reaches the participant is recorded. Throws
  /// std::system_error (file) or bus::BusError.
  RecorderService(const bus::Bus& bus, std::shared_ptr<spdlog::logger> log, RecorderOptions options);
  ~RecorderService();
  RecorderService(const RecorderService&) = delete;
  RecorderService& operator=(const RecorderService&) = delete;

  /// Records until stop, then drains and closes the file.
  RecorderSummary run(std::stop_token stop);

 private:
  struct Pending final {
    bus::TopicId topic;
    std::uint64_t log_time_ns;
    bus::CdrBytes cdr;
  };

  void enqueue(bus::TopicId topic, std::span<const std::uint8_t> cdr);
  std::deque<Pending> wait_for_samples(std::chrono::milliseconds timeout);
  void write(const Pending& p);
  /// Loss accounting for one decoded sample (at most kMaxTrackedWriters sources per topic).
  void track(const std::string& topic, TopicRecord& record, const messages::Header& h);
  void log_progress(std::chrono::steady_clock::time_point start);
  void check_expected_writers(std::chrono::steady_clock::time_point start);
  void finish();

  std::shared_ptr<spdlog::logger> log_;
  RecorderOptions options_;
  mcap::McapWriter writer_;
  std::map<bus::TopicId, mcap::ChannelId> channels_;
  std::array<bool, bus::kTopicCount> every_sample_{};  // the topic's QoS promises every sample
  RecorderSummary summary_;
  bool expectations_met_ = false;

  std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<Pending> queue_;
  std::array<std::uint64_t, bus::kTopicCount> queue_dropped_{};
  std::vector<bus::RawReader> readers_;  // last: destroyed first, so no callback outlives the rest
};

/// The writer's chunk compression for a scenario's recording.compression.
mcap::Compression chunk_compression(core::RecordingCompression c);

/// {"ok", "files", "messages", "bytes", "chunks", "lost", "wall_time_s", "topics": {name: {...}}}
core::Json to_json(const RecorderSummary& summary);

}  // namespace qvsim::services
