#include "recorder/recorder_service.hpp"

#include <fmt/format.h>

#include <fstream>
#include <numeric>

#include "bus/cdr_codec.hpp"
#include "bus/idl_schema.hpp"
#include "bus/versions.hpp"

namespace qvsim::services {
namespace {

using Clock = std::chrono::steady_clock;

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

}  // namespace

RecorderService::RecorderService(const bus::Bus& bus, std::shared_ptr<spdlog::logger> log, RecorderOptions options)
    : log_(std::move(log)), options_(std::move(options)), writer_(options_.file, options_.writer) {
  writer_.write_metadata("qvsim.scenario", {{"path", options_.scenario_path}, {"yaml", options_.scenario_yaml}});
  mcap::KeyValues versions;
  for (const auto& [name, version] : bus::library_versions()) {
    versions.emplace(name, version);
  }
  versions.emplace("backend", std::string(bus::backend_name(bus.config().backend)));
  versions.emplace("qos_set", bus.qos().set == bus::QosSet::lockstep ? "lockstep" : "realtime");
  writer_.write_metadata("qvsim.versions", versions);
  for (const bus::TopicId topic : bus::kAllTopics) {
    const bus::TopicQos& qos = bus.qos()[topic];
    every_sample_[bus::index_of(topic)] =
        qos.reliability == bus::Reliability::reliable && qos.history == bus::History::keep_all;
    const mcap::SchemaId schema = writer_.add_omgidl_schema(std::string(bus::type_name(topic)), bus::idl_schema_text());
    channels_[topic] = writer_.add_channel(std::string(bus::topic_name(topic)), schema, "cdr");
    summary_.topics[std::string(bus::topic_name(topic))] = TopicRecord{};
  }
  for (const bus::TopicId topic : bus::kAllTopics) {
    readers_.push_back(
        bus.raw_reader(topic, [this, topic](std::span<const std::uint8_t> cdr) { enqueue(topic, cdr); }));
  }
  log_->info("recording every topic to {} ({}; chunks flushed every {} ms)", options_.file.string(),
             bus::backend_name(bus.config().backend),
             std::chrono::duration_cast<std::chrono::milliseconds>(options_.writer.flush_period).count());
}

RecorderService::~RecorderService() { readers_.clear(); }

void RecorderService::enqueue(bus::TopicId topic, std::span<const std::uint8_t> cdr) {
  const std::uint64_t t = now_ns();
  {
    const std::lock_guard lock(mutex_);
    if (queue_.size() >= options_.max_queue) {
      ++queue_dropped_[bus::index_of(topic)];
      return;
    }
    queue_.push_back(Pending{topic, t, bus::CdrBytes(cdr.begin(), cdr.end())});
  }
  arrived_.notify_one();
}

std::deque<RecorderService::Pending> RecorderService::wait_for_samples(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  arrived_.wait_for(lock, timeout, [this] { return !queue_.empty(); });
  std::deque<Pending> out;
  out.swap(queue_);
  return out;
}

void RecorderService::write(const Pending& p) {
  const std::string name(bus::topic_name(p.topic));
  TopicRecord& record = summary_.topics[name];
  std::uint64_t publish_ns = p.log_time_ns;
  std::uint32_t sequence = 0;
  if (const auto sample = bus::decode_cdr(p.topic, p.cdr)) {
    const messages::Header& h = bus::header_of(*sample);
    if (h.wall_time_ns > 0) {
      publish_ns = static_cast<std::uint64_t>(h.wall_time_ns);
    }
    sequence = static_cast<std::uint32_t>(h.seq);
    track(name, record, h);
  } else {
    ++record.undecodable;
    log_->warn("{}: a {}-byte payload that does not decode as {}; recorded as received", name, p.cdr.size(),
               bus::type_name(p.topic));
  }
  writer_.write_message(channels_.at(p.topic), sequence, p.log_time_ns, publish_ns, p.cdr);
  ++record.messages;
  record.bytes += p.cdr.size();
}

void RecorderService::track(const std::string& topic, TopicRecord& record, const messages::Header& h) {
  const std::string key = topic + " " + h.source;
  auto it = summary_.writers.find(key);
  if (it == summary_.writers.end()) {
    if (record.writers >= kMaxTrackedWriters) {
      if (record.untracked++ == 0) {
        log_->warn("{}: more than {} sources; samples of '{}' and any further ones are recorded but not "
                   "tracked for loss",
                   topic, kMaxTrackedWriters, h.source);
      }
      return;
    }
    it = summary_.writers.emplace(key, SequenceTracker{}).first;
    ++record.writers;
    log_->debug("new writer on {}: {}", topic, h.source);
  }
  if (it->second.observe(h.seq) == SequenceTracker::Arrival::restart) {
    log_->info("{} on {} restarted (seq 1 again)", h.source, topic);
  }
}

void RecorderService::check_expected_writers(Clock::time_point start) {
  if (expectations_met_ || options_.matched_file.empty()) {
    return;
  }
  for (const bus::RawReader& reader : readers_) {
    if (options_.expect_writers.contains(reader.topic()) && reader.stats().matched_writers == 0) {
      return;
    }
  }
  expectations_met_ = true;
  std::ofstream(options_.matched_file) << "matched\n";
  log_->info("matched a writer on every expected topic after {:.0f} ms",
             1e3 * std::chrono::duration<double>(Clock::now() - start).count());
}

void RecorderService::log_progress(Clock::time_point start) {
  const mcap::WriterProgress w = writer_.progress();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::uint64_t lost = 0;
  for (const auto& [key, tracker] : summary_.writers) {
    lost += tracker.lost();
  }
  log_->info("recorded {} messages ({:.2f} MB, {} chunks) in {:.0f} s; lost {}", w.messages_written,
             static_cast<double>(w.file_bytes + w.buffered_bytes) / 1e6, w.chunks_flushed, wall, lost);
}

RecorderSummary RecorderService::run(std::stop_token stop) {
  const Clock::time_point start = Clock::now();
  Clock::time_point next_progress = start + options_.progress_period;
  try {
    while (!stop.stop_requested()) {
      for (const Pending& p : wait_for_samples(std::chrono::milliseconds(100))) {
        write(p);
      }
      writer_.flush_if_due();
      check_expected_writers(start);
      if (Clock::now() >= next_progress) {
        log_progress(start);
        next_progress += options_.progress_period;
      }
    }
    // Samples still in flight (a reliable repair, the last status): drain until quiet.
    const Clock::time_point drain_end = Clock::now() + options_.drain_max;
    Clock::time_point last_arrival = Clock::now();
    while (Clock::now() < drain_end && Clock::now() - last_arrival < options_.drain_quiet) {
      const std::deque<Pending> batch = wait_for_samples(std::chrono::milliseconds(50));
      if (!batch.empty()) {
        last_arrival = Clock::now();
      }
      for (const Pending& p : batch) {
        write(p);
      }
    }
    for (const bus::RawReader& reader : readers_) {
      summary_.topics[std::string(bus::topic_name(reader.topic()))].matched_writers = reader.stats().matched_writers;
    }
    readers_.clear();  // no callback after this
    for (const Pending& p : wait_for_samples(std::chrono::milliseconds(0))) {
      write(p);
    }
    finish();
  } catch (const std::exception& e) {
    summary_.ok = false;
    summary_.error = e.what();
    log_->error("recording failed: {} (the file stays readable up to its last complete chunk: qvsim mcap recover)",
                e.what());
  }
  summary_.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return summary_;
}

void RecorderService::finish() {
  for (const bus::TopicId topic : bus::kAllTopics) {
    summary_.topics[std::string(bus::topic_name(topic))].queue_dropped = queue_dropped_[bus::index_of(topic)];
  }
  for (const auto& [key, tracker] : summary_.writers) {
    const std::string topic = key.substr(0, key.find(' '));
    TopicRecord& record = summary_.topics[topic];
    (every_sample_[bus::index_of(*bus::topic_from_name(topic))] ? record.lost : record.missing_allowed) +=
        tracker.lost();
    record.late += tracker.late();
    record.duplicates += tracker.duplicates();
    record.before_start += tracker.before_start();
    record.restarts += tracker.restarts();
  }
  mcap::KeyValues counts;
  for (const auto& [name, r] : summary_.topics) {
    summary_.messages += r.messages;
    summary_.bytes += r.bytes;
    summary_.lost += r.lost + r.queue_dropped;
    summary_.missing_allowed += r.missing_allowed;
    counts.emplace(name, fmt::format("messages={} lost={} missing_allowed={} late={} duplicates={} "
                                     "before_start={} undecodable={} queue_dropped={} untracked={} writers={} "
                                     "restarts={}",
                                     r.messages, r.lost, r.missing_allowed, r.late, r.duplicates, r.before_start,
                                     r.undecodable, r.queue_dropped, r.untracked, r.writers, r.restarts));
  }
  writer_.write_metadata("qvsim.recorder", counts);
  writer_.close();
  const mcap::WriterProgress w = writer_.progress();
  summary_.chunks = w.chunks_flushed;
  summary_.files = writer_.paths();
  log_->info("closed {}: {} messages, {:.2f} MB of payload, {} chunks, {} lost, {} missing as their QoS allows",
             options_.file.string(), summary_.messages, static_cast<double>(summary_.bytes) / 1e6, summary_.chunks,
             summary_.lost, summary_.missing_allowed);
}

mcap::Compression chunk_compression(core::RecordingCompression c) {
  switch (c) {
    case core::RecordingCompression::zstd: return mcap::Compression::zstd;
    case core::RecordingCompression::lz4: return mcap::Compression::lz4;
    case core::RecordingCompression::none: break;
  }
  return mcap::Compression::none;
}

core::Json RecordingFilesCodec::to(const std::vector<std::filesystem::path>& files) {
  std::string text;
  for (const auto& f : files) {
    text += (text.empty() ? "" : ",") + f.string();
  }
  return text;
}

bool RecordingFilesCodec::from(const core::Json& in, std::vector<std::filesystem::path>& files) {
  if (!in.is_string()) {
    return false;
  }
  files.clear();
  const std::string text = in.get<std::string>();
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    files.emplace_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return true;
}

core::Json writers_json(const std::map<std::string, SequenceTracker>& writers) {
  core::Json out = core::Json::object();
  for (const auto& [key, tracker] : writers) {
    out[key] = core::Json{{"received", tracker.received()}, {"lost", tracker.lost()}, {"restarts", tracker.restarts()}};
  }
  return out;
}

core::Json to_json(const RecorderSummary& s) { return core::write_fields(s); }

}  // namespace qvsim::services
