#include "common/rejection_report.hpp"

#include <numeric>

namespace qvsim::services {

bool worth_logging(std::uint64_t count) { return count <= 10 || count % 1000 == 0; }

std::uint64_t total(const messages::ReasonCounts& counts) {
  return std::accumulate(counts.begin(), counts.end(), std::uint64_t{0});
}

}  // namespace qvsim::services
