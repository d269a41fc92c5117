#include "messages/truth_state.hpp"

#include "messages/checks.hpp"

namespace qvsim::messages {

Verdict validate(const TruthState& s, const ValidationLimits& limits) {
  const Verdict v = checks::first_failure(validate(s.header, limits),
                                          checks::unit_quaternion(s.q_BN, limits.quaternion_norm_tolerance, "q_BN"),
                                          checks::bounded(s.omega_BN_B, limits.max_rate_rad_s, "omega_BN_B"),
                                          checks::bounded(s.h_wheels_B, limits.max_momentum_N_m_s, "h_wheels_B"),
                                          checks::bounded(s.omega_DN_B, limits.max_rate_rad_s, "omega_DN_B"),
                                          checks::in_range(s.energy_J, 0.0, limits.max_energy_J, "energy_J"),
                                          checks::bounded(s.H_N, limits.max_momentum_N_m_s, "H_N"));
  if (!v.ok()) {
    return v;
  }
  if (!s.has_damper && !s.omega_DN_B.isZero(0.0)) {
    return Verdict::fail(Reason::inconsistent, "omega_DN_B");
  }
  return Verdict::pass();
}

}  // namespace qvsim::messages
