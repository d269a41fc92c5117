#include "physics/rigid_body_ode.hpp"

namespace qvsim::physics {

OdeVector to_ode_vector(const AttitudeState& state) {
  OdeVector x;
  x.segment<4>(0) = quat_to_xyzw(state.q_BN);
  x.segment<3>(4) = state.omega_BN_B;
  x.segment<3>(7) = state.omega_DN_B;
  return x;
}

AttitudeState from_ode_vector(const OdeVector& x, double t_s) {
  AttitudeState s;
  s.t_s = t_s;
  s.q_BN = quat_from_xyzw(Vector4d(x.segment<4>(0)));
  s.omega_BN_B = x.segment<3>(4);
  s.omega_DN_B = x.segment<3>(7);
  return s;
}

RigidBodyOde::RigidBodyOde(const SpacecraftModel& model) : model_(model) {
  validate(model_);
  inertia_inv_B_ = model_.inertia_B.inverse();
}

OdeVector RigidBodyOde::rate(double t_s, const OdeVector& x) const {
  const Vector3d v = x.segment<3>(0);
  const double s = x[3];
  const Vector3d w = x.segment<3>(4);
  const Vector3d w_d = x.segment<3>(7);

  OdeVector dx = OdeVector::Zero();
  // ½ q ⊗ [ω; 0] = ½ [s ω + v × ω ; −v·ω]
  dx.segment<3>(0) = 0.5 * (s * w + v.cross(w));
  dx[3] = -0.5 * v.dot(w);

  Vector3d torque = model_.torque_ext_B.value(t_s) - model_.rotor_momentum_B.rate(t_s) -
                    w.cross(model_.inertia_B * w + model_.rotor_momentum_B.value(t_s));
  if (model_.damper) {
    const KaneDamper& d = *model_.damper;
    const Vector3d slip = w_d - w;
    torque += d.damping_N_m_s * slip;
    dx.segment<3>(7) = -w.cross(w_d) - (d.damping_N_m_s / d.inertia_kg_m2) * slip;
  }
  dx.segment<3>(4) = inertia_inv_B_ * torque;
  return dx;
}

OdeJacobian RigidBodyOde::jacobian(double t_s, const OdeVector& x) const {
  const Vector3d v = x.segment<3>(0);
  const double s = x[3];
  const Vector3d w = x.segment<3>(4);
  const Vector3d w_d = x.segment<3>(7);
  const Matrix3d w_hat = skew(w);

  OdeJacobian j = OdeJacobian::Zero();
  // q̇ = ½ [s ω − ω × v ; −ωᵀ v]: linear in q for fixed ω, and in ω for fixed q.
  j.block<3, 3>(0, 0) = -0.5 * w_hat;
  j.block<3, 1>(0, 3) = 0.5 * w;
  j.block<1, 3>(3, 0) = -0.5 * w.transpose();
  j.block<3, 3>(0, 4) = 0.5 * (s * Matrix3d::Identity() + skew(v));
  j.block<1, 3>(3, 4) = -0.5 * v.transpose();

  // ∂/∂ω of −ω × (I ω + ρ) = S(I ω + ρ) − S(ω) I.
  const Vector3d h_B = model_.inertia_B * w + model_.rotor_momentum_B.value(t_s);
  Matrix3d d_torque_d_w = skew(h_B) - w_hat * model_.inertia_B;
  if (model_.damper) {
    const KaneDamper& d = *model_.damper;
    const double c = d.damping_N_m_s;
    d_torque_d_w -= c * Matrix3d::Identity();
    j.block<3, 3>(4, 7) = c * inertia_inv_B_;
    const double c_over_i = c / d.inertia_kg_m2;
    // ω̇_D = −ω × ω_D − (C/I_D)(ω_D − ω) = S(ω_D) ω − S(ω) ω_D − (C/I_D)(ω_D − ω)
    j.block<3, 3>(7, 4) = skew(w_d) + c_over_i * Matrix3d::Identity();
    j.block<3, 3>(7, 7) = -w_hat - c_over_i * Matrix3d::Identity();
  }
  j.block<3, 3>(4, 4) = inertia_inv_B_ * d_torque_d_w;
  return j;
}

}  // namespace qvsim::physics
