#pragma once
// The "textbook" first-order prediction EKF-Eu of mekf_spec §6.1, kept so that the Fig. 9
// experiment can show what a first-order mean does at low sample rates:
//   q̂⁺ = q̂ ⊗ exp(ω̂ Δt)  (zero-order-hold attitude),   ω̂⁺ = ω̂ + Δt f(ω̂)  (explicit Euler),
//   Φ = 1 + F(ω̂) Δt,   one step per interval whatever Δt.
#include "estimation/error_state_propagator.hpp"
#include "estimation/torque_free_model.hpp"

namespace qvsim::estimation {

class EulerPropagator final : public ErrorStatePropagator {
 public:
  explicit EulerPropagator(const TorqueFreeModel& model) : model_(model) {}

  std::string_view name() const override { return "euler"; }
  Prediction propagate(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s) override;

 private:
  TorqueFreeModel model_;
};

}  // namespace qvsim::estimation
