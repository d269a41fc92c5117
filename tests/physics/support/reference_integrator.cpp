#include "physics/support/reference_integrator.hpp"

#include <cmath>
#include <stdexcept>

namespace qvsim::physics::testing {

ReferenceIntegrator::ReferenceIntegrator(const SpacecraftModel& model, double max_step_s)
    : model_(model), inertia_inv_(model.inertia_B.inverse()), max_step_s_(max_step_s) {
  if (!(max_step_s > 0.0)) {
    throw std::invalid_argument("ReferenceIntegrator needs a positive step");
  }
}

void ReferenceIntegrator::reset(const AttitudeState& state) {
  t_s_ = state.t_s;
  x_ << state.q_BN.x(), state.q_BN.y(), state.q_BN.z(), state.q_BN.w(), state.omega_BN_B, state.omega_DN_B;
  if (!model_.damper) {
    x_.segment<3>(7).setZero();
  }
  carry_.setZero();
}

Quat ReferenceIntegrator::q_BN() const { return Quat(x_[3], x_[0], x_[1], x_[2]).normalized(); }

ReferenceVector ReferenceIntegrator::rate(double t_s, const ReferenceVector& x) const {
  const Vector3d v = x.segment<3>(0);
  const double s = x[3];
  const Vector3d w = x.segment<3>(4);
  const Vector3d w_d = x.segment<3>(7);
  const Vector3d rho = model_.rotor_momentum_B.value(t_s);
  Vector3d torque = model_.torque_ext_B.value(t_s) - model_.rotor_momentum_B.rate(t_s) -
                    w.cross(model_.inertia_B * w + rho);
  ReferenceVector dx = ReferenceVector::Zero();
  if (model_.damper) {
    const double c = model_.damper->damping_N_m_s;
    torque += c * (w_d - w);
    dx.segment<3>(7) = -w.cross(w_d) - (c / model_.damper->inertia_kg_m2) * (w_d - w);
  }
  dx.segment<3>(0) = 0.5 * (s * w + v.cross(w));
  dx[3] = -0.5 * v.dot(w);
  dx.segment<3>(4) = inertia_inv_ * torque;
  return dx;
}

void ReferenceIntegrator::advance_to(double t_s) {
  const double span = t_s - t_s_;
  if (span < 0.0) {
    throw std::invalid_argument("ReferenceIntegrator cannot integrate backwards");
  }
  const long n = static_cast<long>(std::ceil(span / max_step_s_ * (1.0 - 1e-12)));
  if (n == 0) {
    return;
  }
  const double h = span / static_cast<double>(n);
  const double t0 = t_s_;
  for (long i = 0; i < n; ++i) {
    const double t = t0 + static_cast<double>(i) * h;  // no accumulated time error
    const ReferenceVector k1 = rate(t, x_);
    const ReferenceVector k2 = rate(t + 0.5 * h, x_ + (0.5 * h) * k1);
    const ReferenceVector k3 = rate(t + 0.5 * h, x_ + (0.5 * h) * k2);
    const ReferenceVector k4 = rate(t + h, x_ + h * k3);
    // Kahan: x += increment, carrying the low-order bits lost in the addition.
    const ReferenceVector increment = (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4) - carry_;
    const ReferenceVector sum = x_ + increment;
    carry_ = (sum - x_) - increment;
    x_ = sum;
  }
  t_s_ = t_s;
}

}  // namespace qvsim::physics::testing
