#pragma once
// The checks a run applies to every result before it uses or writes it (issue 15: a propagation
// must stop with a reason rather than write inf, NaN or a nonsensical attitude). An integrator
// throws IntegrationError for what it detects itself (a Newton failure, a non-finite RK4 stage);
// these catch the rest, whichever integrator produced the result:
//   - a non-finite t, q, ω, ω_D, energy or inertial momentum (an ω near 1e154 is finite, but its
//     energy ½ ω·I ω is not);
//   - | |q| − 1 | > Propagator::quaternion_norm_tolerance(): the method's own bound (round-off for
//     the VI and the midpoint rule, truncation error for RK4 and RK45, which do not renormalise);
//   - one step of a fixed-step method (not adaptive(), not split) of more than 90°: h·|ω| > π/2
//     (ω before or after the step), or a turn of the attitude by more than 90°. That is past any
//     integrator's accuracy. The VI refuses such a step itself and splits it (vi_spec §7 item 4);
//     RK4 and the midpoint rule return it, the midpoint rule with |q| and the energy exact but
//     turned by 4 atan(h|ω|/4) instead of h|ω| (180° at h|ω| = 4, and then aliased: measured
//     between the attitudes it looks like less, hence the test on h·|ω|).
#include <optional>
#include <string>

#include "physics/propagator.hpp"

namespace qvsim::physics {

/// Why the propagator's current state is not a usable result, or nullopt.
std::optional<std::string> unusable_state(const Propagator& propagator);

/// The same for the state one advance() produced from `before`, with `report` that advance's
/// report: also the per-step rotation for fixed-step methods.
std::optional<std::string> unusable_step(const AttitudeState& before, const Propagator& propagator,
                                         const StepReport& report);

}  // namespace qvsim::physics
