#include "recorder/replayer.hpp"

#include "mcap/split_parts.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <variant>

namespace qvsim::services {
namespace {

using Clock = std::chrono::steady_clock;

template <class T>
using WriterOf = bus::Writer<T>;

}  // namespace

/// A Writer of any topic type.
struct Replayer::AnyWriter final {
  std::variant<WriterOf<messages::TruthState>, WriterOf<messages::VectorMeasurement>,
               WriterOf<messages::GyroMeasurement>, WriterOf<messages::ActuatorCommand>,
               WriterOf<messages::AttitudeEstimate>, WriterOf<messages::ServiceStatus>, WriterOf<messages::Event>,
               WriterOf<messages::FaultCommand>>
      writer;
};

Recording read_recording(const std::vector<std::filesystem::path>& parts, mcap::ReadMode mode) {
  const mcap::FileContents contents = mcap::read_parts(parts, mode);
  Recording out;
  out.status = contents.status;
  for (const mcap::Metadata& m : contents.metadata) {
    out.metadata[m.name] = m.metadata;
  }
  std::map<mcap::ChannelId, bus::TopicId> topics;
  for (const auto& [id, channel] : contents.channels) {
    if (const auto topic = bus::topic_from_name(channel.topic); topic && channel.message_encoding == "cdr") {
      topics[id] = *topic;
    }
  }
  for (const mcap::Message& m : contents.messages) {
    const auto it = topics.find(m.channel_id);
    if (it == topics.end()) {
      ++out.foreign_messages;
      continue;
    }
    out.samples.push_back(RecordedSample{it->second, m.log_time_ns, m.publish_time_ns, m.data});
  }
  std::stable_sort(out.samples.begin(), out.samples.end(),
                   [](const RecordedSample& a, const RecordedSample& b) { return a.log_time_ns < b.log_time_ns; });
  return out;
}

std::set<bus::TopicId> parse_topic_list(const std::string& list) {
  std::set<bus::TopicId> out;
  std::stringstream items(list);
  for (std::string item; std::getline(items, item, ',');) {
    if (item == "measurements") {
      out.insert(bus::TopicId::vector_measurement);
      out.insert(bus::TopicId::gyro_measurement);
      continue;
    }
    auto topic = bus::topic_from_name(item);
    if (!topic) {
      topic = bus::topic_from_name("qvsim/" + item);
    }
    if (!topic) {
      throw std::invalid_argument("unknown topic '" + item +
                                  "' (state, measurement/vector, measurement/gyro, measurements, command, estimate, "
                                  "status, event, fault, or the full qvsim/... names)");
    }
    out.insert(*topic);
  }
  return out;
}

Replayer::Replayer(const bus::Bus& bus, std::shared_ptr<spdlog::logger> log, const Recording& recording,
                   std::set<bus::TopicId> topics)
    : log_(std::move(log)), recording_(recording), topics_(std::move(topics)) {
  for (const RecordedSample& s : recording_.samples) {
    if (topics_.contains(s.topic) && !writers_.contains(s.topic)) {
      writers_[s.topic] = bus::visit_topic(s.topic, [&](auto tag) {
        using T = typename decltype(tag)::type;
        return std::make_shared<AnyWriter>(AnyWriter{bus.writer<T>()});
      });
    }
  }
}

bool Replayer::wait_for_readers(std::uint32_t n, std::chrono::nanoseconds timeout) const {
  const auto deadline = Clock::now() + timeout;
  for (const auto& [topic, w] : writers_) {
    const auto left = std::max(std::chrono::nanoseconds(0), deadline - Clock::now());
    if (!std::visit([&](const auto& writer) { return writer.wait_for_readers(n, left); }, w->writer)) {
      return false;
    }
  }
  return true;
}

ReplaySummary Replayer::run(double rate, std::stop_token stop) {
  ReplaySummary summary;
  const Clock::time_point start = Clock::now();
  Clock::time_point next_progress = start + std::chrono::seconds(1);
  std::optional<std::uint64_t> first_log;
  std::uint64_t sent = 0;
  for (const RecordedSample& s : recording_.samples) {
    if (stop.stop_requested()) {
      summary.stopped = true;
      break;
    }
    const auto w = writers_.find(s.topic);
    if (w == writers_.end()) {
      continue;
    }
    if (!first_log) {
      first_log = s.log_time_ns;
    }
    if (rate > 0.0) {
      const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(static_cast<double>(s.log_time_ns - *first_log) /
                                                                 1e9 / rate));
      std::this_thread::sleep_until(due);
      summary.max_lag_s = std::max(summary.max_lag_s, std::chrono::duration<double>(Clock::now() - due).count());
    }
    const bool ok = bus::visit_topic(s.topic, [&](auto tag) {
      using T = typename decltype(tag)::type;
      const std::optional<T> sample = bus::decode_cdr<T>(s.cdr);
      if (!sample) {
        ++summary.undecodable;
        return true;
      }
      return std::get<WriterOf<T>>(w->second->writer).write_raw(*sample);
    });
    if (!ok) {
      ++summary.refused;
    } else {
      ++summary.published[std::string(bus::topic_name(s.topic))];
      ++sent;
    }
    if (Clock::now() >= next_progress) {
      log_->info("replayed {} samples", sent);
      next_progress += std::chrono::seconds(1);
    }
  }
  summary.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

core::Json to_json(const ReplaySummary& s) {
  core::Json published = core::Json::object();
  for (const auto& [topic, n] : s.published) {
    published[topic] = n;
  }
  core::Json out = core::Json::object();
  out["published"] = published;
  out["undecodable"] = s.undecodable;
  out["refused"] = s.refused;
  out["wall_time_s"] = s.wall_time_s;
  out["max_lag_s"] = s.max_lag_s;
  out["stopped"] = s.stopped;
  return out;
}

}  // namespace qvsim::services
