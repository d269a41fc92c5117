#include "report/data.hpp"

#include <type_traits>
#include <utility>
#include <variant>

#include "bus/cdr_codec.hpp"
#include "mcap/split_parts.hpp"

namespace qvsim::report {
namespace {

// Why no message of this channel can be decoded as its topic's type, or "" if they can.
std::string channel_problem(const ChannelTally& c) {
  if (c.message_encoding != "cdr") {
    return "channel message encoding '" + c.message_encoding + "', expected 'cdr'";
  }
  if (!c.schema_name.empty() && c.schema_name != bus::type_name(*c.id)) {
    return "channel schema '" + c.schema_name + "', expected '" + std::string(bus::type_name(*c.id)) + "'";
  }
  return "";
}

class Loader final {
 public:
  using RecordAt = mcap::RecordAt;
  explicit Loader(Recording& r) : r_(r) {}

  void operator()(const RecordAt& at) {
    std::visit([&](const auto& record) { on(record, at); }, at.record);
  }

 private:
  void on(const mcap::Schema& s, const RecordAt&) { schemas_[s.id] = s.name; }
  void on(const mcap::Channel& c, const RecordAt&) {
    ChannelTally& t = r_.channels[c.id];
    t.topic = c.topic;
    t.message_encoding = c.message_encoding;
    const auto schema = schemas_.find(c.schema_id);
    t.schema_name = schema == schemas_.end() ? "" : schema->second;
    t.id = bus::topic_from_name(c.topic);
  }
  void on(const mcap::Chunk&, const RecordAt&) { ++r_.chunks; }
  void on(const mcap::Metadata& m, const RecordAt&) { r_.metadata.push_back(m); }
  void on(const mcap::Message& m, const RecordAt& at) {
    ++r_.messages;
    // The reader guarantees the channel was defined before the message.
    ChannelTally& c = r_.channels.at(m.channel_id);
    if (c.messages == 0) {
      c.first_log_time_ns = m.log_time_ns;
    }
    ++c.messages;
    c.last_log_time_ns = m.log_time_ns;
    // In integers: as doubles, epoch nanoseconds (~1.7e18) are 256 ns apart.
    const auto latency_ns = static_cast<std::int64_t>(m.log_time_ns - m.publish_time_ns);
    c.latency_ms.push_back(static_cast<double>(latency_ns) * 1e-6);
    if (!c.id) {
      return;  // not a qvsim topic: counted only
    }
    if (const std::string problem = channel_problem(c); !problem.empty()) {
      ++c.decode_failures;
      reject(c, m, at, problem);
      return;
    }
    visit_series(r_, *c.id, [&](auto& kept) {
      using T = typename std::remove_reference_t<decltype(kept)>::value_type::Sample;
      std::optional<T> sample = bus::decode_cdr<T>(m.data);
      if (!sample) {
        ++c.decode_failures;
        reject(c, m, at, "does not decode as " + std::string(bus::type_name(*c.id)) + " (" +
                             std::to_string(m.data.size()) + " bytes)");
        return;
      }
      if (const messages::Verdict v = messages::validate(*sample); !v.ok()) {
        ++c.invalid;
        reject(c, m, at, "decodes but is invalid: " + std::string(messages::reason_name(v.reason)) + " (" +
                             std::string(v.field) + ")");
        return;
      }
      ++c.kept;
      kept.push_back({std::move(*sample), m.log_time_ns, m.publish_time_ns});
    });
  }
  template <class Other>
  void on(const Other&, const RecordAt&) {}  // indexes, footer, ...: the reader has checked them

  void reject(const ChannelTally& c, const mcap::Message& m, const RecordAt& at, std::string reason) {
    ++r_.rejected_count;
    if (r_.rejected.size() < kMaxListedRejections) {
      r_.rejected.push_back({c.topic, at.offset, m.sequence, m.log_time_ns, std::move(reason)});
    }
  }

  Recording& r_;
  std::map<mcap::SchemaId, std::string> schemas_;
};

}  // namespace

std::optional<std::string> Recording::scenario_yaml() const {
  const std::optional<mcap::KeyValues> kv = metadata_named("qvsim.scenario");
  if (!kv || !kv->contains("yaml")) {
    return std::nullopt;
  }
  return kv->at("yaml");
}

std::optional<mcap::KeyValues> Recording::metadata_named(const std::string& name) const {
  for (const mcap::Metadata& m : metadata) {
    if (m.name == name) {
      return m.metadata;
    }
  }
  return std::nullopt;
}

Recording load_recording(const std::vector<std::filesystem::path>& parts, mcap::ReadMode mode,
                         const ScanProgress& progress) {
  Recording r;
  r.file = parts.at(0);
  r.parts = parts;
  mcap::PartsReader reader(parts, mode);
  Loader loader(r);
  while (std::optional<mcap::RecordAt> at = reader.next()) {
    loader(*at);
    if (progress && !at->in_chunk) {
      progress(reader.bytes_before_part() + at->offset + at->length, reader.total_bytes());
    }
  }
  r.status = reader.status();
  r.statistics = reader.statistics();
  if (progress) {
    progress(r.status.valid_bytes, r.status.file_size);
  }
  return r;
}

Recording load_recording(const std::filesystem::path& file, mcap::ReadMode mode, const ScanProgress& progress) {
  return load_recording(std::vector<std::filesystem::path>{file}, mode, progress);
}

}  // namespace qvsim::report
