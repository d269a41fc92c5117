#include "core/tick_schedule.hpp"

#include <algorithm>
#include <numeric>

namespace qvsim::core {

TickSchedule::TickSchedule(const SimScenario& scenario)
    : tick_s_(scenario.dynamics.tick_s),
      last_tick_(ticks_per(scenario.duration_s, tick_s_)),
      estimate_every_(ticks_per(scenario.estimator.output_period_s, tick_s_)),
      control_every_(ticks_per(scenario.controller.period_s, tick_s_)),
      status_every_(ticks_per(scenario.dynamics.status_period_s, tick_s_)) {
  for (const VectorSensorConfig& v : scenario.sensors.vectors) {
    vector_every_.push_back(ticks_per(v.period_s, tick_s_));
    all_sensors_every_ = std::lcm(all_sensors_every_, std::max<std::uint64_t>(1, vector_every_.back()));
  }
  if (scenario.sensors.gyro) {
    gyro_every_ = ticks_per(scenario.sensors.gyro->period_s, tick_s_);
    all_sensors_every_ = std::lcm(all_sensors_every_, std::max<std::uint64_t>(1, *gyro_every_));
  }
}

}  // namespace qvsim::core
