#include "physics/spacecraft_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace qvsim::physics {

Matrix3d gyrostat_inertia(const Matrix3d& inertia_body_B, std::span<const Rotor> rotors) {
  Matrix3d i_g = inertia_body_B;
  for (const Rotor& r : rotors) {
    const Matrix3d s = skew(r.position_B);
    i_g += r.inertia_B - r.mass_kg * s * s;
  }
  return i_g;
}

void validate(const SpacecraftModel& model) {
  const Matrix3d& i = model.inertia_B;
  if (!i.allFinite()) {
    throw std::invalid_argument("inertia has non-finite entries");
  }
  if ((i - i.transpose()).norm() > 1e-12 * i.norm()) {
    throw std::invalid_argument("inertia is not symmetric");
  }
  const double min_eig = Eigen::SelfAdjointEigenSolver<Matrix3d>(i, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (!(min_eig > 0.0)) {
    throw std::invalid_argument("inertia is not positive definite (smallest eigenvalue " + std::to_string(min_eig) +
                                " kg m^2)");
  }
  if (!model.rotor_momentum_B.is_finite()) {
    throw std::invalid_argument("rotor momentum signal has non-finite parameters");
  }
  if (!model.torque_ext_B.is_finite()) {
    throw std::invalid_argument("external torque signal has non-finite parameters");
  }
  if (model.damper) {
    const KaneDamper& d = *model.damper;
    if (!(std::isfinite(d.inertia_kg_m2) && d.inertia_kg_m2 > 0.0)) {
      throw std::invalid_argument("damper inertia must be finite and > 0, got " + std::to_string(d.inertia_kg_m2));
    }
    if (!(std::isfinite(d.damping_N_m_s) && d.damping_N_m_s >= 0.0)) {
      throw std::invalid_argument("damper damping must be finite and >= 0, got " + std::to_string(d.damping_N_m_s));
    }
  }
}

double kinetic_energy(const SpacecraftModel& model, const AttitudeState& state) {
  double e = 0.5 * state.omega_BN_B.dot(model.inertia_B * state.omega_BN_B);
  if (model.damper) {
    e += 0.5 * model.damper->inertia_kg_m2 * state.omega_DN_B.squaredNorm();
  }
  return e;
}

Vector3d angular_momentum_B(const SpacecraftModel& model, const AttitudeState& state) {
  Vector3d h = model.inertia_B * state.omega_BN_B + model.rotor_momentum_B.value(state.t_s);
  if (model.damper) {
    h += model.damper->inertia_kg_m2 * state.omega_DN_B;
  }
  return h;
}

Vector3d angular_momentum_N(const SpacecraftModel& model, const AttitudeState& state) {
  return state.q_BN.normalized().toRotationMatrix() * angular_momentum_B(model, state);
}

}  // namespace qvsim::physics
