// A reader's and a writer's counters as JSON: only the reasons that occurred, by name.
#include "bus/stats_json.hpp"

#include <string>

#include <gtest/gtest.h>

namespace qvsim::bus {
namespace {

TEST(StatsJson, ReaderStatsListOnlyReasonsThatOccurred) {
  ReaderStats stats;
  stats.accepted = 5;
  stats.rejected[static_cast<std::size_t>(messages::Reason::non_finite)] = 2;
  stats.last_rejection = messages::Verdict::fail(messages::Reason::non_finite, "torque_B");
  const std::string text = reader_json(stats).dump();
  EXPECT_NE(text.find(R"("accepted":5,"rejected_total":2,"rejected":{"non_finite":2})"), std::string::npos) << text;
  EXPECT_NE(text.find(R"j("last_rejection":"non_finite (torque_B)")j"), std::string::npos) << text;
}

TEST(StatsJson, WriterStatsCountRefusalsByReason) {
  WriterStats stats;
  stats.published = 7;
  stats.refused[static_cast<std::size_t>(messages::Reason::non_finite)] = 3;
  const std::string text = writer_json(stats).dump();
  EXPECT_NE(text.find(R"("published":7,"refused_total":3,"refused":{"non_finite":3})"), std::string::npos) << text;
}

}  // namespace
}  // namespace qvsim::bus
