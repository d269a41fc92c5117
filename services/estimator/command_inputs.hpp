#pragma once
// What the estimator knows the dynamics applied, tick by tick, from the commands of qvsim/command as
// the controller sent them (issue 15; mekf_spec §6.2): the known inputs of each tick j, for
// estimation::InputSchedule. It mirrors dynamics_service.hpp's step:
//   held(j)  = the command with the largest apply_tick ≤ j (the last to arrive among equal ones;
//              none yet: zero torques) — the zero-order hold;
//   τ_w(j)   = ReactionWheels::feasible(held.wheel_torques, h) from the momenta h(t_j);
//   u(j)     = {τ_ext_B = held.torque_B, h_wheels_B = G h(t_j), ḣ_wheels_B = G τ_w(j)};
//   h(t_{j+1}) = ReactionWheels::advance(τ_w(j), h)
// with the scenario's wheels and initial momenta (common/scenario_wheels.hpp), the same calls in
// the same order, so in lockstep the mirrored momenta are the dynamics' bit for bit.
// Not mirrored: the scenario's torque disturbance (not a command: the process noise covers it) and,
// in real time, which tick a command really took effect on (the dynamics applies it on arrival,
// and zeroes the torques when commands go stale; the mirror takes apply_tick at its word).
//
// A command for a tick before the window (forget_before) is refused: its effect on the kept
// momenta can no longer be recomputed.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <vector>

#include "core/sim_scenario.hpp"
#include "estimation/error_state_propagator.hpp"
#include "messages/actuator_command.hpp"
#include "physics/reaction_wheels.hpp"

namespace qvsim::services {

class CommandInputs final {
 public:
  /// Throws std::invalid_argument as scenario_wheels() does.
  explicit CommandInputs(const core::SimScenario& scenario);

  /// Takes a command with one wheel torque per wheel (std::invalid_argument otherwise). Returns
  /// the first tick whose inputs it changes (its apply_tick), or nullopt if that tick is before
  /// the window (too late; ignored).
  std::optional<std::uint64_t> add(const messages::ActuatorCommand& command);
  /// The inputs of ticks [first, end), first ≥ first_tick() (std::out_of_range otherwise).
  std::vector<estimation::KnownInputs> inputs(std::uint64_t first, std::uint64_t end);
  /// The wheel momenta h(t_j) at the start of tick j ≥ first_tick().
  Eigen::VectorXd momenta_at(std::uint64_t tick);
  /// Keeps ticks ≥ tick (and the command held there) only.
  void forget_before(std::uint64_t tick);
  std::uint64_t first_tick() const { return base_; }

 private:
  struct Tick {
    Eigen::VectorXd momenta;  // h(t_j)
    estimation::KnownInputs inputs;
    Eigen::VectorXd torques;  // τ_w(j)
  };
  void compute_to(std::uint64_t end);  // ticks_ covers [base_, end)
  const messages::ActuatorCommand* held(std::uint64_t tick) const;

  std::vector<physics::ReactionWheel> wheels_;
  double tick_s_;
  std::uint64_t base_ = 0;
  Eigen::VectorXd base_momenta_;  // h(t_base)
  std::deque<Tick> ticks_;        // from base_
  std::map<std::uint64_t, messages::ActuatorCommand> commands_;  // by apply_tick
};

}  // namespace qvsim::services
