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

TEST(TickSchedule, TheTickOfAStampIsTheOneItWasMadeFrom) {
  const TickSchedule schedule(three_rates());
  for (const std::uint64_t k : {0ULL, 1ULL, 29ULL, 30ULL, 12345ULL, 30000ULL}) {
    EXPECT_EQ(schedule.tick_of(schedule.time_of(k)), k);
  }
}

TEST(TickSchedule, AllSensorsSampleOnTheMultiplesOfTheirPeriodsLeastCommonMultiple) {
  SimScenario s = three_rates();  // vectors every 10 and 70 ticks
  EXPECT_EQ(TickSchedule(s).all_sensors_every(), 70u);
  s.sensors.gyro = GyroConfig{};
  s.sensors.gyro->period_s = 0.04;  // 4 ticks
  EXPECT_EQ(TickSchedule(s).all_sensors_every(), 140u);
  s.sensors.vectors.clear();
  s.sensors.gyro.reset();
  EXPECT_EQ(TickSchedule(s).all_sensors_every(), 1u);
}

TEST(TickSchedule, ALockstepKillWaitsForTheNextTickOnWhichEverySensorSamples) {
  SimScenario s = three_rates();  // every sensor samples on the multiples of 70 ticks (0.7 s)
  s.dynamics.lockstep = true;
  FaultSpec kill;
  kill.type = messages::FaultKind::kill;
  kill.at_s = 0.0;
  EXPECT_EQ(lockstep_fault_tick(s, kill), 0u);
  kill.at_s = 0.7;
  EXPECT_EQ(lockstep_fault_tick(s, kill), 70u);
  kill.at_s = 0.71;
  EXPECT_EQ(lockstep_fault_tick(s, kill), 140u);
  kill.at_s = 18.9;  // 1890 ticks = 27 · 70: on such a tick already (18.9 / 0.01 is 1889.9999999999998)
  EXPECT_EQ(lockstep_fault_tick(s, kill), 1890u);
  FaultSpec delay = kill;
  delay.type = messages::FaultKind::delay;
  EXPECT_FALSE(lockstep_fault_tick(s, delay).has_value());
  s.dynamics.lockstep = false;
  EXPECT_FALSE(lockstep_fault_tick(s, kill).has_value());
}

}  // namespace
}  // namespace qvsim::core
