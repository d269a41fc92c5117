#include "physics/midpoint_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "physics/support/reference_integrator.hpp"
#include "physics/support/torque_free_top.hpp"

namespace qvsim::physics {
namespace {

const Vector3d kInertia(1.0, 2.0, 3.0);
const Vector3d kOmega0(std::numbers::pi / 4, -std::numbers::pi / 5, std::numbers::pi / 6);  // vi_spec §10

SpacecraftModel free_body() {
  SpacecraftModel m;
  m.inertia_B = kInertia.asDiagonal();
  return m;
}

AttitudeState start(bool with_damper = false) {
  AttitudeState s;
  s.omega_BN_B = kOmega0;
  if (with_damper) {
    s.omega_DN_B = kOmega0;  // co-rotating damper (vi_spec §10.4)
  }
  return s;
}

double fitted_order(const std::vector<double>& h, const std::vector<double>& err) {
  const double n = static_cast<double>(h.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double x = std::log(h[i]);
    const double y = std::log(err[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// Runs `steps` fixed steps; returns the final state and the largest Newton count of one step.
struct RunResult final {
  AttitudeState state;
  int max_newton = 0;
};

RunResult run(const SpacecraftModel& model, const AttitudeState& s0, double h, int steps) {
  MidpointIntegrator mid(model);
  mid.reset(s0);
  RunResult r;
  for (int i = 0; i < steps; ++i) {
    const StepReport rep = mid.advance(h);
    EXPECT_EQ(rep.substeps, 1);
    r.max_newton = std::max(r.max_newton, rep.newton_iterations);
  }
  r.state = mid.state();
  return r;
}

bool same_state(const AttitudeState& a, const AttitudeState& b) {
  return a.t_s == b.t_s && quat_to_xyzw(a.q_BN) == quat_to_xyzw(b.q_BN) && a.omega_BN_B == b.omega_BN_B &&
         a.omega_DN_B == b.omega_DN_B;
}

TEST(MidpointIntegrator, SecondOrderOnTheFreeAsymmetricTop) {
  const testing::TorqueFreeTop top(kInertia, kOmega0);
  const double t_end = 10.0;
  std::vector<double> hs, errs;
  for (const double h : {0.1, 0.05, 0.025}) {
    const RunResult r = run(free_body(), start(), h, static_cast<int>(std::lround(t_end / h)));
    EXPECT_LE(r.max_newton, 5);
    hs.push_back(h);
    errs.push_back(std::max((r.state.omega_BN_B - top.omega_B(t_end)).lpNorm<Eigen::Infinity>(),
                            angle_between(r.state.q_BN, top.q_BN(t_end))));
  }
  EXPECT_NEAR(fitted_order(hs, errs), 2.0, 0.1);
}

TEST(MidpointIntegrator, SecondOrderWithTimeVaryingRotorMomentumAndTorque) {
  // The inputs are sampled once, at t + h/2; a wrong sampling time would drop the order to 1.
  SpacecraftModel m = free_body();
  m.rotor_momentum_B.offset = Vector3d(0.1, -0.2, 0.3);
  m.rotor_momentum_B.amplitude = Vector3d(0.2, 0.1, -0.15);
  m.rotor_momentum_B.angular_frequency = Vector3d::Constant(0.5);
  m.torque_ext_B.amplitude = Vector3d(0.1, 0.1, -0.1);
  m.torque_ext_B.angular_frequency = Vector3d(0.5, 0.3, 0.7);
  m.torque_ext_B.phase = Vector3d(std::numbers::pi / 2, 0.0, std::numbers::pi / 2);
  const double t_end = 10.0;
  testing::ReferenceIntegrator ref(m, 1e-3);
  ref.reset(start());
  ref.advance_to(t_end);
  std::vector<double> hs, errs;
  for (const double h : {0.1, 0.05, 0.025}) {
    const RunResult r = run(m, start(), h, static_cast<int>(std::lround(t_end / h)));
    hs.push_back(h);
    errs.push_back(std::max((r.state.omega_BN_B - ref.omega_B()).lpNorm<Eigen::Infinity>(),
                            angle_between(r.state.q_BN, ref.q_BN())));
  }
  EXPECT_NEAR(fitted_order(hs, errs), 2.0, 0.1);
}

TEST(MidpointIntegrator, KeepsTheQuadraticInvariantsOfTheFreeBodyButNotTheDirectionOfH) {
  // E = ½ωᵀIω, |I ω|² and |q|² are quadratic first integrals, which the midpoint rule preserves
  // exactly (up to round-off); H_N = R(q) I ω is cubic and is not preserved (vi_spec §10.3).
  const SpacecraftModel m = free_body();
  MidpointIntegrator mid(m);
  mid.reset(start());
  const double e0 = mid.energy();
  const double h0 = angular_momentum_B(m, mid.state()).norm();
  const Vector3d hn0 = mid.angular_momentum_N();
  double e_err = 0, h_err = 0, q_err = 0, hn_drift = 0;
  int max_newton = 0;
  for (int k = 0; k < 10'000; ++k) {
    max_newton = std::max(max_newton, mid.advance(0.2).newton_iterations);
    e_err = std::max(e_err, std::abs(mid.energy() - e0) / e0);
    h_err = std::max(h_err, std::abs(angular_momentum_B(m, mid.state()).norm() - h0) / h0);
    q_err = std::max(q_err, std::abs(mid.state().q_BN.norm() - 1.0));
    hn_drift = std::max(hn_drift, (mid.angular_momentum_N() - hn0).norm() / hn0.norm());
  }
  EXPECT_LT(e_err, 1e-11);
  EXPECT_LT(h_err, 1e-11);
  EXPECT_LT(q_err, 1e-11);
  // The direction wanders at the level of the O(h²) attitude error, well above round-off.
  EXPECT_GT(hn_drift, 1e-4);
  EXPECT_LT(hn_drift, 5e-2);
  EXPECT_LE(max_newton, 5);
}

TEST(MidpointIntegrator, StiffKaneDamperStaysStableAndDissipatesMonotonically) {
  // vi_spec §10.4, C = 100, h = 0.3: hλ ≈ 180, where explicit RK4 explodes. For the quadratic E,
  // E₁ − E₀ = h ∇E(x̄)·F(x̄) = −h C |ω̄_D − ω̄|² ≤ 0 exactly, and |p + π| (body axes) is a quadratic
  // first integral; the energy approaches E∞ = |H|²/(2 (I₃ + I_D)) from above.
  SpacecraftModel m = free_body();
  m.damper = KaneDamper{0.2, 100.0};
  MidpointIntegrator mid(m);
  mid.reset(start(true));
  const double e0 = mid.energy();
  const double h_mag = angular_momentum_B(m, mid.state()).norm();
  const double e_inf = h_mag * h_mag / (2.0 * 3.2);
  double e_prev = e0;
  double max_rise = 0.0;
  double h_err = 0.0;
  int max_newton = 0;
  for (int k = 0; k < 1000; ++k) {
    max_newton = std::max(max_newton, mid.advance(0.3).newton_iterations);
    max_rise = std::max(max_rise, mid.energy() - e_prev);
    e_prev = mid.energy();
    h_err = std::max(h_err, std::abs(angular_momentum_B(m, mid.state()).norm() - h_mag) / h_mag);
  }
  EXPECT_LT(max_rise, 1e-14 * e0);
  EXPECT_LT(h_err, 1e-12);
  EXPECT_LE(max_newton, 5);
  const double e_end = mid.energy();
  EXPECT_GT(e_end, e_inf);
  EXPECT_LT(e_end, e0);

  testing::ReferenceIntegrator ref(m, 1e-3);  // h λ = 0.6: well inside RK4's stability interval
  ref.reset(start(true));
  ref.advance_to(300.0);
  AttitudeState s_ref;
  s_ref.omega_BN_B = ref.omega_B();
  s_ref.omega_DN_B = ref.omega_D_B();
  // The slow decay (E₀ − E(300) ≈ 0.02) is followed to a small fraction of itself.
  EXPECT_NEAR(e_end, kinetic_energy(m, s_ref), 5e-4);
}

TEST(MidpointIntegrator, FailedNewtonThrowsAndLeavesTheStateUnchanged) {
  // One Newton iteration cannot solve the nonlinear step to 1e-14 at any subdivision depth.
  NewtonOptions newton;
  newton.max_iterations = 1;
  newton.max_subdivision_depth = 3;
  MidpointIntegrator mid(free_body(), newton);
  mid.reset(start());
  const AttitudeState before = mid.state();
  EXPECT_THROW(mid.advance(0.2), IntegrationError);
  EXPECT_TRUE(same_state(mid.state(), before));
}

TEST(MidpointIntegrator, FailedStepIsSubdividedIntoHalves) {
  // From the guess x₁ = x₀ the whole step h = 0.6 needs 4 Newton iterations, a half step 3: with
  // the cap at 3 the step is split once, and equals two plain steps of h/2.
  NewtonOptions newton;
  newton.max_iterations = 3;
  MidpointIntegrator mid(free_body(), newton);
  mid.reset(start());
  const StepReport rep = mid.advance(0.6);
  EXPECT_EQ(rep.substeps, 2);
  EXPECT_DOUBLE_EQ(mid.state().t_s, 0.6);

  MidpointIntegrator plain(free_body());
  plain.reset(start());
  EXPECT_EQ(plain.advance(0.6).substeps, 1);  // uncapped, the whole step converges
  plain.reset(start());
  plain.advance(0.3);
  plain.advance(0.3);
  EXPECT_LT((mid.state().omega_BN_B - plain.state().omega_BN_B).lpNorm<Eigen::Infinity>(), 1e-14);
  EXPECT_LT(angle_between(mid.state().q_BN, plain.state().q_BN), 1e-14);
}

TEST(MidpointIntegrator, RejectsANonPositiveStep) {
  MidpointIntegrator mid(free_body());
  mid.reset(start());
  EXPECT_THROW(mid.advance(0.0), IntegrationError);
  EXPECT_EQ(mid.state().t_s, 0.0);
}

}  // namespace
}  // namespace qvsim::physics
