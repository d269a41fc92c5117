#include "common/scenario_wheels.hpp"

#include <vector>

namespace qvsim::services {

std::vector<physics::ReactionWheel> wheel_models(const core::SimScenario& scenario) {
  std::vector<physics::ReactionWheel> wheels;
  wheels.reserve(scenario.spacecraft.wheels.size());
  for (const core::WheelConfig& w : scenario.spacecraft.wheels) {
    wheels.push_back(physics::ReactionWheel{w.axis_B, w.max_torque_N_m, w.max_momentum_N_m_s});
  }
  return wheels;
}

physics::ReactionWheels scenario_wheels(const core::SimScenario& scenario) {
  return physics::ReactionWheels(wheel_models(scenario), scenario.initial.wheel_momenta_N_m_s);
}

}  // namespace qvsim::services
