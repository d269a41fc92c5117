#include "estimation/vi_propagator.hpp"

#include <algorithm>
#include <stdexcept>

#include "physics/signal.hpp"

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
  return propagate_known(q_BN, omega_BN_B, dt_s, KnownInputs{});
}

Prediction ViPropagator::propagate_known(const physics::Quat& q_BN, const Eigen::Vector3d& omega_BN_B, double dt_s,
                                         const KnownInputs& u) {
  if (!u.is_finite()) {
    throw std::invalid_argument("vi propagator: known inputs (tau_ext_B, h_wheels_B, h_wheels_rate_B) must be finite");
  }
  int n = substep_count(dt_s, options_.h_max_s);
  const double rate = omega_BN_B.norm();
  if (rate > 0.0) {
    n = std::max(n, substep_count(dt_s, options_.max_step_rotation_rad / rate));
  }
  const double h = dt_s / n;
  physics::AttitudeState start;
  start.t_s = 0.0;  // the interval's own clock: the inputs' ramp starts here
  start.q_BN = q_BN;
  start.omega_BN_B = omega_BN_B;
  // Zero signals leave the integrator's inputs inactive: the torque-free arithmetic, bit for bit.
  integrator_.set_inputs(physics::Signal3::ramp(u.h_wheels_B, u.h_wheels_rate_B, 0.0),
                         physics::Signal3::constant(u.tau_ext_B));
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
