// The tick schedule: every period of a scenario as whole ticks, the run's last tick, and which
// ticks a service acts on — including periods whose quotient by the tick is not exact in binary.
#include "core/tick_schedule.hpp"

#include <gtest/gtest.h>

namespace qvsim::core {
namespace {

SimScenario three_rates() {
  SimScenario s;
  s.duration_s = 300.0;
  s.dynamics.tick_s = 0.01;
  s.dynamics.status_period_s = 1.0;
  s.estimator.output_period_s = 0.1;
  s.controller.period_s = 0.3;  // 0.3 / 0.01 = 29.999999999999996 in doubles
  s.sensors.vectors.resize(2);
  s.sensors.vectors[0].period_s = 0.1;
  s.sensors.vectors[1].period_s = 0.7;
  return s;
}

TEST(TickSchedule, EveryPeriodIsAWholeNumberOfTicks) {
  SimScenario s = three_rates();
  const TickSchedule schedule(s);
  EXPECT_EQ(schedule.last_tick(), 30000u);
  EXPECT_EQ(schedule.estimate_every(), 10u);
  EXPECT_EQ(schedule.control_every(), 30u);
  EXPECT_EQ(schedule.status_every(), 100u);
  EXPECT_EQ(schedule.vector_every(0), 10u);
  EXPECT_EQ(schedule.vector_every(1), 70u);
  EXPECT_FALSE(schedule.gyro_every().has_value());
  s.sensors.gyro = GyroConfig{};
  s.sensors.gyro->period_s = 0.02;
  EXPECT_EQ(TickSchedule(s).gyro_every(), 2u);
  EXPECT_THROW(static_cast<void>(schedule.vector_every(2)), std::out_of_range);
}

TEST(TickSchedule, TimesAreTickTimesTheTickAndDueTicksAreMultiples) {
  const TickSchedule schedule(three_rates());
  EXPECT_EQ(schedule.time_of(0), 0.0);
  EXPECT_EQ(schedule.time_of(12345), 12345 * 0.01);
  EXPECT_TRUE(TickSchedule::due(0, 30));
  EXPECT_TRUE(TickSchedule::due(90, 30));
  EXPECT_FALSE(TickSchedule::due(91, 30));
  EXPECT_EQ(TickSchedule::last_due(91, 30), 90u);
  EXPECT_EQ(TickSchedule::last_due(90, 30), 90u);
  EXPECT_EQ(TickSchedule::last_due(29, 30), 0u);
}

}  // namespace
}  // namespace qvsim::core
