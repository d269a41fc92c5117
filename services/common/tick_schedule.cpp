#include "common/tick_schedule.hpp"

namespace qvsim::services {

TickSchedule::TickSchedule(const core::SimScenario& scenario)
    : tick_s_(scenario.dynamics.tick_s), last_tick_(core::ticks_per(scenario.duration_s, scenario.dynamics.tick_s)) {}

}  // namespace qvsim::services
