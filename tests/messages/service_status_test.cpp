#include "messages/service_status.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

ServiceStatus good() {
  ServiceStatus s;
  s.header = {2, 100, 10.0, 1'767'225'600'000'000'000, "estimator"};
  s.mode = ServiceMode::running;
  s.heartbeat = 2;
  s.tick_jitter_rms_s = 1e-4;
  s.tick_jitter_max_s = 3e-4;
  return s;
}

TEST(ServiceStatus, AcceptsEveryMode) {
  for (std::uint32_t m = 0; m <= static_cast<std::uint32_t>(ServiceMode::failed); ++m) {
    ServiceStatus s = good();
    s.mode = static_cast<ServiceMode>(m);
    EXPECT_TRUE(validate(s).ok()) << m;
  }
}

TEST(ServiceStatus, RejectsEachDefectWithItsReasonAndField) {
  ServiceStatus s = good();
  s.header.source.clear();
  EXPECT_EQ(validate(s).reason, Reason::bad_header);

  s = good();
  s.mode = static_cast<ServiceMode>(6);
  EXPECT_EQ(validate(s).reason, Reason::unknown_code);
  EXPECT_EQ(validate(s).field, "mode");

  s = good();
  s.tick_jitter_rms_s = std::nan("");
  EXPECT_EQ(validate(s).reason, Reason::non_finite);

  s = good();
  s.tick_jitter_max_s = -1e-3;
  EXPECT_EQ(validate(s).reason, Reason::out_of_range);

  s = good();
  s.tick_jitter_max_s = 4000.0;
  EXPECT_EQ(validate(s).reason, Reason::out_of_range);
  EXPECT_EQ(validate(s).field, "tick_jitter_max_s");

  s = good();
  s.tick_jitter_rms_s = 4e-4;  // RMS above the maximum it averages
  EXPECT_EQ(validate(s).reason, Reason::inconsistent);
}

}  // namespace
}  // namespace qvsim::messages
