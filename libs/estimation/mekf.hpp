#pragma once
// The dynamics-driven multiplicative EKF of mekf_spec §5 A (the Fig. 9 filter, no gyro):
// global mean (q̂_BN, ω̂_BN_B), error state x = [δθ; δω] with q_true = q̂ ⊗ exp(δθ) in body axes,
// torque-free dynamics with known J, vector measurements (mekf_update.hpp).
//
// Predict over Δt (any Δt ≥ 0; the filter runs on its own clock t_s):
//   (q̂, ω̂, Φ) = propagator(q̂, ω̂, Δt),   P ← Φ P Φᵀ + Q_d(Δt),   P ← (P + Pᵀ)/2,
//   Q_d(Δt) = q_w [ Δt³/3 1   Δt²/2 1 ;  Δt²/2 1   Δt 1 ]   (white angular-acceleration noise,
//   PSD q_w rad²/s³, added once per interval whatever the substeps).
// With known inputs u (error_state_propagator.hpp: the commanded τ_ext_B and the wheels'
// momentum, held over the interval) the mean and Φ come from propagator.propagate_known(…, u);
// Q_d is unchanged, so the process noise only has to cover what the inputs do not explain.
// Inputs that change within the interval (per dynamics tick: input_schedule.hpp) are given as
// segments; the mean and Φ = Φ_n ⋯ Φ_1 are chained over them and Q_d(Δt) is still added once, for
// the whole interval, so q_w means the same whether the inputs are held or segmented.
// Update: one Joseph-form update of all vectors given, then the reset (mekf_update.hpp).
//
// Failures are reported, never hidden: a predict or update that fails (the integrator cannot
// step, S is not positive definite, anything non-finite) leaves the state untouched and says why.
// The state/step split (predicted(), corrected()) lets the asynchronous estimator keep its own
// checkpoints while this class stays the one place the filter equations live.
#include <memory>
#include <span>

#include "estimation/error_state_propagator.hpp"
#include "estimation/mekf_update.hpp"

namespace qvsim::estimation {

struct MekfState final {
  double t_s = 0.0;
  physics::Quat q_BN = physics::Quat::Identity();
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();
  Matrix6d P = Matrix6d::Identity();
};

struct MekfOptions final {
  double process_noise_psd = 1e-10;  ///< q_w ≥ 0 (rad²/s³)
  UpdateOptions update;
};

enum class PredictStatus {
  ok,
  propagation_failed,  ///< the integrator could not take the step (e.g. past the VI's fold)
  not_finite,          ///< the predicted mean or covariance is not finite
};

/// Known inputs held from the end of the previous segment (or the state's time) to t_end_s.
struct InputSegment final {
  double t_end_s = 0.0;
  KnownInputs inputs;
};

/// Q_d(Δt) above.
Matrix6d process_noise(double psd, double dt_s);

class Mekf final {
 public:
  /// Throws std::invalid_argument for a null propagator, q_w < 0 or an initial state that
  /// set_state() refuses.
  Mekf(std::unique_ptr<ErrorStatePropagator> propagator, const MekfState& initial, MekfOptions options = {});

  /// Predicts the filter state to t ≥ state().t_s (t = t_s is a no-op).
  /// Throws std::invalid_argument for t < state().t_s.
  PredictStatus predict_to(double t_s);
  /// The same with known inputs over [state().t_s, t]. For t > t_s, throws std::invalid_argument also for inputs
  /// the propagator refuses (non-finite, or nonzero to a torque-free one).
  PredictStatus predict_to(double t_s, const KnownInputs& inputs);
  /// The same through input segments (predicted(from, segments, out)).
  PredictStatus predict_to(std::span<const InputSegment> segments);
  /// One update with every measurement given (all taken as simultaneous at state().t_s). When
  /// applied, *nis (if given) is the batch's NIS against the prior (mekf_update.hpp).
  UpdateStatus update(std::span<const VectorMeasurement> measurements, double* nis = nullptr);

  /// The prediction of `from` to t ≥ from.t_s, without touching the filter state.
  PredictStatus predicted(const MekfState& from, double t_s, MekfState& out) const;
  /// The same with known inputs (as predict_to).
  PredictStatus predicted(const MekfState& from, double t_s, const KnownInputs& inputs, MekfState& out) const;
  /// The same with inputs that change over the interval: to segments.back().t_end_s through the
  /// segments in order (ends non-decreasing, the first ≥ from.t_s; throws std::invalid_argument
  /// otherwise, or for inputs the propagator refuses). No segments: out = from.
  PredictStatus predicted(const MekfState& from, std::span<const InputSegment> segments, MekfState& out) const;
  /// The update of `from` by the measurements, without touching the filter state (*nis as update()).
  UpdateStatus corrected(const MekfState& from, std::span<const VectorMeasurement> measurements,
                         MekfState& out, double* nis = nullptr) const;

  const MekfState& state() const { return state_; }
  /// Replaces the state as is (no renormalisation, so a restored checkpoint is bit-identical).
  /// Throws std::invalid_argument for a non-finite state or |q| further than 1e-12 from 1.
  void set_state(const MekfState& state);
  const MekfOptions& options() const { return options_; }
  std::string_view propagator_name() const { return propagator_->name(); }

  /// Health of the current state: P finite, symmetric and positive definite, mean finite.
  CovarianceHealth health() const;

 private:
  std::unique_ptr<ErrorStatePropagator> propagator_;  // its scratch is not filter state
  MekfOptions options_;
  MekfState state_;
};

}  // namespace qvsim::estimation
