#include "physics/dormand_prince_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace qvsim::physics {
namespace {

using Stages = Eigen::Matrix<double, 10, 7>;

// Dormand–Prince 5(4) tableau as in ode45.m: nodes c, rows of the Runge–Kutta matrix a, the
// 5th-order weights b (= row 7, hence FSAL) and the error weights E = b − b̂ (7 stages).
constexpr double kC[7] = {0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0};
constexpr double kA[7][6] = {
    {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0},
    {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0},
    {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0},
    {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0},
    {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0},
};
constexpr double kE[7] = {71.0 / 57600.0,      0.0,          -71.0 / 16695.0, 71.0 / 1920.0,
                          -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0};
// ntrp45's continuous extension (Shampine 1986): y(t + s h) = y + h Σ_j k_j Σ_m BI[j][m] s^(m+1).
// It is 4th order, C¹, and reproduces y_new at s = 1.
constexpr double kBI[7][4] = {
    {1.0, -183.0 / 64.0, 37.0 / 12.0, -145.0 / 128.0},
    {0.0, 0.0, 0.0, 0.0},
    {0.0, 1500.0 / 371.0, -1000.0 / 159.0, 1000.0 / 371.0},
    {0.0, -125.0 / 32.0, 125.0 / 12.0, -375.0 / 64.0},
    {0.0, 9477.0 / 3392.0, -729.0 / 106.0, 25515.0 / 6784.0},
    {0.0, -11.0 / 7.0, 11.0 / 3.0, -55.0 / 28.0},
    {0.0, 3.0 / 2.0, -4.0, 5.0 / 2.0},
};

constexpr double kPow = 1.0 / 5.0;  // 1 / (order of the error estimate + 1)

// MATLAB's eps(t): the spacing of doubles at |t|. ode45's smallest step is 16 eps(t).
double min_step(double t_s) {
  const double a = std::abs(t_s);
  return 16.0 * (std::nextafter(a, std::numeric_limits<double>::infinity()) - a);
}

}  // namespace

DormandPrinceIntegrator::DormandPrinceIntegrator(const SpacecraftModel& model, DormandPrinceOptions options)
    : ode_(model), options_(options) {
  if (!(options_.relative_tolerance > 0.0) || !(options_.absolute_tolerance > 0.0)) {
    throw std::invalid_argument("rk45: tolerances must be > 0");
  }
  if (!(options_.initial_step_s >= 0.0) || !(options_.max_step_s >= 0.0) || options_.max_steps <= 0) {
    throw std::invalid_argument("rk45: initial/max step must be >= 0 and max_steps > 0");
  }
  reset(AttitudeState{});
}

void DormandPrinceIntegrator::reset(const AttitudeState& state) {
  state_ = state;
  internal_ = Internal{};
  internal_.t_node_s = state.t_s;
  internal_.x_node = to_ode_vector(state);
}

StepReport DormandPrinceIntegrator::advance(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw IntegrationError("rk45: output interval must be finite and > 0");
  }
  const double rtol = options_.relative_tolerance;
  const double threshold = options_.absolute_tolerance / rtol;
  const double hmax = options_.max_step_s > 0.0 ? options_.max_step_s : std::numeric_limits<double>::infinity();
  const double t_out = state_.t_s + dt_s;

  Internal s = internal_;  // committed only on success
  StepReport report;
  report.substeps = 0;

  if (!s.started) {
    s.k1_node = ode_.rate(s.t_node_s, s.x_node);
    ++report.rhs_evaluations;
    if (options_.initial_step_s > 0.0) {
      s.h_next_s = std::min(hmax, std::max(min_step(s.t_node_s), options_.initial_step_s));
    } else {
      // ode45's heuristic: the step over which y changes, to first order, by 0.8·RelTol^(1/5)
      // relative to max(|y₀|, threshold): rh = ‖f₀ ./ max(|y₀|, threshold)‖∞ / (0.8 RelTol^(1/5)),
      // h = 1/rh. ode45 also caps it by the span tfinal − t₀, which has no analogue for an
      // open-ended propagator; if f₀ = 0 there is no scale at all, and 1 s (or max_step) is tried.
      const double rh = (s.k1_node.array() / s.x_node.array().abs().max(threshold)).abs().maxCoeff() /
                        (0.8 * std::pow(rtol, kPow));
      double absh = rh > 0.0 ? 1.0 / rh : 1.0;
      absh = std::min(hmax, absh);
      s.h_next_s = std::max(absh, min_step(s.t_node_s));
    }
    s.started = true;
  }

  long steps_this_call = 0;
  while (s.t_node_s < t_out) {
    if (++steps_this_call > options_.max_steps) {
      std::ostringstream msg;
      msg << "rk45: more than " << options_.max_steps << " internal steps in one advance, stopped at t = "
          << s.t_node_s << " s";
      throw IntegrationError(msg.str());
    }
    const double t = s.t_node_s;
    const OdeVector y = s.x_node;
    Stages k;
    k.col(0) = s.k1_node;
    double absh = std::min(hmax, std::max(min_step(t), s.h_next_s));
    bool no_failed = true;
    double h = 0.0;
    double err = 0.0;
    OdeVector y_new;
    // One step, retried with smaller h until the error test passes (ode45's inner loop).
    for (;;) {
      const double hmin = min_step(t);
      for (int j = 1; j < 7; ++j) {
        OdeVector yj = y;
        for (int m = 0; m < j; ++m) {
          yj += (absh * kA[j][m]) * k.col(m);
        }
        k.col(j) = ode_.rate(t + kC[j] * absh, yj);
        if (j == 6) {
          y_new = yj;
        }
      }
      report.rhs_evaluations += 6;
      const double t_new = t + absh;
      h = t_new - t;  // "purify" h as ode45 does, so t + h is exactly the node time
      // ode45's error test: h ‖(Σ E_j k_j) ./ max(max(|y|, |y_new|), AbsTol/RelTol)‖∞ ≤ RelTol.
      OdeVector e = OdeVector::Zero();
      for (int j = 0; j < 7; ++j) {
        e += kE[j] * k.col(j);
      }
      err = absh * (e.array() / y.array().abs().max(y_new.array().abs()).max(threshold)).abs().maxCoeff();
      if (!std::isfinite(err) || !y_new.allFinite() || !k.col(6).allFinite()) {
        err = std::numeric_limits<double>::infinity();  // reject and shrink by the largest factor
      }
      if (err <= rtol) {
        break;
      }
      ++s.rejected_steps;
      if (absh <= hmin) {
        std::ostringstream msg;
        msg << "rk45: step size underflow (h = " << absh << " s) at t = " << t << " s; error test "
            << (std::isfinite(err) ? "not met" : "non-finite");
        throw IntegrationError(msg.str());
      }
      // First failure: predicted step with safety 0.8, shrinking at most 10x; further failures
      // of the same step halve it.
      if (no_failed) {
        no_failed = false;
        absh = std::max(hmin, absh * std::max(0.1, 0.8 * std::pow(rtol / err, kPow)));
      } else {
        absh = std::max(hmin, 0.5 * absh);
      }
    }
    ++s.accepted_steps;
    ++report.substeps;
    // After a step accepted at the first try, ode45 aims at 0.8 of the step predicted to give an
    // error of RelTol (written as 1/(1.25 (err/RelTol)^(1/5))), growing at most 5x. After a
    // rejection the reduced step is kept for the next step.
    if (no_failed) {
      const double temp = 1.25 * std::pow(err / rtol, kPow);
      absh = temp > 0.2 ? absh / temp : 5.0 * absh;
    }
    s.t_step_s = t;
    s.h_step_s = h;
    s.x_step = y;
    s.k_step = k;
    s.t_node_s = t + h;
    s.x_node = y_new;
    s.k1_node = k.col(6);
    s.h_next_s = absh;
  }

  OdeVector x_out;
  if (t_out == s.t_node_s) {
    x_out = s.x_node;
  } else {
    // t_out lies inside the last accepted step (t_step, t_node).
    const double sigma = (t_out - s.t_step_s) / s.h_step_s;
    x_out = s.x_step;
    for (int j = 0; j < 7; ++j) {
      const double w = sigma * (kBI[j][0] + sigma * (kBI[j][1] + sigma * (kBI[j][2] + sigma * kBI[j][3])));
      x_out += (s.h_step_s * w) * s.k_step.col(j);
    }
  }
  s.rhs_evaluations += report.rhs_evaluations;
  internal_ = s;
  state_ = from_ode_vector(x_out, t_out);
  return report;
}

}  // namespace qvsim::physics
