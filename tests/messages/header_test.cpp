#include "messages/header.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

Header good() {
  Header h;
  h.seq = 1;
  h.tick = 0;
  h.sim_time_s = 0.0;
  h.wall_time_ns = 1'767'225'600'000'000'000;  // 2026-01-01T00:00:00Z
  h.source = "dynamics";
  return h;
}

TEST(Header, AcceptsAFreshlyStampedHeader) { EXPECT_TRUE(validate(good(), {}).ok()); }

TEST(Header, RejectsEachDefectWithItsReason) {
  const ValidationLimits limits;
  Header h = good();
  h.seq = 0;
  EXPECT_EQ(validate(h, limits).reason, Reason::bad_header);
  h = good();
  h.source.clear();
  EXPECT_EQ(validate(h, limits).reason, Reason::bad_header);
  h = good();
  h.source = std::string(kMaxSourceChars + 1, 's');
  EXPECT_EQ(validate(h, limits).reason, Reason::bad_header);
  h = good();
  h.sim_time_s = -1e-9;
  EXPECT_EQ(validate(h, limits).reason, Reason::bad_timestamp);
  h = good();
  h.sim_time_s = std::nan("");
  EXPECT_EQ(validate(h, limits).reason, Reason::bad_timestamp);
  h = good();
  h.sim_time_s = 2.0 * limits.max_sim_time_s;
  EXPECT_EQ(validate(h, limits).reason, Reason::bad_timestamp);
  h = good();
  h.wall_time_ns = 0;  // never stamped
  EXPECT_EQ(validate(h, limits).reason, Reason::bad_timestamp);
  h = good();
  h.wall_time_ns = limits.max_wall_time_ns + 1;
  const Verdict v = validate(h, limits);
  EXPECT_EQ(v.reason, Reason::bad_timestamp);
  EXPECT_EQ(v.field, "header.wall_time_ns");
}

TEST(Header, LimitsAreInclusive) {
  const ValidationLimits limits;
  Header h = good();
  h.source = std::string(kMaxSourceChars, 's');
  h.sim_time_s = limits.max_sim_time_s;
  h.wall_time_ns = limits.min_wall_time_ns;
  EXPECT_TRUE(validate(h, limits).ok());
}

}  // namespace
}  // namespace qvsim::messages
