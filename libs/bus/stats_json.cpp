#include "bus/stats_json.hpp"

#include <string>

namespace qvsim::bus {

core::Json ReasonCountsCodec::to(const messages::ReasonCounts& counts) {
  core::Json out = core::Json::object();
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] != 0) {
      out[std::string(messages::reason_name(static_cast<messages::Reason>(i)))] = counts[i];
    }
  }
  return out;
}

bool ReasonCountsCodec::from(const core::Json& in, messages::ReasonCounts& counts) {
  if (!in.is_object()) {
    return false;
  }
  messages::ReasonCounts read{};
  for (const auto& [name, count] : in.items()) {
    std::size_t i = 0;
    while (i < read.size() && messages::reason_name(static_cast<messages::Reason>(i)) != name) {
      ++i;
    }
    if (i == read.size() || !count.is_number_unsigned()) {
      return false;
    }
    read[i] = count.get<std::uint64_t>();
  }
  counts = read;
  return true;
}

std::optional<std::string> last_rejection_text(const ReaderStats& stats) {
  if (stats.last_rejection.ok()) {
    return std::nullopt;
  }
  return std::string(messages::reason_name(stats.last_rejection.reason)) + " (" +
         std::string(stats.last_rejection.field) + ")";
}

}  // namespace qvsim::bus
