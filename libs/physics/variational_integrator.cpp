#include "physics/variational_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include <Eigen/LU>

namespace qvsim::physics {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// A Newton update this small (relative) is the round-off floor: accept it (vi_spec §7 item 7),
// provided the residual is still within kFloorResidual of its scale.
constexpr double kNegligibleUpdate = 8.0 * kEps;
constexpr double kFloorResidual = 1e-9;
// More than 90° per step (φ·φ > ½) is past the accuracy regime and near the fold (vi_spec §7).
constexpr double kMaxPhiSquared = 0.5;

// (h/2)J_L = c I − y φᵀ/c + S(φ) I − S(y), with y = Iφ + (h/2)ρ* (Eq. 50).
Matrix3d leaving_jacobian(const Matrix3d& inertia, const Vector3d& phi, const Vector3d& y, double c) {
  return c * inertia - y * phi.transpose() / c + skew(phi) * inertia - skew(y);
}

// (h/2)J_A = c I − y φᵀ/c − S(φ) I + S(y).
Matrix3d arriving_jacobian(const Matrix3d& inertia, const Vector3d& phi, const Vector3d& y, double c) {
  return c * inertia - y * phi.transpose() / c - skew(phi) * inertia + skew(y);
}

}  // namespace

// One solved (sub)step: the increments and what apply_step needs from the solve.
struct VariationalIntegrator::Increment {
  Vector3d phi = Vector3d::Zero();
  Vector3d gamma = Vector3d::Zero();
  Vector3d y = Vector3d::Zero();
  double c = 1.0;
  double c_gamma = 1.0;
  int iterations = 0;
  const char* failure = nullptr;  // why the solve failed; nullptr on success
};

VariationalIntegrator::VariationalIntegrator(const SpacecraftModel& model, VariationalOptions options)
    : model_(model), options_(options) {
  validate(model_);
  if (options_.compute_transition_matrix && model_.damper) {
    throw std::invalid_argument("the VI transition matrix is defined for models without a damper");
  }
  if (!(options_.newton.tolerance > 0.0) || options_.newton.max_iterations < 1 ||
      options_.newton.max_subdivision_depth < 0) {
    throw std::invalid_argument("Newton options need tolerance > 0, max_iterations >= 1, max_subdivision_depth >= 0");
  }
  inertia_inv_B_ = model_.inertia_B.inverse();
  reset(AttitudeState{});
}

void VariationalIntegrator::reset(const AttitudeState& state) {
  if (!std::isfinite(state.t_s) || !state.omega_BN_B.allFinite() || !state.omega_DN_B.allFinite()) {
    throw std::invalid_argument("initial state has non-finite time or rates");
  }
  state_ = state;
  state_.q_BN = normalized(state.q_BN);
  p_B_ = model_.inertia_B * state_.omega_BN_B + model_.rotor_momentum_B.value(state_.t_s);
  pi_B_ = model_.damper ? Vector3d(model_.damper->inertia_kg_m2 * state_.omega_DN_B) : Vector3d::Zero();
  if (!model_.damper) {
    state_.omega_DN_B.setZero();
  }
  phi_.setZero();
  gamma_.setZero();
  h_last_s_ = 0.0;
  stm_.setIdentity();
}

void VariationalIntegrator::set_inputs(const Signal3& rotor_momentum_B, const Signal3& torque_ext_B) {
  if (!rotor_momentum_B.is_finite() || !torque_ext_B.is_finite()) {
    throw std::invalid_argument("input signals must be finite");
  }
  model_.rotor_momentum_B = rotor_momentum_B;
  model_.torque_ext_B = torque_ext_B;
  state_.omega_BN_B = inertia_inv_B_ * (p_B_ - model_.rotor_momentum_B.value(state_.t_s));
}

Vector3d VariationalIntegrator::angular_momentum_N() const {
  return state_.q_BN.toRotationMatrix() * (p_B_ + pi_B_);
}

double VariationalIntegrator::increment_energy() const {
  if (h_last_s_ == 0.0) {
    throw std::logic_error("increment_energy() needs at least one step");
  }
  double e = phi_.dot(model_.inertia_B * phi_);
  if (model_.damper) {
    e += model_.damper->inertia_kg_m2 * gamma_.squaredNorm();
  }
  return 2.0 / (h_last_s_ * h_last_s_) * e;
}

const Matrix6d& VariationalIntegrator::transition_matrix() const {
  if (!options_.compute_transition_matrix) {
    throw std::logic_error("transition_matrix() needs VariationalOptions::compute_transition_matrix");
  }
  return stm_;
}

bool VariationalIntegrator::solve_step(double h, Increment& inc) const {
  const double t = state_.t_s;
  const Matrix3d& inertia = model_.inertia_B;
  const Vector3d rho_star = model_.rotor_momentum_B.value(
      options_.rotor_sample == RotorMomentumSample::midpoint ? t + 0.5 * h : t);
  const Vector3d rho_term = 0.5 * h * rho_star;
  const Vector3d g = 0.5 * h * (p_B_ + 0.5 * h * model_.torque_ext_B.value(t));

  // Warm start from the last increment, scaled to this step (φ ≈ (h/2)ω); else (h/2)ω.
  if (h_last_s_ > 0.0) {
    inc.phi = phi_ * (h / h_last_s_);
    inc.gamma = gamma_ * (h / h_last_s_);
  } else {
    inc.phi = 0.5 * h * state_.omega_BN_B;
    inc.gamma = 0.5 * h * state_.omega_DN_B;
  }
  const int max_iterations = options_.newton.max_iterations;
  const double tol = options_.newton.tolerance;

  if (!model_.damper) {
    const double scale = std::max(1.0, g.lpNorm<Eigen::Infinity>());
    bool negligible_update = false;
    double det = 0.0;
    bool have_jacobian = false;
    for (int it = 0;; ++it) {
      const double s2 = inc.phi.squaredNorm();
      if (!(s2 < 1.0)) {
        inc.failure = "Newton left the unit ball (|phi| >= 1)";
        return false;
      }
      inc.c = std::sqrt(1.0 - s2);
      inc.y = inertia * inc.phi + rho_term;
      const Vector3d r = inc.c * inc.y + inc.phi.cross(inc.y) - g;
      const double r_norm = r.lpNorm<Eigen::Infinity>();
      if (!std::isfinite(r_norm)) {
        inc.failure = "non-finite Newton residual";
        return false;
      }
      if (r_norm <= tol * scale || (negligible_update && r_norm <= kFloorResidual * scale)) {
        break;
      }
      if (it == max_iterations) {
        inc.failure = "Newton did not converge within the iteration cap";
        return false;
      }
      const Matrix3d jac = leaving_jacobian(inertia, inc.phi, inc.y, inc.c);
      Matrix3d jac_inv;
      bool invertible = false;
      jac.computeInverseAndDetWithCheck(jac_inv, det, invertible);
      have_jacobian = true;
      if (!invertible) {
        inc.failure = "singular Newton Jacobian (fold of the discrete Legendre map)";
        return false;
      }
      const Vector3d delta = jac_inv * r;
      inc.phi -= delta;
      ++inc.iterations;
      negligible_update =
          delta.lpNorm<Eigen::Infinity>() <= kNegligibleUpdate * std::max(1.0, inc.phi.lpNorm<Eigen::Infinity>());
    }
    if (!have_jacobian) {
      det = leaving_jacobian(inertia, inc.phi, inc.y, inc.c).determinant();
    }
    if (!(det > 0.0)) {
      inc.failure = "solution is not on the physical branch (det J_L <= 0)";
      return false;
    }
  } else {
    const double i_d = model_.damper->inertia_kg_m2;
    const double hc = h * model_.damper->damping_N_m_s;
    const Vector3d g_gamma = 0.5 * h * pi_B_;
    const double scale = std::max({1.0, g.lpNorm<Eigen::Infinity>(), g_gamma.lpNorm<Eigen::Infinity>()});
    bool negligible_update = false;
    double det = 0.0;
    bool have_jacobian = false;
    Eigen::PartialPivLU<Matrix6d> lu;
    for (int it = 0;; ++it) {
      const double s2 = inc.phi.squaredNorm();
      const double sg2 = inc.gamma.squaredNorm();
      if (!(s2 < 1.0) || !(sg2 < 1.0)) {
        inc.failure = "Newton left the unit ball (|phi| or |gamma| >= 1)";
        return false;
      }
      inc.c = std::sqrt(1.0 - s2);
      inc.c_gamma = std::sqrt(1.0 - sg2);
      inc.y = inertia * inc.phi + rho_term;
      const Vector3d coupling = hc * (inc.gamma - inc.phi);
      Vector6d r;
      r.head<3>() = inc.c * inc.y + inc.phi.cross(inc.y) - coupling - g;
      r.tail<3>() = i_d * inc.c_gamma * inc.gamma + coupling - g_gamma;
      const double r_norm = r.lpNorm<Eigen::Infinity>();
      if (!std::isfinite(r_norm)) {
        inc.failure = "non-finite Newton residual";
        return false;
      }
      if (r_norm <= tol * scale || (negligible_update && r_norm <= kFloorResidual * scale)) {
        break;
      }
      if (it == max_iterations) {
        inc.failure = "Newton did not converge within the iteration cap";
        return false;
      }
      Matrix6d jac;
      jac.topLeftCorner<3, 3>() = leaving_jacobian(inertia, inc.phi, inc.y, inc.c) + hc * Matrix3d::Identity();
      jac.topRightCorner<3, 3>() = -hc * Matrix3d::Identity();
      jac.bottomLeftCorner<3, 3>() = -hc * Matrix3d::Identity();
      jac.bottomRightCorner<3, 3>() =
          i_d * (inc.c_gamma * Matrix3d::Identity() - inc.gamma * inc.gamma.transpose() / inc.c_gamma) +
          hc * Matrix3d::Identity();
      lu.compute(jac);
      det = lu.determinant();
      have_jacobian = true;
      if (!(std::abs(det) > 0.0) || !std::isfinite(det)) {
        inc.failure = "singular Newton Jacobian (fold of the discrete Legendre map)";
        return false;
      }
      const Vector6d delta = lu.solve(r);
      inc.phi -= delta.head<3>();
      inc.gamma -= delta.tail<3>();
      ++inc.iterations;
      const double x_norm = std::max({1.0, inc.phi.lpNorm<Eigen::Infinity>(), inc.gamma.lpNorm<Eigen::Infinity>()});
      negligible_update = delta.lpNorm<Eigen::Infinity>() <= kNegligibleUpdate * x_norm;
    }
    if (!have_jacobian) {
      det = leaving_jacobian(inertia, inc.phi, inc.y, inc.c).determinant();
    }
    if (!(det > 0.0)) {
      inc.failure = "solution is not on the physical branch (det J <= 0)";
      return false;
    }
    if (inc.gamma.squaredNorm() > kMaxPhiSquared) {
      inc.failure = "damper increment exceeds 90 degrees per step";
      return false;
    }
  }
  if (inc.phi.squaredNorm() > kMaxPhiSquared) {
    inc.failure = "step rotation exceeds 90 degrees (h*|omega| near or past the fold)";
    return false;
  }
  return true;
}

void VariationalIntegrator::apply_step(double h, const Increment& inc) {
  const Quat f = quat_from_xyzw(inc.phi.x(), inc.phi.y(), inc.phi.z(), inc.c);
  const double t_next = state_.t_s + h;
  const Vector3d arriving = (2.0 / h) * (inc.c * inc.y - inc.phi.cross(inc.y));
  p_B_ = arriving + 0.5 * h * model_.torque_ext_B.value(t_next);
  if (model_.damper) {
    const double i_d = model_.damper->inertia_kg_m2;
    // The damper momentum is fixed inertially while the body turns by f: rotate it into the new body frame.
    pi_B_ = f.toRotationMatrix().transpose() * ((2.0 / h) * i_d * inc.c_gamma * inc.gamma);
    state_.omega_DN_B = pi_B_ / i_d;
  }
  if (options_.compute_transition_matrix) {
    const Matrix3d& inertia = model_.inertia_B;
    const Matrix3d jg_inv_i = leaving_jacobian(inertia, inc.phi, inc.y, inc.c).inverse() * inertia;
    const Matrix3d m = inc.c * Matrix3d::Identity() + inc.phi * inc.phi.transpose() / inc.c - skew(inc.phi);
    Matrix6d step;
    step.topLeftCorner<3, 3>() = f.toRotationMatrix().transpose();
    step.topRightCorner<3, 3>() = h * m * jg_inv_i;
    step.bottomLeftCorner<3, 3>().setZero();
    step.bottomRightCorner<3, 3>() = inertia_inv_B_ * arriving_jacobian(inertia, inc.phi, inc.y, inc.c) * jg_inv_i;
    stm_ = step * stm_;
  }
  state_.q_BN = state_.q_BN * f;
  state_.t_s = t_next;
  state_.omega_BN_B = inertia_inv_B_ * (p_B_ - model_.rotor_momentum_B.value(t_next));
  phi_ = inc.phi;
  gamma_ = inc.gamma;
  h_last_s_ = h;
}

std::string VariationalIntegrator::failure_message(double h, int depth, const char* reason) const {
  std::ostringstream msg;
  msg.precision(6);
  msg << "variational step failed at t = " << state_.t_s << " s with h = " << h << " s (h*|omega| = "
      << h * state_.omega_BN_B.norm() << " rad) after " << depth << " subdivisions: " << reason;
  return msg.str();
}

void VariationalIntegrator::advance_recursive(double h, int depth, StepReport& report) {
  Increment inc;
  const bool solved = solve_step(h, inc);
  report.newton_iterations += inc.iterations;
  if (solved) {
    apply_step(h, inc);
    return;
  }
  if (depth >= options_.newton.max_subdivision_depth) {
    throw IntegrationError(failure_message(h, depth, inc.failure));
  }
  ++report.substeps;
  // A fresh start for the substeps: the failed warm start says nothing about the solution.
  h_last_s_ = 0.0;
  advance_recursive(0.5 * h, depth + 1, report);
  advance_recursive(0.5 * h, depth + 1, report);
}

StepReport VariationalIntegrator::advance(double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw IntegrationError("step must be finite and > 0, got " + std::to_string(dt_s));
  }
  const double t_end = state_.t_s + dt_s;
  StepReport report;
  stm_.setIdentity();
  // Fast path: one solve, nothing changes unless it succeeds.
  Increment inc;
  if (solve_step(dt_s, inc)) {
    report.newton_iterations = inc.iterations;
    apply_step(dt_s, inc);
  } else {
    // Subdivide. A later half may fail after an earlier one was applied, so keep what is needed
    // to put everything back: a failed advance() leaves the integrator as it was.
    const AttitudeState saved_state = state_;
    const Vector3d saved_p = p_B_, saved_pi = pi_B_, saved_phi = phi_, saved_gamma = gamma_;
    const double saved_h = h_last_s_;
    report.newton_iterations = inc.iterations;
    try {
      if (options_.newton.max_subdivision_depth == 0) {
        throw IntegrationError(failure_message(dt_s, 0, inc.failure));
      }
      ++report.substeps;
      h_last_s_ = 0.0;
      advance_recursive(0.5 * dt_s, 1, report);
      advance_recursive(0.5 * dt_s, 1, report);
    } catch (const IntegrationError&) {
      state_ = saved_state;
      p_B_ = saved_p;
      pi_B_ = saved_pi;
      phi_ = saved_phi;
      gamma_ = saved_gamma;
      h_last_s_ = saved_h;
      stm_.setIdentity();
      throw;
    }
  }
  state_.t_s = t_end;  // one rounding, whatever the subdivision
  return report;
}

}  // namespace qvsim::physics
