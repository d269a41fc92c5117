#include "common/rejection_report.hpp"

#include <numeric>

namespace qvsim::services {

bool worth_logging(std::uint64_t count) { return count <= 10 || count % 1000 == 0; }

core::Json reasons_json(const messages::ReasonCounts& counts) {
  core::Json out = core::Json::object();
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] != 0) {
      out[messages::reason_name(static_cast<messages::Reason>(i))] = counts[i];
    }
  }
  return out;
}

std::uint64_t total(const messages::ReasonCounts& counts) {
  return std::accumulate(counts.begin(), counts.end(), std::uint64_t{0});
}

}  // namespace qvsim::services
