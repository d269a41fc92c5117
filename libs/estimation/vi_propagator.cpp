#include "estimation/vi_propagator.hpp"

#include <algorithm>
#include <stdexcept>

namespace qvsim::estimation {
namespace {

physics::SpacecraftModel torque_free_body(const TorqueFreeModel& model) {
  physics::SpacecraftModel body;
  body.inertia_B = model.inertia_B();
  return body;
}

physics::VariationalOptions with_transition_matrix() {
  physics::VariationalOptions options;
  options.compute_transition_matrix = true;
  return options;
}

}  // namespace

ViPropagator::ViPropagator(const TorqueFreeModel& model, ViPropagatorOptions options)
    : options_(options), integrator_(torque_free_body(model), with_transition_matrix()) {
  if (!(options.h_max_s > 0.0) || !(options.max_step_rotation_rad > 0.0)) {
    throw std::invalid_argument("vi propagator: h_max and the rotation guard must be > 0");
  }
}

Prediction ViPropagator::propagate(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s) {
  int n = substep_count(dt_s, options_.h_max_s);
  const double rate = omega_BN_B.norm();
  if (rate > 0.0) {
    n = std::max(n, substep_count(dt_s, options_.max_step_rotation_rad / rate));
  }
  const double h = dt_s / n;
  physics::AttitudeState start;
  start.q_BN = q_BN;
  start.omega_BN_B = omega_BN_B;
  integrator_.reset(start);

  Prediction out;
  out.Phi.setIdentity();
  out.substeps = 0;
  for (int i = 0; i < n; ++i) {
    out.substeps += integrator_.advance(h).substeps;
    out.Phi = integrator_.transition_matrix() * out.Phi;
  }
  out.q_BN = integrator_.state().q_BN;
  out.omega_BN_B = integrator_.state().omega_BN_B;
  return out;
}

}  // namespace qvsim::estimation
