#pragma once
// RK4 prediction of the dynamics-driven MEKF (mekf_spec §6.1). The mean is classical RK4 on
// (q, ω) with q as four free components, normalised after every substep; the substep is
// h = Δt / n, n = substep_count(Δt, h_max) (h_max = ∞: one step per interval).
//
// Transition matrix, two choices:
//   first_order   Φ = 1 + F(ω̂_k) Δt over the whole interval, F frozen at its start (EKF-E1, EKF-Es)
//   variational   per substep, RK4 on Φ̇ = F(ω(t)) Φ using the mean's own stage rates
//                 (ω₂ = ω + h/2 k₁, ω₃ = ω + h/2 k₂, ω₄ = ω + h k₃):
//                   K₁ = F(ω), K₂ = F(ω₂)(1 + h/2 K₁), K₃ = F(ω₃)(1 + h/2 K₂), K₄ = F(ω₄)(1 + h K₃)
//                   Φ_sub = 1 + h/6 (K₁ + 2K₂ + 2K₃ + K₄),   Φ = Φ_n ⋯ Φ₁      (EKF-D1, EKF-Ds)
// The ω-block of the variational Φ is the exact derivative of the RK4 ω-map; the δθ rows are
// the RK4 discretisation of the continuous error dynamics, O(h⁵) from the derivative of the map.
#include <limits>

#include "estimation/error_state_propagator.hpp"
#include "estimation/torque_free_model.hpp"

namespace qvsim::estimation {

enum class Rk4Transition { first_order, variational };

struct Rk4PropagatorOptions final {
  double h_max_s = 0.1;  ///< > 0; std::numeric_limits<double>::infinity() = one step per interval
  Rk4Transition transition = Rk4Transition::variational;
};

class Rk4Propagator final : public ErrorStatePropagator {
 public:
  /// Throws std::invalid_argument for h_max ≤ 0.
  Rk4Propagator(const TorqueFreeModel& model, Rk4PropagatorOptions options);

  std::string_view name() const override { return "rk4"; }
  Prediction propagate(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s) override;

 private:
  TorqueFreeModel model_;
  Rk4PropagatorOptions options_;
};

}  // namespace qvsim::estimation
