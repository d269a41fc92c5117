#pragma once
// The one place a scenario's wheels (core::WheelConfig) become the physics model's
// (physics::ReactionWheel): the dynamics service and the controller build their wheels here, so
// that in lockstep both hold the same model (libs/physics does not use libs/core).
#include <vector>

#include "core/sim_scenario.hpp"
#include "physics/reaction_wheels.hpp"

namespace qvsim::services {

/// The scenario's wheels (spacecraft.wheels) as the physics model's, in order.
std::vector<physics::ReactionWheel> wheel_models(const core::SimScenario& scenario);

/// The scenario's wheels with its initial momenta (spacecraft.wheels, initial.wheel_momenta).
/// Throws std::invalid_argument if the momenta are not one per wheel.
physics::ReactionWheels scenario_wheels(const core::SimScenario& scenario);

}  // namespace qvsim::services
