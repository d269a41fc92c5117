// The quaternion variational integrator against independent references (vi_spec §12): the
// analytic torque-free top, an RK4 reference integrator at a 1 ms step, conservation laws and
// identities that hold exactly, and central finite differences. Test state of vi_spec §10:
// I = diag(1, 2, 3), ω₀ = [π/4, −π/5, π/6], q₀ = identity unless stated.
#include "physics/variational_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "physics/support/finite_difference.hpp"
#include "physics/support/reference_integrator.hpp"
#include "physics/support/torque_free_top.hpp"

namespace qvsim::physics {
namespace {

using testing::ReferenceIntegrator;
using testing::TorqueFreeTop;

constexpr double kPi = std::numbers::pi;
const Vector3d kPrincipal(1, 2, 3);
const Vector3d kOmega0(kPi / 4, -kPi / 5, kPi / 6);
const Vector3d kRho(0.1, -0.2, 0.3);

SpacecraftModel rigid_body(const Matrix3d& inertia = kPrincipal.asDiagonal()) {
  SpacecraftModel m;
  m.inertia_B = inertia;
  return m;
}

// vi_spec §10.2: ρ(t) = [0.1, −0.2, 0.3] + [0.2, 0.1, −0.15] sin 0.5t, τ(t) = 0.1 [cos 0.5t, sin 0.3t, −cos 0.7t].
SpacecraftModel forced_gyrostat() {
  SpacecraftModel m = rigid_body();
  m.rotor_momentum_B.offset = kRho;
  m.rotor_momentum_B.amplitude = Vector3d(0.2, 0.1, -0.15);
  m.rotor_momentum_B.angular_frequency = Vector3d(0.5, 0.5, 0.5);
  m.torque_ext_B.amplitude = Vector3d(0.1, 0.1, -0.1);
  m.torque_ext_B.angular_frequency = Vector3d(0.5, 0.3, 0.7);
  m.torque_ext_B.phase = Vector3d(kPi / 2, 0.0, kPi / 2);
  return m;
}

// vi_spec §10.4: I_D = 0.2.
SpacecraftModel kane_damped(double damping) {
  SpacecraftModel m = rigid_body();
  m.damper = KaneDamper{0.2, damping};
  return m;
}

AttitudeState initial(const Vector3d& omega, const Quat& q = Quat::Identity(), const Vector3d& omega_d = Vector3d::Zero()) {
  AttitudeState s;
  s.q_BN = q;
  s.omega_BN_B = omega;
  s.omega_DN_B = omega_d;
  return s;
}

double fitted_order(double coarse_error, double fine_error) { return std::log2(coarse_error / fine_error); }

// The leaving / arriving momenta of vi_spec §1 and their Jacobians, written out here.
double cf(const Vector3d& phi) { return std::sqrt(1.0 - phi.squaredNorm()); }
Vector3d leaving(const Vector3d& phi, const Vector3d& y, double h) { return (2 / h) * (cf(phi) * y + phi.cross(y)); }
Vector3d arriving(const Vector3d& phi, const Vector3d& y, double h) { return (2 / h) * (cf(phi) * y - phi.cross(y)); }

// ---------------------------------------------------------------- conventions and the step equations

TEST(VariationalIntegrator, ArrivingMomentumIsTheLeavingMomentumRotatedByTheStep) {
  // P_A(φ) = R(f(φ))ᵀ P_L(φ) for any y, and J_L, J_A (vi_spec §1) against central differences.
  const double h = 0.2;
  const Matrix3d inertia = (Matrix3d() << 1.2, 0.1, -0.2, 0.1, 2.0, 0.3, -0.2, 0.3, 2.9).finished();
  for (int s = 1; s <= 10; ++s) {
    std::srand(static_cast<unsigned>(s));
    const Vector3d phi = 0.4 * Vector3d::Random();
    const Vector3d rho = Vector3d::Random();
    auto y_of = [&](const Vector3d& p) { return Vector3d(inertia * p + 0.5 * h * rho); };
    const Vector3d y = y_of(phi);
    const Vector3d pl = leaving(phi, y, h);
    EXPECT_LT((arriving(phi, y, h) - dcm(step_rotation(phi)).transpose() * pl).norm(), 1e-15 * pl.norm());

    const double c = cf(phi);
    const Matrix3d j_l = (2 / h) * (c * inertia - y * phi.transpose() / c + skew(phi) * inertia - skew(y));
    const Matrix3d j_a = (2 / h) * (c * inertia - y * phi.transpose() / c - skew(phi) * inertia + skew(y));
    const auto fd_l = testing::central_difference_jacobian_4th(
        [&](const Eigen::VectorXd& p) { return Eigen::VectorXd(leaving(p, y_of(p), h)); }, phi, 1e-4);
    const auto fd_a = testing::central_difference_jacobian_4th(
        [&](const Eigen::VectorXd& p) { return Eigen::VectorXd(arriving(p, y_of(p), h)); }, phi, 1e-4);
    EXPECT_LT((fd_l - j_l).norm(), 1e-9 * j_l.norm());
    EXPECT_LT((fd_a - j_a).norm(), 1e-9 * j_a.norm());
  }
}

TEST(VariationalIntegrator, StepSolvesTheCorrectedDiscreteEulerLagrangeEquations) {
  // One kick–drift–kick step (vi_spec §4): P_L(φ) = p_k + (h/2)τ_k with y = I_G φ + (h/2)ρ*,
  // p_{k+1} = P_A(φ) + (h/2)τ_{k+1}, q_{k+1} = q_k ⊗ f(φ), ω_{k+1} = I_G⁻¹(p_{k+1} − ρ(t_{k+1})).
  const double h = 0.2;
  for (RotorMomentumSample sample : {RotorMomentumSample::midpoint, RotorMomentumSample::left_end}) {
    const SpacecraftModel model = forced_gyrostat();
    VariationalOptions options;
    options.rotor_sample = sample;
    VariationalIntegrator vi(model, options);
    const Quat q0 = normalized(quat_from_xyzw(0.3, -0.1, 0.2, 0.9));
    AttitudeState s0 = initial(kOmega0, q0);
    s0.t_s = 1.7;
    vi.reset(s0);
    const Vector3d p0 = model.inertia_B * kOmega0 + model.rotor_momentum_B.value(1.7);
    EXPECT_LT((vi.body_momentum_B() - p0).norm(), 1e-15);
    vi.advance(h);
    const Vector3d phi = vi.last_phi();
    const double t_star = sample == RotorMomentumSample::midpoint ? 1.7 + h / 2 : 1.7;
    const Vector3d y = model.inertia_B * phi + 0.5 * h * model.rotor_momentum_B.value(t_star);
    EXPECT_LT((leaving(phi, y, h) - (p0 + 0.5 * h * model.torque_ext_B.value(1.7))).norm(), 1e-13);
    const Vector3d p1 = arriving(phi, y, h) + 0.5 * h * model.torque_ext_B.value(1.7 + h);
    EXPECT_LT((vi.body_momentum_B() - p1).norm(), 1e-13);
    EXPECT_LT(angle_between(vi.state().q_BN, hamilton(q0, step_rotation(phi))), 1e-15);
    EXPECT_LT((vi.state().omega_BN_B - model.inertia_B.inverse() * (p1 - model.rotor_momentum_B.value(1.7 + h))).norm(),
              1e-13);
    EXPECT_NEAR(vi.state().t_s, 1.7 + h, 1e-15);
  }
}

TEST(VariationalIntegrator, PrincipalAxisSpinTurnsAboutTheBodyAxisBySinThetaEqualsHOmega) {
  // Spin about body x with q₀ ≠ 1: q_k = q₀ ⊗ exp(k θ e_x) (right composition = body axes),
  // θ = asin(hω) (vi_spec §2.4), positive for a positive rate; ω stays on the axis.
  const double w = 0.8;
  const double h = 0.25;
  const Quat q0 = normalized(quat_from_xyzw(0.1, 0.5, -0.2, 0.8));
  VariationalIntegrator vi(rigid_body());
  vi.reset(initial(Vector3d(w, 0, 0), q0));
  for (int k = 1; k <= 40; ++k) {
    vi.advance(h);
  }
  const Quat expected = hamilton(q0, exp_map(Vector3d(40 * std::asin(h * w), 0, 0)));
  EXPECT_LT(angle_between(vi.state().q_BN, expected), 1e-13);
  EXPECT_NEAR(vi.state().omega_BN_B.x(), w, 1e-14);
  EXPECT_EQ(vi.state().omega_BN_B.y(), 0.0);
  EXPECT_EQ(vi.state().omega_BN_B.z(), 0.0);
  // And the inertial picture: the body y axis has turned towards the body z axis' start direction.
  VariationalIntegrator one(rigid_body());
  one.reset(initial(Vector3d(w, 0, 0)));
  one.advance(h);
  EXPECT_GT(rotate(one.state().q_BN, Vector3d::UnitY()).z(), 0.0);
}

// ---------------------------------------------------------------- free body

struct RunErrors {
  double omega = 0.0;     // max ‖Δω‖∞ over the nodes
  double attitude = 0.0;  // max rotation angle between the attitudes (rad)
};

RunErrors free_body_errors(double h, double t_end) {
  const TorqueFreeTop top(kPrincipal, kOmega0);
  VariationalIntegrator vi(rigid_body());
  vi.reset(initial(kOmega0));
  RunErrors e;
  const int n = static_cast<int>(std::lround(t_end / h));
  for (int k = 1; k <= n; ++k) {
    vi.advance(h);
    const double t = k * h;
    e.omega = std::max(e.omega, (vi.state().omega_BN_B - top.omega_B(t)).lpNorm<Eigen::Infinity>());
    e.attitude = std::max(e.attitude, angle_between(vi.state().q_BN, top.q_BN(t)));
  }
  return e;
}

TEST(VariationalIntegrator, FreeBodyConvergesAtSecondOrderToTheAnalyticTop) {
  const RunErrors coarse = free_body_errors(0.05, 100.0);
  const RunErrors fine = free_body_errors(0.025, 100.0);
  EXPECT_NEAR(fitted_order(coarse.omega, fine.omega), 2.0, 0.1);
  EXPECT_NEAR(fitted_order(coarse.attitude, fine.attitude), 2.0, 0.1);
  // The size, loosely (vi_spec §10.1: 4.8e-3 in ω at t = 100 s): phase error (hω)²/6, not worse.
  EXPECT_LT(fine.omega, 3e-2);
  EXPECT_LT(fine.attitude, 3e-2);
}

TEST(VariationalIntegrator, FullInertiaMatrixGivesTheRotatedDiagonalSolution) {
  // Body axes B' = Q B: I' = Q I Qᵀ, ω' = Q ω, R(q') = R(q) Qᵀ. The equations are frame-covariant,
  // so the VI in B' must reproduce the diagonal run rotated, to round-off.
  const Quat q_q = normalized(quat_from_xyzw(0.3, -0.5, 0.2, 0.7));
  const Matrix3d rot = dcm(q_q);
  const Matrix3d inertia_full = rot * kPrincipal.asDiagonal() * rot.transpose();
  const Quat q0 = normalized(quat_from_xyzw(-0.2, 0.1, 0.4, 0.9));
  VariationalIntegrator diag(rigid_body());
  VariationalIntegrator full(rigid_body(inertia_full));
  diag.reset(initial(kOmega0, q0));
  full.reset(initial(rot * kOmega0, hamilton(q0, conjugate(q_q))));
  double max_w = 0.0;
  double max_q = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    diag.advance(0.1);
    full.advance(0.1);
    max_w = std::max(max_w, (full.state().omega_BN_B - rot * diag.state().omega_BN_B).norm());
    max_q = std::max(max_q, angle_between(full.state().q_BN, hamilton(diag.state().q_BN, conjugate(q_q))));
  }
  EXPECT_LT(max_w, 1e-11);
  EXPECT_LT(max_q, 1e-11);

  // And against the reference integrator in B' itself: second order.
  ReferenceIntegrator ref(rigid_body(inertia_full));
  const AttitudeState s0 = initial(rot * kOmega0, hamilton(q0, conjugate(q_q)));
  ref.reset(s0);
  std::vector<Vector3d> ref_w;
  for (int i = 1; i <= 800; ++i) {  // 20 s on a 0.025 s grid
    ref.advance_to(0.025 * i);
    ref_w.push_back(ref.omega_B());
  }
  double err[2] = {0.0, 0.0};
  for (int level = 0; level < 2; ++level) {
    const double h = level == 0 ? 0.05 : 0.025;
    const int stride = level == 0 ? 2 : 1;
    VariationalIntegrator vi(rigid_body(inertia_full));
    vi.reset(s0);
    for (int k = 1; k * stride <= 800; ++k) {
      vi.advance(h);
      err[level] = std::max(err[level], (vi.state().omega_BN_B - ref_w[k * stride - 1]).lpNorm<Eigen::Infinity>());
    }
  }
  EXPECT_NEAR(fitted_order(err[0], err[1]), 2.0, 0.1);
}

struct LongRun {
  double h_vector = 0.0;     // max ‖H − H₀‖ / ‖H₀‖
  double h_magnitude = 0.0;  // max | |H| − |H₀| | / |H₀|
  double energy = 0.0;       // max |E − E₀| / E₀
  double energy_first = 0.0;  // the same over the first and the last 10 % of the steps
  double energy_last = 0.0;
  double q_norm = 0.0;  // max | |q| − 1 | (the VI does not renormalise; f is unit by construction)
  int max_iterations = 0;
  int max_substeps = 0;
};

LongRun free_body_long_run(long steps, double h) {
  VariationalIntegrator vi(rigid_body());
  vi.reset(initial(kOmega0));
  const Vector3d h0 = vi.angular_momentum_N();
  const double e0 = vi.energy();
  LongRun r;
  for (long k = 1; k <= steps; ++k) {
    const StepReport rep = vi.advance(h);
    r.max_iterations = std::max(r.max_iterations, rep.newton_iterations);
    r.max_substeps = std::max(r.max_substeps, rep.substeps);
    const Vector3d hk = vi.angular_momentum_N();
    r.h_vector = std::max(r.h_vector, (hk - h0).norm() / h0.norm());
    r.h_magnitude = std::max(r.h_magnitude, std::abs(hk.norm() - h0.norm()) / h0.norm());
    const double e = std::abs(vi.energy() - e0) / e0;
    r.energy = std::max(r.energy, e);
    if (k <= steps / 10) r.energy_first = std::max(r.energy_first, e);
    if (k > steps - steps / 10) r.energy_last = std::max(r.energy_last, e);
    r.q_norm = std::max(r.q_norm, std::abs(vi.state().q_BN.norm() - 1.0));
  }
  return r;
}

// Free body at h = 0.2 (vi_spec §10.3). E and H are exact invariants of the map, so what remains is
// round-off: ~1e-16 per step at most. A truncation-level drift would be ~1e-2 (RK4 at this step).
// The growth of the energy error from the first to the last 10 % must stay within that round-off
// budget (no secular drift beyond it).
void expect_exact_invariants(const LongRun& r, long steps) {
  const double budget = 1e-16 * static_cast<double>(steps);
  EXPECT_LE(r.h_magnitude, 1e-12);  // the requirement on |H|
  EXPECT_LE(r.h_vector, budget);
  EXPECT_LE(r.energy, 2 * budget);
  EXPECT_LE(r.energy_last - r.energy_first, 2 * budget);
  EXPECT_LE(r.q_norm, 1e-12);
  EXPECT_LE(r.max_iterations, 5);
  EXPECT_EQ(r.max_substeps, 1);
}

TEST(VariationalIntegrator, FreeBodyKeepsMomentumAndEnergyOverHundredThousandSteps) {
  expect_exact_invariants(free_body_long_run(100000, 0.2), 100000);
}

TEST(SlowVariationalIntegrator, FreeBodyKeepsMomentumAndEnergyOverAMillionSteps) {
  expect_exact_invariants(free_body_long_run(1000000, 0.2), 1000000);
}

// ---------------------------------------------------------------- gyrostat and external torque

struct GyrostatRun {
  double h_drift = 0.0;
  double p_drift = 0.0;
  double energy = 0.0;  // max |E_G − E_G0| / E_G0
  double energy_first = 0.0;
  double energy_last = 0.0;
};

GyrostatRun constant_rotor_run(double h, int steps) {
  SpacecraftModel model = rigid_body();
  model.rotor_momentum_B = Signal3::constant(kRho);
  VariationalIntegrator vi(model);
  vi.reset(initial(kOmega0));
  const Vector3d h0 = vi.angular_momentum_N();
  const double p0 = vi.body_momentum_B().norm();
  const double e0 = 0.5 * kOmega0.dot(model.inertia_B * kOmega0);
  GyrostatRun r;
  for (int k = 1; k <= steps; ++k) {
    vi.advance(h);
    r.h_drift = std::max(r.h_drift, (vi.angular_momentum_N() - h0).norm() / h0.norm());
    r.p_drift = std::max(r.p_drift, std::abs(vi.body_momentum_B().norm() - p0) / p0);
    const Vector3d& w = vi.state().omega_BN_B;
    const double e = std::abs(0.5 * w.dot(model.inertia_B * w) - e0) / e0;
    r.energy = std::max(r.energy, e);
    if (k <= steps / 10) r.energy_first = std::max(r.energy_first, e);
    if (k > steps - steps / 10) r.energy_last = std::max(r.energy_last, e);
  }
  return r;
}

TEST(VariationalIntegrator, GyrostatWithConstantRotorMomentumHasExactMomentumAndBoundedEnergy) {
  // H and |p| are exact; E_G = ½ ω·I_G ω is not an invariant of the map but oscillates within an
  // O(h²) band with no drift (vi_spec §3: 1.72e-3 at h = 0.2, 4.25e-4 at h = 0.1).
  const GyrostatRun coarse = constant_rotor_run(0.2, 20000);
  const GyrostatRun fine = constant_rotor_run(0.1, 20000);
  for (const GyrostatRun& r : {coarse, fine}) {
    EXPECT_LT(r.h_drift, 2e-12);  // round-off budget: 1e-16 per step
    EXPECT_LT(r.p_drift, 2e-12);
    EXPECT_GT(r.energy, 1e-6);  // really not conserved: the band is resolved
    EXPECT_NEAR(r.energy_last / r.energy_first, 1.0, 0.1);  // bounded, not growing
  }
  EXPECT_NEAR(coarse.energy / fine.energy, 4.0, 0.4);
  EXPECT_LT(coarse.energy, 5e-3);
}

struct ReferenceSamples {
  double dt = 0.0;
  std::vector<Vector3d> omega;  // at t = (i + 1) dt
  std::vector<Quat> q;
};

ReferenceSamples sample_reference(const SpacecraftModel& model, const AttitudeState& s0, double dt, int n) {
  ReferenceIntegrator ref(model);
  ref.reset(s0);
  ReferenceSamples out;
  out.dt = dt;
  for (int i = 1; i <= n; ++i) {
    ref.advance_to(s0.t_s + i * dt);
    out.omega.push_back(ref.omega_B());
    out.q.push_back(ref.q_BN());
  }
  return out;
}

RunErrors errors_against(const ReferenceSamples& ref, const SpacecraftModel& model, const AttitudeState& s0, int stride,
                         VariationalOptions options = {}) {
  VariationalIntegrator vi(model, options);
  vi.reset(s0);
  RunErrors e;
  const double h = stride * ref.dt;
  for (int k = 1; k * stride <= static_cast<int>(ref.omega.size()); ++k) {
    vi.advance(h);
    const int i = k * stride - 1;
    e.omega = std::max(e.omega, (vi.state().omega_BN_B - ref.omega[i]).lpNorm<Eigen::Infinity>());
    e.attitude = std::max(e.attitude, angle_between(vi.state().q_BN, ref.q[i]));
  }
  return e;
}

TEST(VariationalIntegrator, ForcedGyrostatIsSecondOrderWithTheMidpointRotorSample) {
  const SpacecraftModel model = forced_gyrostat();
  const ReferenceSamples ref = sample_reference(model, initial(kOmega0), 0.025, 2000);  // 50 s
  const RunErrors coarse = errors_against(ref, model, initial(kOmega0), 2);
  const RunErrors fine = errors_against(ref, model, initial(kOmega0), 1);
  EXPECT_NEAR(fitted_order(coarse.omega, fine.omega), 2.0, 0.15);
  EXPECT_NEAR(fitted_order(coarse.attitude, fine.attitude), 2.0, 0.15);
}

TEST(VariationalIntegrator, ForcedGyrostatIsFirstOrderWithTheLeftEndRotorSample) {
  // ρ* = ρ(t_k) (the paper's choice) is O(h) when ρ̇ ≠ 0 (vi_spec §10.2: order → 1, 0.86 here).
  const SpacecraftModel model = forced_gyrostat();
  const ReferenceSamples ref = sample_reference(model, initial(kOmega0), 0.025, 2000);
  VariationalOptions left;
  left.rotor_sample = RotorMomentumSample::left_end;
  const RunErrors coarse = errors_against(ref, model, initial(kOmega0), 2, left);
  const RunErrors fine = errors_against(ref, model, initial(kOmega0), 1, left);
  EXPECT_GT(fitted_order(coarse.omega, fine.omega), 0.6);
  EXPECT_LT(fitted_order(coarse.omega, fine.omega), 1.3);
  EXPECT_GT(fitted_order(coarse.attitude, fine.attitude), 0.6);
  EXPECT_LT(fitted_order(coarse.attitude, fine.attitude), 1.3);
  // At h = 0.025 it is clearly worse than the midpoint sample.
  EXPECT_GT(fine.omega, 3 * errors_against(ref, model, initial(kOmega0), 1).omega);
}

TEST(VariationalIntegrator, ForcedGyrostatObeysTheDiscreteMomentumBalanceExactly) {
  // H_{k+1} − H_k = (h/2)(R_k τ_k + R_{k+1} τ_{k+1}) over 1000 s (vi_spec §4: 1.2e-13 at h = 0.2).
  const SpacecraftModel model = forced_gyrostat();
  for (double h : {0.2, 0.05}) {
    VariationalIntegrator vi(model);
    vi.reset(initial(kOmega0));
    Vector3d h_prev = vi.angular_momentum_N();
    Vector3d impulse_prev = dcm(vi.state().q_BN) * model.torque_ext_B.value(0.0);
    double worst = 0.0;
    const int n = static_cast<int>(std::lround(1000.0 / h));
    for (int k = 1; k <= n; ++k) {
      vi.advance(h);
      const Vector3d hk = vi.angular_momentum_N();
      const Vector3d impulse = dcm(vi.state().q_BN) * model.torque_ext_B.value(vi.state().t_s);
      worst = std::max(worst, (hk - h_prev - 0.5 * h * (impulse_prev + impulse)).lpNorm<Eigen::Infinity>());
      h_prev = hk;
      impulse_prev = impulse;
    }
    EXPECT_LT(worst, 1e-11) << "h = " << h;
  }
}

// ---------------------------------------------------------------- Kane damper

TEST(VariationalIntegrator, KaneDamperDissipatesEveryStepAndKeepsTotalMomentum) {
  // vi_spec §5/§10.4: co-rotating start, h = 0.3, 1000 steps. The increment energy decreases at
  // every step; the inertial total momentum is exact; Newton needs 2–3 iterations.
  for (double damping : {0.1, 1.0, 10.0, 100.0}) {
    SCOPED_TRACE(damping);
    VariationalIntegrator vi(kane_damped(damping));
    vi.reset(initial(kOmega0, Quat::Identity(), kOmega0));
    const Vector3d h0 = vi.angular_momentum_N();
    const double e_inf = h0.squaredNorm() / (2 * 3.2);  // λ_max(I_G + I_D 1) = 3.2
    double e_d_prev = 0.0;
    double h_drift = 0.0;
    for (int k = 1; k <= 1000; ++k) {
      const StepReport rep = vi.advance(0.3);
      ASSERT_EQ(rep.substeps, 1);
      ASSERT_LE(rep.newton_iterations, 5);
      const double e_d = vi.increment_energy();
      if (k > 1) {
        ASSERT_LT(e_d, e_d_prev) << "step " << k;
      }
      e_d_prev = e_d;
      h_drift = std::max(h_drift, (vi.angular_momentum_N() - h0).norm() / h0.norm());
      ASSERT_GE(vi.energy(), e_inf * (1 - 1e-9));  // never below the minimum for this H
    }
    EXPECT_LT(h_drift, 1e-11);
    // The model-based H from the exposed state agrees with the integrator's internal momenta.
    EXPECT_LT((angular_momentum_N(vi.model(), vi.state()) - h0).norm(), 1e-11 * h0.norm());
  }
}

TEST(VariationalIntegrator, KaneDamperEnergyFollowsTheReference) {
  // Bounds from vi_spec §10.4 (max |E_VI − E_ref| = 2.27e-2, 1.80e-2, 3.45e-3, 9.7e-4 for
  // C = 0.1, 1, 10, 100) with a factor ~2 of room. The light dampers reach E_∞ by t = 300 s.
  struct Case {
    double damping;
    double max_energy_error;
    double final_energy_error;
  };
  for (const Case& c : {Case{0.1, 4e-2, 1e-5}, Case{1.0, 4e-2, 2e-5}, Case{10.0, 7e-3, 7e-3}, Case{100.0, 2e-3, 1.5e-3}}) {
    SCOPED_TRACE(c.damping);
    const SpacecraftModel model = kane_damped(c.damping);
    const AttitudeState s0 = initial(kOmega0, Quat::Identity(), kOmega0);
    VariationalIntegrator vi(model);
    vi.reset(s0);
    ReferenceIntegrator ref(model);
    ref.reset(s0);
    const double i_d = model.damper->inertia_kg_m2;
    auto ref_energy = [&] {
      return 0.5 * ref.omega_B().dot(model.inertia_B * ref.omega_B()) + 0.5 * i_d * ref.omega_D_B().squaredNorm();
    };
    const double e_inf = vi.angular_momentum_N().squaredNorm() / (2 * 3.2);
    double worst = 0.0;
    for (int k = 1; k <= 1000; ++k) {
      vi.advance(0.3);
      ref.advance_to(0.3 * k);
      worst = std::max(worst, std::abs(vi.energy() - ref_energy()));
    }
    EXPECT_LT(worst, c.max_energy_error);
    EXPECT_LT(std::abs(vi.energy() - ref_energy()), c.final_energy_error);
    if (c.damping <= 1.0) {
      EXPECT_NEAR(vi.energy(), e_inf, 1e-5);
      EXPECT_NEAR(ref_energy(), e_inf, 1e-5);
    } else {  // strongly coupled: the damper locks and dissipation is slow, but it does happen
      EXPECT_LT(vi.energy(), kinetic_energy(model, s0) - 0.01);
    }
  }
}

TEST(VariationalIntegrator, KaneDamperIsFirstOrderAccurate) {
  // The damping impulse is implicit (backward-Euler-like): order ~1 (vi_spec §10.4: 1.05–1.2 here).
  const SpacecraftModel model = kane_damped(1.0);
  const AttitudeState s0 = initial(kOmega0, Quat::Identity(), kOmega0);
  ReferenceIntegrator ref(model);
  ref.reset(s0);
  ref.advance_to(20.0);
  double err[2];
  for (int level = 0; level < 2; ++level) {
    const double h = level == 0 ? 0.05 : 0.025;
    VariationalIntegrator vi(model);
    vi.reset(s0);
    for (int k = 0; k < static_cast<int>(std::lround(20.0 / h)); ++k) {
      vi.advance(h);
    }
    err[level] = angle_between(vi.state().q_BN, ref.q_BN());
  }
  EXPECT_GT(fitted_order(err[0], err[1]), 0.8);
  EXPECT_LT(fitted_order(err[0], err[1]), 1.5);
}

// ---------------------------------------------------------------- the unit of mass (issue 15)

// The same motion at every mass scale: I → sI, ρ → sρ, τ → sτ, I_D → sI_D, C → sC leave ω(t),
// ω_D(t) and q(t) unchanged and multiply every momentum and energy by s. The VI's results must not
// depend on the unit of mass, so its Newton stopping tests are relative to the problem's own
// momentum scale (variational_integrator.hpp); an absolute floor would stop Newton early for small
// bodies. Test state of vi_spec §10 (free body; §10.4's damper with C = 1). The inputs are
// §10.2's ρ(t) with a fiftieth of its oscillation and §10.2's τ(t) at 0.3 %: at full size the
// forced motion is chaotic (a change of ω₀ by one ulp grows to 6e-7 with ρ(t) and to O(1) with
// τ(t) over these 2·10⁴ steps), so no floating-point computation could agree to 1e-8; at these
// sizes one ulp grows to ~1e-10. The full §10.2 problem is checked bit for bit at powers of 2
// below.
enum class ScaledSystem { rigid, gyrostat, torque, damper };

const char* system_name(ScaledSystem system) {
  switch (system) {
    case ScaledSystem::rigid:
      return "rigid";
    case ScaledSystem::gyrostat:
      return "gyrostat";
    case ScaledSystem::torque:
      return "torque";
    case ScaledSystem::damper:
      return "damper";
  }
  return "?";
}

SpacecraftModel scaled_model(ScaledSystem system, double s) {
  const SpacecraftModel forced = forced_gyrostat();
  SpacecraftModel m = rigid_body(Matrix3d((s * kPrincipal).asDiagonal()));
  if (system == ScaledSystem::gyrostat) {
    m.rotor_momentum_B = forced.rotor_momentum_B;
    m.rotor_momentum_B.offset *= s;
    m.rotor_momentum_B.amplitude *= 0.02 * s;
  } else if (system == ScaledSystem::torque) {
    m.torque_ext_B = forced.torque_ext_B;
    m.torque_ext_B.amplitude *= 0.003 * s;
  } else if (system == ScaledSystem::damper) {
    m.damper = KaneDamper{0.2 * s, 1.0 * s};
  }
  return m;
}

struct ScaledRun {
  std::vector<Vector3d> omega;
  std::vector<Quat> q;
  std::vector<double> energy_per_s;  // E / s: the s = 1 energy at every scale
  double h_drift = 0.0;       // max ||H_k| − |H_0|| / |H_0|; with torque, of the momentum balance's sum
  double energy_drift = 0.0;  // max |E_k − E_0| / E_0 (an invariant of the free body only)
  int max_substeps = 0;
};

constexpr double kScaleStep = 0.2;
constexpr int kScaleSteps = 20000;

ScaledRun scaled_run(ScaledSystem system, double s) {
  const SpacecraftModel model = scaled_model(system, s);
  VariationalIntegrator vi(model);
  vi.reset(initial(kOmega0, Quat::Identity(), kOmega0));  // damper co-rotating at the start
  ScaledRun r;
  const Vector3d h0 = vi.angular_momentum_N();
  const double e0 = vi.energy();
  // With torque H is not constant: H_k − H_0 − Σ (h/2)(R_j τ_j + R_{j+1} τ_{j+1}) is, exactly.
  Vector3d balance = Vector3d::Zero();
  Vector3d impulse_prev = dcm(vi.state().q_BN) * model.torque_ext_B.value(0.0);
  double h_max = h0.norm();
  for (int k = 1; k <= kScaleSteps; ++k) {
    r.max_substeps = std::max(r.max_substeps, vi.advance(kScaleStep).substeps);
    const Vector3d hk = vi.angular_momentum_N();
    r.omega.push_back(vi.state().omega_BN_B);
    r.q.push_back(vi.state().q_BN);
    r.energy_per_s.push_back(vi.energy() / s);
    if (system == ScaledSystem::torque) {
      const Vector3d impulse = dcm(vi.state().q_BN) * model.torque_ext_B.value(vi.state().t_s);
      balance += 0.5 * kScaleStep * (impulse_prev + impulse);
      impulse_prev = impulse;
      h_max = std::max(h_max, hk.norm());
      r.h_drift = std::max(r.h_drift, (hk - h0 - balance).norm() / h_max);
    } else {
      r.h_drift = std::max(r.h_drift, std::abs(hk.norm() - h0.norm()) / h0.norm());
    }
    r.energy_drift = std::max(r.energy_drift, std::abs(vi.energy() - e0) / e0);
  }
  return r;
}

TEST(VariationalIntegrator, TrajectoryDoesNotDependOnTheUnitOfMass) {
  for (const ScaledSystem system :
       {ScaledSystem::rigid, ScaledSystem::gyrostat, ScaledSystem::torque, ScaledSystem::damper}) {
    const ScaledRun unit = scaled_run(system, 1.0);
    for (const double s : {1e-9, 1e-6, 1e-3, 1e-2, 1.0, 3.7, 1e3, 1e6, 1e9}) {
      SCOPED_TRACE(std::string(system_name(system)) + ", s = " + std::to_string(s));
      const ScaledRun run = s == 1.0 ? unit : scaled_run(system, s);
      double omega = 0.0;   // max |ω_s − ω_1| / |ω_1|
      double q = 0.0;       // max |q_s − q_1|
      double energy = 0.0;  // max |E_s/s − E_1| / E_1(0): the energy's departure from the s = 1 run
      for (std::size_t k = 0; k < run.omega.size(); ++k) {
        omega = std::max(omega, (run.omega[k] - unit.omega[k]).norm() / unit.omega[k].norm());
        q = std::max(q, (run.q[k].coeffs() - unit.q[k].coeffs()).norm());
        energy = std::max(energy, std::abs(run.energy_per_s[k] - unit.energy_per_s[k]) / unit.energy_per_s[0]);
      }
      std::printf("scale %-8s s = %-6.2g  omega %.1e  q %.1e  energy vs s=1 %.1e  |H| drift %.1e  energy drift %.1e\n",
                  system_name(system), s, omega, q, energy, run.h_drift, run.energy_drift);
      EXPECT_EQ(run.max_substeps, 1);
      EXPECT_LE(omega, 1e-8);
      EXPECT_LE(q, 1e-8);
      EXPECT_LE(energy, 1e-12);
      EXPECT_LE(run.h_drift, 1e-12);
      if (system == ScaledSystem::rigid) {
        EXPECT_LE(run.energy_drift, 1e-12);
      }
    }
  }
}

TEST(VariationalIntegrator, PowerOfTwoMassScaleGivesTheSameBits) {
  // Multiplying every mass by 2^k is exact in floating point, so every operation of a step scales
  // exactly and a stopping test relative to the problem's scale takes the same decisions: the
  // trajectory is the s = 1 one bit for bit, chaotic or not (the full §10.2 forcing, with and
  // without the damper). An absolute term in any test would change the iteration count somewhere.
  const auto scaled = [](bool damper, double s) {
    SpacecraftModel m = forced_gyrostat();
    m.inertia_B *= s;
    m.rotor_momentum_B.offset *= s;
    m.rotor_momentum_B.amplitude *= s;
    m.torque_ext_B.amplitude *= s;
    if (damper) {
      m.damper = KaneDamper{0.2 * s, 1.0 * s};
    }
    return m;
  };
  for (const bool damper : {false, true}) {
    VariationalIntegrator unit(scaled(damper, 1.0));
    unit.reset(initial(kOmega0, Quat::Identity(), kOmega0));
    std::vector<AttitudeState> states;
    for (int k = 0; k < 5000; ++k) {
      unit.advance(kScaleStep);
      states.push_back(unit.state());
    }
    for (const double s : {0x1p-30, 0x1p-7, 0x1p20}) {
      SCOPED_TRACE(std::string(damper ? "damper" : "forced gyrostat") + ", s = " + std::to_string(s));
      VariationalIntegrator vi(scaled(damper, s));
      vi.reset(initial(kOmega0, Quat::Identity(), kOmega0));
      for (std::size_t k = 0; k < states.size(); ++k) {
        vi.advance(kScaleStep);
        ASSERT_EQ(std::memcmp(vi.state().omega_BN_B.data(), states[k].omega_BN_B.data(), sizeof(Vector3d)), 0) << k;
        ASSERT_EQ(std::memcmp(vi.state().q_BN.coeffs().data(), states[k].q_BN.coeffs().data(), 4 * sizeof(double)), 0)
            << k;
      }
    }
  }
}

// ---------------------------------------------------------------- step-size limit and failures

TEST(VariationalIntegrator, TakesOneStepJustBelowTheFoldOfAPrincipalAxisSpin) {
  // For spin about a principal axis sin θ = hω: solvable for hω < 1 (here θ = 71.8°).
  const double w = 0.95;
  VariationalIntegrator vi(rigid_body());
  vi.reset(initial(Vector3d(0, 0, w)));
  const StepReport rep = vi.advance(1.0);
  EXPECT_EQ(rep.substeps, 1);
  EXPECT_LT(angle_between(vi.state().q_BN, exp_map(Vector3d(0, 0, std::asin(w)))), 1e-14);
}

TEST(VariationalIntegrator, SubdividesAStepPastTheFoldAndStillFollowsTheSpin) {
  // hω = 1.02 > 1: no solution on the physical branch; the step is split and each substep of
  // h/n turns by asin(hω/n). The exact spin turns by hω; the VI's phase error is asin(x)/x − 1.
  const double w = 1.02;
  const double h = 1.0;
  VariationalIntegrator vi(rigid_body());
  vi.reset(initial(Vector3d(0, 0, w)));
  double angle = 0.0;
  for (int k = 1; k <= 20; ++k) {
    const StepReport rep = vi.advance(h);
    ASSERT_GT(rep.substeps, 1);
    angle += rep.substeps * std::asin(h * w / rep.substeps);
    ASSERT_TRUE(vi.state().q_BN.coeffs().allFinite());
  }
  EXPECT_LT(angle_between(vi.state().q_BN, exp_map(Vector3d(0, 0, angle))), 1e-12);
  EXPECT_NEAR(vi.state().omega_BN_B.z(), w, 1e-14);
  EXPECT_EQ(vi.state().omega_BN_B.head<2>(), Eigen::Vector2d::Zero());
  EXPECT_NEAR(vi.state().t_s, 20.0, 1e-13);
  // One step against the exact solution exp(hω e_z): within the phase error of the substeps.
  VariationalIntegrator one(rigid_body());
  one.reset(initial(Vector3d(0, 0, w)));
  const int n = one.advance(h).substeps;
  const double x = h * w / n;
  EXPECT_LT(angle_between(one.state().q_BN, exp_map(Vector3d(0, 0, h * w))), 1.001 * h * w * (std::asin(x) / x - 1));
}

void expect_bit_identical(const VariationalIntegrator& a, const VariationalIntegrator& b) {
  auto same = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof(x)) == 0; };
  EXPECT_TRUE(same(a.state().t_s, b.state().t_s));
  EXPECT_TRUE(same(a.state().q_BN.coeffs(), b.state().q_BN.coeffs()));
  EXPECT_TRUE(same(a.state().omega_BN_B, b.state().omega_BN_B));
  EXPECT_TRUE(same(a.state().omega_DN_B, b.state().omega_DN_B));
  EXPECT_TRUE(same(a.body_momentum_B(), b.body_momentum_B()));
  EXPECT_TRUE(same(a.damper_momentum_B(), b.damper_momentum_B()));
  EXPECT_TRUE(same(a.last_phi(), b.last_phi()));
  EXPECT_TRUE(same(a.last_step_s(), b.last_step_s()));
}

TEST(VariationalIntegrator, HopelessStepThrowsAndLeavesTheStateBitIdentical) {
  VariationalOptions options;
  options.newton.max_subdivision_depth = 0;
  VariationalIntegrator vi(rigid_body(), options);
  vi.reset(initial(Vector3d(0, 0, 1.5), normalized(quat_from_xyzw(0.1, 0.2, 0.3, 0.9))));
  vi.advance(0.1);
  const VariationalIntegrator before = vi;
  EXPECT_THROW(vi.advance(1.0), IntegrationError);  // hω = 1.5, no subdivision allowed
  expect_bit_identical(vi, before);
  EXPECT_TRUE(vi.state().q_BN.coeffs().allFinite());
  EXPECT_TRUE(vi.state().omega_BN_B.allFinite());
  // Still usable, and exactly as if the failed call had not happened.
  VariationalIntegrator twin = before;
  vi.advance(0.1);
  twin.advance(0.1);
  expect_bit_identical(vi, twin);

  // With the default depth an absurd step fails too, also without a trace.
  VariationalIntegrator deep(rigid_body());
  deep.reset(initial(kOmega0));
  deep.advance(0.2);
  const VariationalIntegrator deep_before = deep;
  EXPECT_THROW(deep.advance(1e5), IntegrationError);
  expect_bit_identical(deep, deep_before);
  EXPECT_THROW(deep.advance(std::nan("")), IntegrationError);
  EXPECT_THROW(deep.advance(-0.1), IntegrationError);
  expect_bit_identical(deep, deep_before);
}

TEST(VariationalIntegrator, FailureInALaterSubstepRestoresTheState) {
  // The full step (hω = 1.5) fails; its first half (0.75) succeeds; the torque ramp τ_z = 40 t
  // kicks the spin so hard that the second half cannot be solved at the allowed depth.
  SpacecraftModel model = rigid_body();
  model.torque_ext_B = Signal3::ramp(Vector3d::Zero(), Vector3d(0, 0, 40.0), 0.0);
  VariationalOptions options;
  options.newton.max_subdivision_depth = 1;
  VariationalIntegrator vi(model, options);
  vi.reset(initial(Vector3d(0, 0, 1.5)));
  const VariationalIntegrator before = vi;
  EXPECT_THROW(vi.advance(1.0), IntegrationError);
  expect_bit_identical(vi, before);
}

// ---------------------------------------------------------------- transition matrix

// The one-step map in the MEKF error state: q = q̂ ⊗ exp(δθ), ω = ω̂ + δω (vi_spec §8).
Eigen::VectorXd error_map(const SpacecraftModel& model, const AttitudeState& nominal, const AttitudeState& nominal_next,
                          double h, const Eigen::VectorXd& x) {
  AttitudeState s = nominal;
  s.q_BN = hamilton(nominal.q_BN, exp_map(x.head<3>()));
  s.omega_BN_B += x.tail<3>();
  VariationalIntegrator vi(model);
  vi.reset(s);
  vi.advance(h);
  Eigen::VectorXd out(6);
  out.head<3>() = log_map(hamilton(conjugate(nominal_next.q_BN), vi.state().q_BN));
  out.tail<3>() = vi.state().omega_BN_B - nominal_next.omega_BN_B;
  return out;
}

TEST(VariationalIntegrator, TransitionMatrixMatchesFiniteDifferencesOfTheStep) {
  SpacecraftModel with_rho = rigid_body();
  with_rho.rotor_momentum_B = Signal3::constant(kRho);
  struct Case {
    SpacecraftModel model;
    double h;
    int substeps;  // 1.2 is past the fold along ω₀ (h|ω| = 1.127, vi_spec §7): chained over 2
  };
  for (const Case& c : {Case{rigid_body(), 0.2, 1}, Case{rigid_body(), 0.6, 1}, Case{with_rho, 0.2, 1},
                        Case{with_rho, 0.6, 1}, Case{forced_gyrostat(), 0.6, 1}, Case{rigid_body(), 1.2, 2}}) {
    SCOPED_TRACE(c.h);
    VariationalOptions options;
    options.compute_transition_matrix = true;
    VariationalIntegrator vi(c.model, options);
    AttitudeState s0 = initial(kOmega0, normalized(quat_from_xyzw(0.2, -0.3, 0.1, 0.9)));
    s0.t_s = 3.0;
    vi.reset(s0);
    EXPECT_EQ(vi.advance(c.h).substeps, c.substeps);
    const AttitudeState next = vi.state();
    const Eigen::MatrixXd fd = testing::central_difference_jacobian_4th(
        [&](const Eigen::VectorXd& x) { return error_map(c.model, s0, next, c.h, x); }, Eigen::VectorXd::Zero(6), 1e-4);
    EXPECT_LT((vi.transition_matrix() - fd).lpNorm<Eigen::Infinity>(), 1e-9);
  }
}

// ---------------------------------------------------------------- set_inputs: wheels exchange momentum

TEST(VariationalIntegrator, WheelRampThroughSetInputsKeepsInertialMomentumExact) {
  // A service holds a wheel torque command per tick: ρ is a ramp on each tick, τ = 0. The body
  // momentum p is carried across set_inputs, so H = R(q)(I ω + ρ) stays exact while ω changes.
  VariationalIntegrator vi(rigid_body());
  vi.reset(initial(kOmega0));
  const Vector3d h0 = vi.angular_momentum_N();
  Vector3d rho = Vector3d::Zero();
  const double h = 0.1;
  for (int k = 0; k < 2000; ++k) {
    const Vector3d rate = Vector3d(0.05, -0.03, 0.04) * std::cos(0.01 * k) + Vector3d(0.0, 0.02, 0.0);
    vi.set_inputs(Signal3::ramp(rho, rate, vi.state().t_s), Signal3{});
    // Exchange happens at the call: the state-based H is unchanged by it.
    ASSERT_LT((angular_momentum_N(vi.model(), vi.state()) - h0).norm(), 1e-12 * h0.norm());
    vi.advance(h);
    rho += rate * h;
    ASSERT_LT((vi.angular_momentum_N() - h0).norm(), 1e-12 * h0.norm()) << "step " << k;
    ASSERT_LT((angular_momentum_N(vi.model(), vi.state()) - h0).norm(), 1e-12 * h0.norm());
  }
  EXPECT_GT(rho.norm(), 0.5);  // a lot of momentum went into the wheels
}

TEST(VariationalIntegrator, RotorRampThroughSetInputsIsSecondOrderAgainstTheReference) {
  SpacecraftModel ramp_model = rigid_body();
  ramp_model.rotor_momentum_B = Signal3::ramp(Vector3d(0.05, 0.0, -0.1), Vector3d(0.02, -0.01, 0.03), 0.0);
  // Switching the rotor on at t = 0 keeps p = I ω₀, so the body starts at ω₀ − I⁻¹ρ(0).
  const Vector3d omega_start = kOmega0 - ramp_model.inertia_B.inverse() * ramp_model.rotor_momentum_B.value(0.0);
  const ReferenceSamples ref = sample_reference(ramp_model, initial(omega_start), 0.025, 800);  // 20 s
  double err[2];
  for (int level = 0; level < 2; ++level) {
    const int stride = level == 0 ? 2 : 1;
    VariationalIntegrator vi(rigid_body());
    vi.reset(initial(kOmega0));
    vi.set_inputs(ramp_model.rotor_momentum_B, Signal3{});
    EXPECT_LT((vi.state().omega_BN_B - omega_start).norm(), 1e-15);
    err[level] = 0.0;
    for (int k = 1; k * stride <= 800; ++k) {
      vi.advance(stride * 0.025);
      err[level] = std::max(err[level], (vi.state().omega_BN_B - ref.omega[k * stride - 1]).lpNorm<Eigen::Infinity>());
    }
  }
  EXPECT_NEAR(fitted_order(err[0], err[1]), 2.0, 0.15);
}

// ---------------------------------------------------------------- checkpoint and resume

TEST(VariationalIntegrator, ResumingFromStateAndCarryContinuesBitForBit) {
  // A forced gyrostat and a damped body, 400 steps of 0.1 s, cut after 150; the copy resumed
  // from state() and carry() must take the very same steps (a checkpoint-restart of the truth).
  for (const SpacecraftModel& model : {forced_gyrostat(), kane_damped(0.5)}) {
    const AttitudeState x0 = initial(kOmega0, Quat::Identity(), model.damper ? Vector3d(0.1, 0, -0.1) : Vector3d::Zero());
    VariationalIntegrator whole(model);
    whole.reset(x0);
    VariationalIntegrator first(model);
    first.reset(x0);
    for (int k = 0; k < 150; ++k) {
      whole.advance(0.1);
      first.advance(0.1);
    }
    VariationalIntegrator resumed(model);
    resumed.resume(first.state(), first.carry());
    VariationalIntegrator reset_only(model);  // the old restart: p re-formed from ω, cold start
    reset_only.reset(first.state());
    double reset_gap = 0.0;
    for (int k = 150; k < 400; ++k) {
      whole.advance(0.1);
      resumed.advance(0.1);
      reset_only.advance(0.1);
      reset_gap = std::max(reset_gap, (reset_only.state().omega_BN_B - whole.state().omega_BN_B).norm());
    }
    EXPECT_EQ(std::memcmp(resumed.state().q_BN.coeffs().data(), whole.state().q_BN.coeffs().data(), 4 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(resumed.state().omega_BN_B.data(), whole.state().omega_BN_B.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(resumed.body_momentum_B().data(), whole.body_momentum_B().data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(resumed.state().t_s, whole.state().t_s);
    std::printf("[measured] %s: a reset() restart drifts by |dω| = %.3g rad/s over 250 steps; resume(): 0\n",
                model.damper ? "damped body" : "forced gyrostat", reset_gap);
  }
}

TEST(VariationalIntegrator, ResumeRefusesNonFiniteValues) {
  VariationalIntegrator vi(rigid_body());
  VariationalIntegrator::Carry carry;
  carry.p_B = Vector3d(std::nan(""), 0, 0);
  EXPECT_THROW(vi.resume(initial(kOmega0), carry), std::invalid_argument);
  EXPECT_THROW(vi.resume(initial(Vector3d(INFINITY, 0, 0)), VariationalIntegrator::Carry{}), std::invalid_argument);
}

}  // namespace
}  // namespace qvsim::physics
