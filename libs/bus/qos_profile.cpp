#include "bus/qos_profile.hpp"

#include "core/yaml_config.hpp"

namespace qvsim::bus {
namespace {

constexpr long kMaxDepth = 10000;
constexpr long kMaxSamples = 1000000;

std::chrono::milliseconds positive_ms(const core::ConfigMap& map, std::string_view key) {
  const long ms = map.integer(key, 1);
  return std::chrono::milliseconds(ms);
}

TopicQos read_topic(const core::ConfigMap& map) {
  map.allow_only(
      {"reliability", "history", "depth", "max_samples", "durability", "deadline_ms", "liveliness_lease_ms",
       "max_blocking_ms"});
  TopicQos qos;
  qos.reliability = map.choice("reliability", {"best_effort", "reliable"}) == "reliable" ? Reliability::reliable
                                                                                         : Reliability::best_effort;
  qos.history = map.choice("history", {"keep_last", "keep_all"}) == "keep_all" ? History::keep_all : History::keep_last;
  if (qos.history == History::keep_last) {
    if (map.contains("max_samples")) {
      map.fail("max_samples", "only for history keep_all (keep_last takes depth)");
    }
    const long depth = map.integer("depth", 1);
    if (depth > kMaxDepth) {
      map.fail("depth", "must be at most " + std::to_string(kMaxDepth));
    }
    qos.depth = static_cast<std::int32_t>(depth);
  } else {
    if (map.contains("depth")) {
      map.fail("depth", "only for history keep_last (keep_all takes max_samples)");
    }
    const long max_samples = map.integer("max_samples", 1);
    if (max_samples > kMaxSamples) {
      map.fail("max_samples", "must be at most " + std::to_string(kMaxSamples));
    }
    qos.max_samples = static_cast<std::int32_t>(max_samples);
  }
  qos.durability = map.choice("durability", {"volatile", "transient_local"}) == "transient_local"
                       ? Durability::transient_local
                       : Durability::volatile_only;
  if (map.contains("deadline_ms")) {
    qos.deadline = positive_ms(map, "deadline_ms");
  }
  if (map.contains("liveliness_lease_ms")) {
    qos.liveliness_lease = positive_ms(map, "liveliness_lease_ms");
  }
  if (map.contains("max_blocking_ms")) {
    qos.max_blocking = positive_ms(map, "max_blocking_ms");
  }
  return qos;
}

QosProfile read_profile(const core::ConfigMap& root, QosSet set) {
  root.allow_only({"version", "sets"});
  if (root.integer("version", 1) != 1) {
    root.fail("version", "unsupported QoS file version (this build reads version 1)");
  }
  const core::ConfigMap sets = root.map("sets");
  sets.allow_only({"realtime", "lockstep"});
  const core::ConfigMap topics = sets.map(qos_set_name(set));
  topics.allow_only(messages::topic_names());
  QosProfile profile;
  profile.set = set;
  profile.source = root.source();
  for (const TopicId id : kAllTopics) {
    profile.topics[index_of(id)] = read_topic(topics.map(topic_name(id)));
  }
  return profile;
}

}  // namespace

std::string_view qos_set_name(QosSet set) { return set == QosSet::lockstep ? "lockstep" : "realtime"; }

QosProfile QosProfile::load_file(const std::string& path, QosSet set) {
  return read_profile(core::ConfigMap::load_file(path), set);
}

QosProfile QosProfile::parse(const std::string& text, const std::string& source_name, QosSet set) {
  return read_profile(core::ConfigMap::parse(text, source_name), set);
}

QosProfile QosProfile::built_in(QosSet set) {
  return parse(std::string(built_in_qos_yaml()), "<built-in qvsim_qos.yaml>", set);
}

}  // namespace qvsim::bus
