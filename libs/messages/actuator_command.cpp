#include "messages/actuator_command.hpp"

#include "messages/checks.hpp"

namespace qvsim::messages {

Verdict validate(const ActuatorCommand& c, const ValidationLimits& limits) {
  const Verdict v =
      checks::first_failure(validate(c.header, limits), checks::bounded(c.torque_B, limits.max_torque_N_m, "torque_B"));
  if (!v.ok()) {
    return v;
  }
  if (static_cast<std::size_t>(c.wheel_torques.size()) > kMaxWheels) {
    return Verdict::fail(Reason::bad_size, "wheel_torques");
  }
  if (!c.wheel_torques.allFinite()) {
    return Verdict::fail(Reason::non_finite, "wheel_torques");
  }
  if (c.wheel_torques.size() > 0 && c.wheel_torques.cwiseAbs().maxCoeff() > limits.max_torque_N_m) {
    return Verdict::fail(Reason::out_of_range, "wheel_torques");
  }
  if (c.apply_tick < c.header.tick) {
    return Verdict::fail(Reason::inconsistent, "apply_tick");
  }
  return Verdict::pass();
}

}  // namespace qvsim::messages
