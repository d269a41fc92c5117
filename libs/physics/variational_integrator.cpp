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
// A Newton update this small relative to the iterate is the round-off floor: accept it (vi_spec
// §7 item 7), provided the residual is still within kFloorResidual of its scale.
constexpr double kNegligibleUpdate = 8.0 * kEps;
constexpr double kFloorResidual = 1e-9;
// More than 90° per step (φ·φ > ½) is past the accuracy regime and near the fold (vi_spec §7).
constexpr double kMaxPhiSquared = 0.5;

// (h/2)J_L = c I − y φᵀ/c + S(φ) I − S(y), with y = Iφ + (h/2)ρ* (Eq. 50). Written out entry by
// entry (column k = c I_k + φ × I_k − (φ_k/c) y − y × e_k) because it is formed in every Newton
// iteration: through skew() and a 3×3 product it cost about as much as the rest of the step.
Matrix3d leaving_jacobian(const Matrix3d& inertia, const Vector3d& phi, const Vector3d& y, double c) {
  const double p0 = phi.x(), p1 = phi.y(), p2 = phi.z();
  const double y0 = y.x(), y1 = y.y(), y2 = y.z();
  Matrix3d j;
  for (int k = 0; k < 3; ++k) {
    const double v0 = inertia(0, k), v1 = inertia(1, k), v2 = inertia(2, k);
    const double a = phi[k] / c;
    j(0, k) = c * v0 + (p1 * v2 - p2 * v1) - a * y0;
    j(1, k) = c * v1 + (p2 * v0 - p0 * v2) - a * y1;
    j(2, k) = c * v2 + (p0 * v1 - p1 * v0) - a * y2;
  }
  j(0, 1) += y2;
  j(0, 2) -= y1;
  j(1, 0) -= y2;
  j(1, 2) += y0;
  j(2, 0) += y1;
  j(2, 1) -= y0;
  return j;
}

// (h/2)J_A = c I − y φᵀ/c − S(φ) I + S(y).
Matrix3d arriving_jacobian(const Matrix3d& inertia, const Vector3d& phi, const Vector3d& y, double c) {
  return c * inertia - y * phi.transpose() / c - skew(phi) * inertia + skew(y);
}

}  // namespace

// One solved (sub)step: the increments and what apply_step needs from the solve.
struct VariationalIntegrator::Increment {
  Vector3d leaving_B = Vector3d::Zero();  // p_k + (h/2)τ_k: the body momentum after the first half-kick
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
  // (h/2)J_L → I_G as φ → 0: "singular" is relative to det I_G, so tiny bodies are not refused.
  singular_det_ = 1e-12 * model_.inertia_B.determinant();
  inertia_diagonal_ = model_.inertia_B.isDiagonal(0.0);
  update_active_inputs();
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

void VariationalIntegrator::resume(const AttitudeState& state, const Carry& carry) {
  if (!std::isfinite(state.t_s) || !state.omega_BN_B.allFinite() || !state.omega_DN_B.allFinite() ||
      !state.q_BN.coeffs().allFinite() || !carry.p_B.allFinite() || !carry.pi_B.allFinite() ||
      !carry.phi.allFinite() || !carry.gamma.allFinite() || !std::isfinite(carry.h_last_s) || carry.h_last_s < 0.0) {
    throw std::invalid_argument("resumed state or carry has non-finite values");
  }
  state_ = state;  // as saved: no renormalisation, no re-forming of p
  p_B_ = carry.p_B;
  pi_B_ = carry.pi_B;
  phi_ = carry.phi;
  gamma_ = carry.gamma;
  h_last_s_ = carry.h_last_s;
  stm_.setIdentity();
}

void VariationalIntegrator::set_inputs(const Signal3& rotor_momentum_B, const Signal3& torque_ext_B) {
  if (!rotor_momentum_B.is_finite() || !torque_ext_B.is_finite()) {
    throw std::invalid_argument("input signals must be finite");
  }
  model_.rotor_momentum_B = rotor_momentum_B;
  model_.torque_ext_B = torque_ext_B;
  update_active_inputs();
  state_.omega_BN_B = inertia_inv_B_ * (p_B_ - model_.rotor_momentum_B.value(state_.t_s));
}

void VariationalIntegrator::update_active_inputs() {
  rotors_active_ = !model_.rotor_momentum_B.is_zero();
  torque_active_ = !model_.torque_ext_B.is_zero();
}

Vector3d VariationalIntegrator::rotor_momentum_at(double t_s) const {
  return rotors_active_ ? model_.rotor_momentum_B.value(t_s) : Vector3d::Zero();
}

Vector3d VariationalIntegrator::torque_at(double t_s) const {
  return torque_active_ ? model_.torque_ext_B.value(t_s) : Vector3d::Zero();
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
  const Vector3d rho_star =
      rotor_momentum_at(options_.rotor_sample == RotorMomentumSample::midpoint ? t + 0.5 * h : t);
  const Vector3d rho_term = 0.5 * h * rho_star;
  inc.leaving_B = p_B_ + 0.5 * h * torque_at(t);
  const Vector3d g = 0.5 * h * inc.leaving_B;

  // Warm start from the last increment, scaled to this step (φ ≈ (h/2)ω); else (h/2)ω. A step
  // of the last one's size (a fixed-step run) takes it as it is: the same bits as φ·(h/h) = φ·1,
  // without a division on the path into Newton.
  if (h == h_last_s_) {
    inc.phi = phi_;
    inc.gamma = gamma_;
  } else if (h_last_s_ > 0.0) {
    inc.phi = phi_ * (h / h_last_s_);
    inc.gamma = gamma_ * (h / h_last_s_);
  } else {
    inc.phi = 0.5 * h * state_.omega_BN_B;
    inc.gamma = 0.5 * h * state_.omega_DN_B;
  }
  const int max_iterations = options_.newton.max_iterations;
  const double tol = options_.newton.tolerance;

  if (!model_.damper) {
    // Written in scalars: this loop is most of the cost of a rigid or gyrostat step (3 Newton
    // iterations, vi_spec §2.3), and the same algebra through Eigen's 3-vector expressions
    // compiled to shuffles and register spills that made the whole step ~15% slower
    // (bench/physics_bench.cpp). The iterate is written to `inc` only at the end.
    // The residual's own scale (header): every term of r is (h/2)·momentum; at the solution
    // |y| ≤ |g|/c and I φ = y − (h/2)ρ*, so r is formed from terms no larger than this.
    const double scale = std::max(g.lpNorm<Eigen::Infinity>(), rho_term.lpNorm<Eigen::Infinity>());
    const double tol_abs = tol * scale;
    const double floor_abs = kFloorResidual * scale;
    const double i00 = inertia(0, 0), i01 = inertia(0, 1), i02 = inertia(0, 2);
    const double i10 = inertia(1, 0), i11 = inertia(1, 1), i12 = inertia(1, 2);
    const double i20 = inertia(2, 0), i21 = inertia(2, 1), i22 = inertia(2, 2);
    const double t0 = rho_term.x(), t1 = rho_term.y(), t2 = rho_term.z();
    // A diagonal inertia (principal body axes, the usual case) leaves out the products with its
    // zero entries: the same values (x + 0·y = x), 3–4 % of the step (bench/physics_bench.cpp).
    const bool diagonal = inertia_diagonal_;
    const double g0 = g.x(), g1 = g.y(), g2 = g.z();
    double p0 = inc.phi.x(), p1 = inc.phi.y(), p2 = inc.phi.z();
    double y0 = 0.0, y1 = 0.0, y2 = 0.0;
    double c = 1.0;
    double det = 0.0;  // only its sign is used: det (h/2)J_L > 0 selects the physical branch
    bool have_jacobian = false;
    bool negligible_update = false;
    int iterations = 0;
    const auto fail = [&](const char* reason) {
      inc.iterations = iterations;
      inc.failure = reason;
      return false;
    };
    for (int it = 0;; ++it) {
      const double s2 = p0 * p0 + p1 * p1 + p2 * p2;
      if (!(s2 < 1.0)) {
        return fail("Newton left the unit ball (|phi| >= 1)");
      }
      c = std::sqrt(1.0 - s2);
      // y = I φ + (h/2)ρ*,  r = c y + φ × y − g
      if (diagonal) {
        y0 = i00 * p0 + t0;
        y1 = i11 * p1 + t1;
        y2 = i22 * p2 + t2;
      } else {
        y0 = i00 * p0 + i01 * p1 + i02 * p2 + t0;
        y1 = i10 * p0 + i11 * p1 + i12 * p2 + t1;
        y2 = i20 * p0 + i21 * p1 + i22 * p2 + t2;
      }
      const double r0 = c * y0 + (p1 * y2 - p2 * y1) - g0;
      const double r1 = c * y1 + (p2 * y0 - p0 * y2) - g1;
      const double r2 = c * y2 + (p0 * y1 - p1 * y0) - g2;
      const double r_norm = std::max({std::abs(r0), std::abs(r1), std::abs(r2)});
      if (!std::isfinite(r_norm)) {
        return fail("non-finite Newton residual");
      }
      if (r_norm <= tol_abs || (negligible_update && r_norm <= floor_abs)) {
        break;
      }
      if (it == max_iterations) {
        return fail("Newton did not converge within the iteration cap");
      }
      // K = c·(h/2)J_L = c² I − y φᵀ + c (S(φ) I − S(y)): the Jacobian of Eq. 50 scaled by c > 0,
      // so that no entry needs a division by c. Column j is c² I_j + c φ × I_j − φ_j y − c y × e_j.
      const double c2 = c * c;
      const double cy0 = c * y0, cy1 = c * y1, cy2 = c * y2;
      double k00, k10, k20, k01, k11, k21, k02, k12, k22;
      if (diagonal) {
        k00 = c2 * i00 - p0 * y0;
        k10 = c * (p2 * i00) - p0 * y1 - cy2;
        k20 = c * -(p1 * i00) - p0 * y2 + cy1;
        k01 = c * -(p2 * i11) - p1 * y0 + cy2;
        k11 = c2 * i11 - p1 * y1;
        k21 = c * (p0 * i11) - p1 * y2 - cy0;
        k02 = c * (p1 * i22) - p2 * y0 - cy1;
        k12 = c * -(p0 * i22) - p2 * y1 + cy0;
        k22 = c2 * i22 - p2 * y2;
      } else {
        k00 = c2 * i00 + c * (p1 * i20 - p2 * i10) - p0 * y0;
        k10 = c2 * i10 + c * (p2 * i00 - p0 * i20) - p0 * y1 - cy2;
        k20 = c2 * i20 + c * (p0 * i10 - p1 * i00) - p0 * y2 + cy1;
        k01 = c2 * i01 + c * (p1 * i21 - p2 * i11) - p1 * y0 + cy2;
        k11 = c2 * i11 + c * (p2 * i01 - p0 * i21) - p1 * y1;
        k21 = c2 * i21 + c * (p0 * i11 - p1 * i01) - p1 * y2 - cy0;
        k02 = c2 * i02 + c * (p1 * i22 - p2 * i12) - p2 * y0 - cy1;
        k12 = c2 * i12 + c * (p2 * i02 - p0 * i22) - p2 * y1 + cy0;
        k22 = c2 * i22 + c * (p0 * i12 - p1 * i02) - p2 * y2;
      }
      // K δ = c r by Cramer's rule: with columns a, b, d of K the rows of adj K are b × d, d × a,
      // a × b, and det K = a·(b × d) = c³ det (h/2)J_L, so the singularity test is unchanged.
      const double a00 = k11 * k22 - k21 * k12, a01 = k21 * k02 - k01 * k22, a02 = k01 * k12 - k11 * k02;
      const double a10 = k12 * k20 - k22 * k10, a11 = k22 * k00 - k02 * k20, a12 = k02 * k10 - k12 * k00;
      const double a20 = k10 * k21 - k20 * k11, a21 = k20 * k01 - k00 * k21, a22 = k00 * k11 - k10 * k01;
      det = k00 * a00 + k10 * a01 + k20 * a02;
      have_jacobian = true;
      if (!(std::abs(det) > singular_det_ * (c2 * c))) {
        return fail("singular Newton Jacobian (fold of the discrete Legendre map)");
      }
      const double scaled = c / det;
      const double d0 = scaled * (a00 * r0 + a01 * r1 + a02 * r2);
      const double d1 = scaled * (a10 * r0 + a11 * r1 + a12 * r2);
      const double d2 = scaled * (a20 * r0 + a21 * r1 + a22 * r2);
      p0 -= d0;
      p1 -= d1;
      p2 -= d2;
      ++iterations;
      negligible_update = std::max({std::abs(d0), std::abs(d1), std::abs(d2)}) <=
                          kNegligibleUpdate * std::max({std::abs(p0), std::abs(p1), std::abs(p2)});
    }
    inc.phi = Vector3d(p0, p1, p2);
    inc.y = Vector3d(y0, y1, y2);
    inc.c = c;
    inc.iterations = iterations;
    if (!have_jacobian) {
      det = leaving_jacobian(inertia, inc.phi, inc.y, inc.c).determinant();
    }
    if (!(det > 0.0)) {
      inc.failure = "solution is not on the physical branch (det J_L <= 0)";
      return false;
    }
  } else if (!solve_damped_step(h, g, rho_term, inc)) {
    return false;
  }
  if (inc.phi.squaredNorm() > kMaxPhiSquared) {
    inc.failure = "step rotation exceeds 90 degrees (h*|omega| near or past the fold)";
    return false;
  }
  return true;
}

// The damper's 6×6 Newton solve, out of solve_step: in the same function, clang-14's code for the
// rigid loop was ~10 % slower per step with the same arithmetic and bits (physics_bench: 106–109
// against 96–100 ns; docs/performance.md, "VI step speed-up, same bits").
bool VariationalIntegrator::solve_damped_step(double h, const Vector3d& g, const Vector3d& rho_term,
                                              Increment& inc) const {
  const Matrix3d& inertia = model_.inertia_B;
  const int max_iterations = options_.newton.max_iterations;
  const double tol = options_.newton.tolerance;
  const double i_d = model_.damper->inertia_kg_m2;
  const double hc = h * model_.damper->damping_N_m_s;
  const Vector3d g_gamma = 0.5 * h * pi_B_;
  const double scale = std::max({g.lpNorm<Eigen::Infinity>(), g_gamma.lpNorm<Eigen::Infinity>(),
                                 rho_term.lpNorm<Eigen::Infinity>()});
  bool negligible_update = false;
  double det = 0.0;
  bool have_jacobian = false;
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
    // J = [A + hC·1, −hC·1; −hC·1, D] with A = (h/2)J_L and the damper block
    // D = I_D(c_γ 1 − γγᵀ/c_γ) + hC 1 = α 1 − β γγᵀ, whose inverse is closed form
    // (Sherman–Morrison). Eliminating δγ leaves one 3×3 system, the Schur complement
    //   S δφ = r_φ + hC D⁻¹ r_γ,  S = A + hC 1 − (hC)² D⁻¹,  δγ = D⁻¹(r_γ + hC δφ),
    // and det J = det D · det S with det D = α²(α − β γ·γ).
    const double alpha = i_d * inc.c_gamma + hc;
    const double beta = i_d / inc.c_gamma;
    const double d_radial = alpha - beta * sg2;  // D's eigenvalue along γ
    const Matrix3d d_inv =
        (Matrix3d::Identity() + (beta / d_radial) * inc.gamma * inc.gamma.transpose()) / alpha;
    const Matrix3d schur = leaving_jacobian(inertia, inc.phi, inc.y, inc.c) + hc * Matrix3d::Identity() -
                           (hc * hc) * d_inv;
    Matrix3d schur_inv;
    double det_schur = 0.0;
    bool invertible = false;
    schur.computeInverseAndDetWithCheck(schur_inv, det_schur, invertible, singular_det_);
    det = alpha * alpha * d_radial * det_schur;
    have_jacobian = true;
    if (!invertible || !(d_radial > 0.0) || !std::isfinite(det)) {
      inc.failure = "singular Newton Jacobian (fold of the discrete Legendre map)";
      return false;
    }
    const Vector3d r_gamma = r.tail<3>();
    const Vector3d delta_phi = schur_inv * (r.head<3>() + hc * (d_inv * r_gamma));
    const Vector3d delta_gamma = d_inv * (r_gamma + hc * delta_phi);
    Vector6d delta;
    delta << delta_phi, delta_gamma;
    inc.phi -= delta_phi;
    inc.gamma -= delta_gamma;
    ++inc.iterations;
    const double x_norm = std::max(inc.phi.lpNorm<Eigen::Infinity>(), inc.gamma.lpNorm<Eigen::Infinity>());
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
  return true;
}

void VariationalIntegrator::apply_step(double h, const Increment& inc) {
  const Quat f = quat_from_xyzw(inc.phi.x(), inc.phi.y(), inc.phi.z(), inc.c);
  const double t_next = state_.t_s + h;
  // Arriving momenta by the key identity P_A = R(f)ᵀ P_L (vi_spec §1) rather than from the
  // formula (2/h)(c y − φ × y): equal in exact arithmetic, but the rotation keeps |p + π| and the
  // inertial momentum exact to round-off whatever the Newton residual, where the formula lets a
  // biased rounding of (h/2)·(2/h) accumulate linearly over millions of steps.
  const Quat f_inverse = f.conjugate();
  Vector3d leaving = inc.leaving_B;
  if (model_.damper) {
    const double i_d = model_.damper->inertia_kg_m2;
    // Damping impulse 2C(γ − φ) moves momentum from damper to body; the damper momentum is fixed
    // inertially while the body turns by f, so both rotate into the new body frame.
    const Vector3d coupling = 2.0 * model_.damper->damping_N_m_s * (inc.gamma - inc.phi);
    leaving += coupling;
    pi_B_ = f_inverse * (pi_B_ - coupling);
    state_.omega_DN_B = pi_B_ / i_d;
  }
  p_B_ = f_inverse * leaving + 0.5 * h * torque_at(t_next);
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
  state_.omega_BN_B = inertia_inv_B_ * (p_B_ - rotor_momentum_at(t_next));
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
  if (options_.compute_transition_matrix) {
    stm_.setIdentity();
  }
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
