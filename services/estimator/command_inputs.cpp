#include "estimator/command_inputs.hpp"

#include <stdexcept>
#include <string>

#include "common/scenario_wheels.hpp"

namespace qvsim::services {

CommandInputs::CommandInputs(const core::SimScenario& scenario)
    : wheels_(wheel_models(scenario)),
      tick_s_(scenario.dynamics.tick_s),
      base_momenta_(scenario_wheels(scenario).momenta()) {}

std::optional<std::uint64_t> CommandInputs::add(const messages::ActuatorCommand& command) {
  if (command.wheel_torques.size() != static_cast<Eigen::Index>(wheels_.size())) {
    throw std::invalid_argument("command inputs: " + std::to_string(command.wheel_torques.size()) +
                                " wheel torques for " + std::to_string(wheels_.size()) + " wheels");
  }
  const std::uint64_t a = command.apply_tick;
  if (a < base_) {
    return std::nullopt;
  }
  commands_.insert_or_assign(a, command);
  if (a - base_ < ticks_.size()) {
    ticks_.resize(a - base_);
  }
  return a;
}

const messages::ActuatorCommand* CommandInputs::held(std::uint64_t tick) const {
  auto it = commands_.upper_bound(tick);
  return it == commands_.begin() ? nullptr : &std::prev(it)->second;
}

void CommandInputs::compute_to(std::uint64_t end) {
  while (base_ + ticks_.size() < end) {
    const std::uint64_t j = base_ + ticks_.size();
    physics::ReactionWheels w(wheels_, ticks_.empty() ? base_momenta_ : ticks_.back().momenta);
    if (!ticks_.empty()) {
      w.advance(ticks_.back().torques, tick_s_);
    }
    const messages::ActuatorCommand* c = held(j);
    const Eigen::VectorXd commanded =
        c != nullptr ? c->wheel_torques : Eigen::VectorXd::Zero(static_cast<Eigen::Index>(wheels_.size()));
    Tick t;
    t.momenta = w.momenta();
    t.torques = w.feasible(commanded, tick_s_).torques_N_m;
    t.inputs.tau_ext_B = c != nullptr ? c->torque_B : Eigen::Vector3d::Zero();
    t.inputs.h_wheels_B = w.h_wheels_B();
    t.inputs.h_wheels_rate_B = w.h_dot_wheels_B(t.torques);
    ticks_.push_back(std::move(t));
  }
}

std::vector<estimation::KnownInputs> CommandInputs::inputs(std::uint64_t first, std::uint64_t end) {
  if (first < base_) {
    throw std::out_of_range("command inputs: tick " + std::to_string(first) + " is before the window (" +
                            std::to_string(base_) + ")");
  }
  compute_to(end);
  std::vector<estimation::KnownInputs> out;
  for (std::uint64_t j = first; j < end; ++j) {
    out.push_back(ticks_[j - base_].inputs);
  }
  return out;
}

Eigen::VectorXd CommandInputs::momenta_at(std::uint64_t tick) {
  if (tick < base_) {
    throw std::out_of_range("command inputs: tick " + std::to_string(tick) + " is before the window");
  }
  compute_to(tick + 1);
  return ticks_[tick - base_].momenta;
}

void CommandInputs::forget_before(std::uint64_t tick) {
  if (tick <= base_) {
    return;
  }
  base_momenta_ = momenta_at(tick);
  ticks_.erase(ticks_.begin(), ticks_.begin() + static_cast<std::ptrdiff_t>(tick - base_));
  base_ = tick;
  // The command held at the new base stays; the ones it superseded go.
  const auto keep = commands_.upper_bound(tick);
  if (keep != commands_.begin()) {
    commands_.erase(commands_.begin(), std::prev(keep));
  }
}

}  // namespace qvsim::services
