#include "messages/gyro_measurement.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

GyroMeasurement good() {
  GyroMeasurement m;
  m.header = {9, 10, 1.0, 1'767'225'600'000'000'000, "sensors"};
  m.sensor_id = 1;
  m.omega_m_B = {0.07, -0.09, 0.1};
  m.sigma_v = 1e-4;
  m.sigma_u = 1e-6;
  return m;
}

TEST(GyroMeasurement, AcceptsAReading) { EXPECT_TRUE(validate(good()).ok()); }

TEST(GyroMeasurement, RejectsEachDefectWithItsReasonAndField) {
  GyroMeasurement m = good();
  m.header.source = "bad\x01name";
  EXPECT_EQ(validate(m).reason, Reason::bad_header);

  m = good();
  m.omega_m_B.x() = std::nan("");
  EXPECT_EQ(validate(m).reason, Reason::non_finite);
  EXPECT_EQ(validate(m).field, "omega_m_B");

  m = good();
  m.omega_m_B = {12.0, 12.0, 12.0};  // |ω| = 20.8 rad/s > 20
  EXPECT_EQ(validate(m).reason, Reason::out_of_range);

  m = good();
  m.sigma_v = -1e-4;
  EXPECT_EQ(validate(m).reason, Reason::out_of_range);
  EXPECT_EQ(validate(m).field, "sigma_v");

  m = good();
  m.sigma_u = std::nan("");
  EXPECT_EQ(validate(m).reason, Reason::non_finite);
  EXPECT_EQ(validate(m).field, "sigma_u");
}

}  // namespace
}  // namespace qvsim::messages
