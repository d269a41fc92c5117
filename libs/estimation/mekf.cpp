#include "estimation/mekf.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

#include "physics/propagator.hpp"

namespace qvsim::estimation {
namespace {

void validate_state(const MekfState& s) {
  if (!std::isfinite(s.t_s) || !s.q_BN.coeffs().allFinite() || !(std::abs(s.q_BN.norm() - 1.0) <= 1e-12) ||
      !s.omega_BN_B.allFinite() || !s.P.allFinite()) {
    throw std::invalid_argument("mekf: state must be finite with a unit quaternion");
  }
}

}  // namespace

Matrix6d process_noise(double psd, double dt_s) {
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  Matrix6d Q;
  Q.topLeftCorner<3, 3>() = (dt_s * dt_s * dt_s / 3.0) * I3;
  Q.topRightCorner<3, 3>() = (dt_s * dt_s / 2.0) * I3;
  Q.bottomLeftCorner<3, 3>() = (dt_s * dt_s / 2.0) * I3;
  Q.bottomRightCorner<3, 3>() = dt_s * I3;
  return psd * Q;
}

Mekf::Mekf(std::unique_ptr<ErrorStatePropagator> propagator, const MekfState& initial, MekfOptions options)
    : propagator_(std::move(propagator)), options_(options) {
  if (!propagator_) {
    throw std::invalid_argument("mekf: no propagator");
  }
  if (!(options.process_noise_psd >= 0.0) || !std::isfinite(options.process_noise_psd)) {
    throw std::invalid_argument("mekf: process noise PSD must be finite and >= 0");
  }
  set_state(initial);
}

void Mekf::set_state(const MekfState& state) {
  validate_state(state);
  state_ = state;
}

PredictStatus Mekf::predicted(const MekfState& from, double t_s, MekfState& out) const {
  return predicted(from, t_s, KnownInputs{}, out);
}

PredictStatus Mekf::predicted(const MekfState& from, double t_s, const KnownInputs& inputs, MekfState& out) const {
  const InputSegment whole{t_s, inputs};
  return predicted(from, std::span(&whole, 1), out);
}

PredictStatus Mekf::predicted(const MekfState& from, std::span<const InputSegment> segments, MekfState& out) const {
  out = from;
  physics::Quat q = from.q_BN;
  Eigen::Vector3d omega = from.omega_BN_B;
  std::optional<Matrix6d> Phi;  // unset while no segment has length (one segment: its Φ, same bits)
  double t = from.t_s;
  for (const InputSegment& s : segments) {
    const double dt = s.t_end_s - t;
    if (!(dt >= 0.0)) {
      throw std::invalid_argument("mekf: cannot predict backwards in time");
    }
    if (dt == 0.0) {
      continue;
    }
    Prediction p;
    try {
      p = propagator_->propagate_known(q, omega, dt, s.inputs);
    } catch (const physics::IntegrationError&) {
      return PredictStatus::propagation_failed;
    }
    q = p.q_BN;
    omega = p.omega_BN_B;
    Phi = Phi ? Matrix6d(p.Phi * *Phi) : p.Phi;
    t = s.t_end_s;
  }
  if (!Phi) {
    return PredictStatus::ok;
  }
  Matrix6d P = *Phi * from.P * Phi->transpose() + process_noise(options_.process_noise_psd, t - from.t_s);
  symmetrize(P);
  if (!P.allFinite() || !q.coeffs().allFinite() || !omega.allFinite()) {
    return PredictStatus::not_finite;
  }
  out.t_s = t;
  out.q_BN = q;
  out.omega_BN_B = omega;
  out.P = P;
  return PredictStatus::ok;
}

UpdateStatus Mekf::corrected(const MekfState& from, std::span<const VectorMeasurement> measurements,
                             MekfState& out, double* nis) const {
  out = from;  // vector_update leaves it untouched on failure
  return vector_update(out.q_BN, out.omega_BN_B, out.P, measurements, options_.update, nis);
}

PredictStatus Mekf::predict_to(double t_s) {
  return predict_to(t_s, KnownInputs{});
}

PredictStatus Mekf::predict_to(double t_s, const KnownInputs& inputs) {
  MekfState next;
  const PredictStatus status = predicted(state_, t_s, inputs, next);
  if (status == PredictStatus::ok) {
    state_ = next;
  }
  return status;
}

PredictStatus Mekf::predict_to(std::span<const InputSegment> segments) {
  MekfState next;
  const PredictStatus status = predicted(state_, segments, next);
  if (status == PredictStatus::ok) {
    state_ = next;
  }
  return status;
}

UpdateStatus Mekf::update(std::span<const VectorMeasurement> measurements, double* nis) {
  MekfState next;
  const UpdateStatus status = corrected(state_, measurements, next, nis);
  if (status == UpdateStatus::applied) {
    state_ = next;
  }
  return status;
}

CovarianceHealth Mekf::health() const {
  CovarianceHealth h = check_covariance(state_.P);
  h.finite = h.finite && state_.q_BN.coeffs().allFinite() && state_.omega_BN_B.allFinite();
  return h;
}

}  // namespace qvsim::estimation
