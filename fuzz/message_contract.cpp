#include "message_contract.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>

#include <Eigen/Eigenvalues>

namespace qvsim::fuzz {
namespace {

using messages::ValidationLimits;
using Real = long double;

constexpr Real kRounding = 1e-12L;
constexpr Real kDoubleMax = std::numeric_limits<double>::max();

/// Collects the first broken rule.
class Rules final {
 public:
  void require(bool holds, std::string_view rule) {
    if (!holds && first_.empty()) {
      first_ = rule;
    }
  }
  std::string result() const { return first_; }

 private:
  std::string first_;
};

Real norm(const Eigen::Ref<const Eigen::VectorXd>& v) {
  Real sum = 0.0L;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    sum += static_cast<Real>(v[i]) * static_cast<Real>(v[i]);
  }
  return std::sqrt(sum);
}

bool finite(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (!std::isfinite(m.data()[i])) {
      return false;
    }
  }
  return true;
}

/// Finite entries, a norm that is finite in double, and at most `max_norm`.
bool bounded(const Eigen::Ref<const Eigen::VectorXd>& v, Real max_norm) {
  const Real n = norm(v);
  return finite(v) && n <= kDoubleMax && n <= max_norm * (1.0L + kRounding);
}

bool in_range(double x, Real lo, Real hi) { return std::isfinite(x) && x >= lo && x <= hi; }

bool unit(const physics::Quat& q, double tolerance) {
  return finite(q.coeffs()) && std::abs(norm(q.coeffs()) - 1.0L) <= tolerance * (1.0L + 1e-6L);
}

/// 0x20..0x7e, tab, newline, and any byte ≥ 0x80 (UTF-8).
bool printable(const std::string& s) {
  for (const char c : s) {
    const auto b = static_cast<unsigned char>(c);
    if ((b < 0x20 && b != '\t' && b != '\n') || b == 0x7f) {
      return false;
    }
  }
  return true;
}

void header_rules(Rules& r, const messages::Header& h, const ValidationLimits& limits) {
  r.require(h.seq != 0, "header.seq is 0");
  r.require(!h.source.empty() && h.source.size() <= messages::kMaxSourceChars && printable(h.source),
            "header.source is not 1..32 printable characters");
  r.require(in_range(h.sim_time_s, 0.0L, limits.max_sim_time_s), "header.sim_time_s outside [0, max_sim_time_s]");
  r.require(h.wall_time_ns >= limits.min_wall_time_ns && h.wall_time_ns <= limits.max_wall_time_ns,
            "header.wall_time_ns outside the wall-clock range");
}

bool known_mode(messages::ServiceMode mode) { return static_cast<std::uint32_t>(mode) <= 5; }

}  // namespace

std::string contract_violation(const messages::TruthState& m, const ValidationLimits& limits) {
  Rules r;
  header_rules(r, m.header, limits);
  r.require(unit(m.q_BN, limits.quaternion_norm_tolerance), "q_BN is not a unit quaternion");
  r.require(bounded(m.omega_BN_B, limits.max_rate_rad_s), "|omega_BN_B| > max_rate");
  r.require(bounded(m.h_wheels_B, limits.max_momentum_N_m_s), "|h_wheels_B| > max_momentum");
  r.require(bounded(m.omega_DN_B, limits.max_rate_rad_s), "|omega_DN_B| > max_rate");
  r.require(in_range(m.energy_J, 0.0L, limits.max_energy_J), "energy_J outside [0, max_energy]");
  r.require(bounded(m.H_N, limits.max_momentum_N_m_s), "|H_N| > max_momentum");
  r.require(m.has_damper || (m.omega_DN_B.array() == 0.0).all(), "omega_DN_B nonzero without a damper");
  return r.result();
}

std::string contract_violation(const messages::VectorMeasurement& m, const ValidationLimits& limits) {
  Rules r;
  header_rules(r, m.header, limits);
  const Real ref = norm(m.r_N);
  r.require(finite(m.r_N) && ref > 0.0L && ref <= kDoubleMax, "r_N is not a finite nonzero vector");
  r.require(in_range(m.sigma, 0.0L, ref), "sigma outside [0, |r_N|]");
  r.require(bounded(m.b_B, limits.max_vector_ratio * (ref + m.sigma)), "|b_B| > max_vector_ratio (|r_N| + sigma)");
  return r.result();
}

std::string contract_violation(const messages::GyroMeasurement& m, const ValidationLimits& limits) {
  Rules r;
  header_rules(r, m.header, limits);
  r.require(bounded(m.omega_m_B, limits.max_rate_rad_s), "|omega_m_B| > max_rate");
  r.require(in_range(m.sigma_v, 0.0L, limits.max_rate_rad_s), "sigma_v outside [0, max_rate]");
  r.require(in_range(m.sigma_u, 0.0L, limits.max_rate_rad_s), "sigma_u outside [0, max_rate]");
  return r.result();
}

std::string contract_violation(const messages::AttitudeEstimate& m, const ValidationLimits& limits) {
  Rules r;
  header_rules(r, m.header, limits);
  r.require(unit(m.q_BN, limits.quaternion_norm_tolerance), "q_BN is not a unit quaternion");
  r.require(bounded(m.omega_BN_B, limits.max_rate_rad_s), "|omega_BN_B| > max_rate");
  r.require(bounded(m.gyro_bias_B, limits.max_rate_rad_s), "|gyro_bias_B| > max_rate");
  const Eigen::MatrixXd& p = m.covariance;
  const bool sized = p.rows() == p.cols() && (p.rows() == 6 || p.rows() == 9);
  r.require(sized, "covariance is not 6x6 or 9x9");
  r.require(finite(p), "covariance has non-finite entries");
  if (sized && finite(p)) {
    bool symmetric = true;
    bool positive = true;
    bool correlations = true;
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
      positive = positive && p(i, i) > 0.0;
    }
    for (Eigen::Index i = 0; positive && i < p.rows(); ++i) {
      for (Eigen::Index j = 0; j < i; ++j) {
        const Real pij = p(i, j);
        const Real pji = p(j, i);
        const Real scale = std::sqrt(static_cast<Real>(p(i, i)) * static_cast<Real>(p(j, j)));
        symmetric = symmetric && std::abs(pij - pji) <= 1e-9L * scale * (1.0L + 1e-6L);
        correlations = correlations && std::max(std::abs(pij), std::abs(pji)) <=
                                           scale * (1.0L + 1e-9L + 1e-9L) * (1.0L + kRounding);
      }
    }
    r.require(symmetric, "covariance is not symmetric");
    r.require(positive, "covariance has a variance <= 0");
    r.require(correlations, "covariance has a correlation beyond +-1");
    if (symmetric && positive && correlations) {
      // Positive semi-definite: the correlation matrix D^-1/2 P D^-1/2 has no eigenvalue below
      // the validator's tolerance (computed here from the long double scaling).
      Eigen::MatrixXd c(p.rows(), p.cols());
      for (Eigen::Index i = 0; i < p.rows(); ++i) {
        for (Eigen::Index j = 0; j < p.cols(); ++j) {
          const Real pij = (static_cast<Real>(p(i, j)) + static_cast<Real>(p(j, i))) / 2.0L;
          c(i, j) = static_cast<double>(pij / std::sqrt(static_cast<Real>(p(i, i)) * static_cast<Real>(p(j, j))));
        }
      }
      const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c, Eigen::EigenvaluesOnly).eigenvalues()[0];
      r.require(min_eig >= -1e-6, "covariance is not positive semi-definite");
    }
  }
  r.require(in_range(m.last_nis, 0.0L, kDoubleMax), "last_nis is negative or not finite");
  r.require(m.nis_dof != 0 || m.last_nis == 0.0, "last_nis set while nis_dof = 0");
  r.require(m.measurements_used >= m.updates, "fewer measurements used than updates");
  return r.result();
}

std::string contract_violation(const messages::ActuatorCommand& m, const ValidationLimits& limits) {
  Rules r;
  header_rules(r, m.header, limits);
  r.require(bounded(m.torque_B, limits.max_torque_N_m), "|torque_B| > max_torque");
  r.require(static_cast<std::size_t>(m.wheel_torques.size()) <= messages::kMaxWheels, "more than 12 wheel torques");
  bool wheels_ok = true;
  for (Eigen::Index i = 0; i < m.wheel_torques.size(); ++i) {
    wheels_ok = wheels_ok && in_range(m.wheel_torques[i], -limits.max_torque_N_m, limits.max_torque_N_m);
  }
  r.require(wheels_ok, "a wheel torque is not finite or beyond max_torque");
  r.require(m.apply_tick >= m.header.tick, "apply_tick before header.tick");
  return r.result();
}

std::string contract_violation(const messages::ServiceStatus& m, const ValidationLimits& limits) {
  Rules r;
  header_rules(r, m.header, limits);
  r.require(known_mode(m.mode), "unknown mode");
  r.require(in_range(m.tick_jitter_rms_s, 0.0L, limits.max_jitter_s), "tick_jitter_rms_s outside [0, max_jitter]");
  r.require(in_range(m.tick_jitter_max_s, 0.0L, limits.max_jitter_s), "tick_jitter_max_s outside [0, max_jitter]");
  r.require(m.tick_jitter_rms_s <= m.tick_jitter_max_s, "jitter RMS above its maximum");
  return r.result();
}

std::string contract_violation(const messages::Event& m, const ValidationLimits& limits) {
  Rules r;
  header_rules(r, m.header, limits);
  r.require(static_cast<std::uint32_t>(m.kind) <= 4, "unknown kind");
  r.require(static_cast<std::uint32_t>(m.severity) <= 3, "unknown severity");
  r.require(known_mode(m.old_mode) && known_mode(m.new_mode), "unknown mode");
  r.require(!m.text.empty() && m.text.size() <= messages::kMaxEventTextChars && printable(m.text),
            "text is not 1..256 printable characters");
  r.require(m.kind != messages::EventKind::mode_change || m.old_mode != m.new_mode, "a mode change to the same mode");
  return r.result();
}

std::string contract_violation(const messages::FaultCommand& m, const ValidationLimits& limits) {
  Rules r;
  header_rules(r, m.header, limits);
  r.require(static_cast<std::uint32_t>(m.kind) <= 8, "unknown kind");
  r.require(!m.target.empty() && m.target.size() <= messages::kMaxTargetChars && printable(m.target),
            "target is not 1..32 printable characters");
  r.require(m.topic.size() <= messages::kMaxTopicChars && printable(m.topic), "topic is not <= 64 printable characters");
  r.require(m.peer.size() <= messages::kMaxTargetChars && printable(m.peer), "peer is not <= 32 printable characters");
  const std::uint32_t kind = static_cast<std::uint32_t>(m.kind);
  r.require(kind < 1 || kind > 4 || !m.topic.empty(), "a topic fault without a topic");
  r.require(kind <= 4 || m.topic.empty(), "a topic on a kind that is not clear or a topic fault");
  r.require(kind != 7 || !m.peer.empty(), "a loss without a peer");
  r.require(kind == 7 || m.peer.empty(), "a peer on a kind that is not loss");
  const bool probability = kind == 1 || kind == 3 || kind == 4 || kind == 7;  // drop, duplicate, reorder, loss
  r.require(probability ? in_range(m.probability, 0.0L, 1.0L) : m.probability == 0.0,
            "probability outside [0, 1], or not 0 for a kind without one");
  r.require(kind == 2 ? in_range(m.delay_s, 0.0L, 60.0L) : m.delay_s == 0.0,
            "delay outside [0, 60] s, or not 0 for a kind other than delay");
  r.require(kind == 5 ? in_range(m.restart_after_s, 0.0L, kDoubleMax) : m.restart_after_s == 0.0,
            "restart delay negative or not finite, or not 0 for a kind other than kill");
  return r.result();
}

}  // namespace qvsim::fuzz
