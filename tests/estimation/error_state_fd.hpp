#pragma once
// Test-only references for the error-state transition matrices: central finite differences of
// a mean map (q, ω) → (q⁺, ω⁺) in the MEKF's body-frame error coordinates,
//   q = q̂ ⊗ exp(δθ),  ω = ω̂ + δω,   δθ⁺ = log(q̂⁺† ⊗ q⁺),  δω⁺ = ω⁺ − ω̂⁺,
// and the exact flow of the torque-free body by a fine-step RK4 (physics::Rk4Integrator, an
// implementation independent of the estimation library's own RK4).
#include <cmath>
#include <functional>
#include <utility>

#include <Eigen/Core>

#include "physics/quaternion.hpp"
#include "physics/rk4_integrator.hpp"

namespace qvsim::estimation::testing {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using MeanMap = std::function<std::pair<physics::Quat, Eigen::Vector3d>(const physics::Quat&, const Eigen::Vector3d&)>;

inline Matrix6 finite_difference_transition(const MeanMap& map, const physics::Quat& q, const Eigen::Vector3d& w,
                                            double eps) {
  const std::pair<physics::Quat, Eigen::Vector3d> nominal = map(q, w);  // a lambda may not capture a binding in clang 14
  const auto error_after = [&](const Vector6& dx) {
    const auto [q1, w1] = map(q * physics::exp_map(dx.head<3>()), w + dx.tail<3>());
    Vector6 out;
    out.head<3>() = physics::log_map(nominal.first.conjugate() * q1);
    out.tail<3>() = w1 - nominal.second;
    return out;
  };
  Matrix6 Phi;
  for (int j = 0; j < 6; ++j) {
    Vector6 dx = Vector6::Zero();
    dx(j) = eps;
    Phi.col(j) = (error_after(dx) - error_after(-dx)) / (2.0 * eps);
  }
  return Phi;
}

/// The torque-free flow over dt by RK4 at steps ≤ h (q normalised at the end).
inline std::pair<physics::Quat, Eigen::Vector3d> reference_flow(const Eigen::Matrix3d& inertia,
                                                                const physics::Quat& q, const Eigen::Vector3d& w,
                                                                double dt, double h) {
  physics::SpacecraftModel body;
  body.inertia_B = inertia;
  physics::Rk4Integrator rk4(body);
  physics::AttitudeState x;
  x.q_BN = q;
  x.omega_BN_B = w;
  rk4.reset(x);
  const int n = static_cast<int>(std::ceil(dt / h - 1e-9));
  for (int i = 0; i < n; ++i) {
    rk4.advance(dt / n);
  }
  return {physics::normalized(rk4.state().q_BN), rk4.state().omega_BN_B};
}

inline double relative_frobenius(const Matrix6& a, const Matrix6& reference) {
  return (a - reference).norm() / reference.norm();
}

}  // namespace qvsim::estimation::testing
