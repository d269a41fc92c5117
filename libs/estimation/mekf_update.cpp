#include "estimation/mekf_update.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace qvsim::estimation {
namespace {

constexpr int kMaxBlockVectors = 4;
constexpr int kMaxBlockRows = 3 * kMaxBlockVectors;
using BlockH = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxBlockRows, 6>;
using BlockVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBlockRows, 1>;
using BlockSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBlockRows, kMaxBlockRows>;
using BlockGainT = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxBlockRows, 6>;

void validate(const VectorMeasurement& m) {
  if (!m.b_B.allFinite() || !m.r_N.allFinite() || !std::isfinite(m.sigma) || !(m.sigma > 0.0)) {
    throw std::invalid_argument("vector update: measurement must be finite with sigma > 0");
  }
}

}  // namespace

Correction compute_correction(const physics::Quat& q_BN, const Matrix6d& P,
                              std::span<const VectorMeasurement> measurements, UpdateMode mode) {
  const Eigen::Matrix3d dcm_NB = physics::dcm(q_BN).transpose();  // A(q̂)
  const int block = mode == UpdateMode::batch ? kMaxBlockVectors : 1;
  Correction out;
  out.P = P;
  const int count = static_cast<int>(measurements.size());
  for (int first = 0; first < count; first += block) {
    const int n = std::min(block, count - first);
    BlockH H = BlockH::Zero(3 * n, 6);
    BlockVector y(3 * n);
    BlockVector r_diag(3 * n);
    for (int i = 0; i < n; ++i) {
      const VectorMeasurement& m = measurements[static_cast<std::size_t>(first + i)];
      validate(m);
      const Eigen::Vector3d b_hat = dcm_NB * m.r_N;
      H.block<3, 3>(3 * i, 0) = physics::skew(b_hat);
      y.segment<3>(3 * i) = m.b_B - b_hat;
      r_diag.segment<3>(3 * i).setConstant(m.sigma * m.sigma);
    }
    y -= H * out.dx;  // residual at the same linearisation point after earlier blocks
    const BlockGainT HP = H * out.P;
    BlockSquare S = HP * H.transpose();
    S.diagonal() += r_diag;
    const Eigen::LLT<BlockSquare> llt(S);
    if (llt.info() != Eigen::Success) {
      out.status = UpdateStatus::innovation_not_positive_definite;
      return out;
    }
    out.nis += y.dot(llt.solve(y));       // y'ᵀ S⁻¹ y' of this block
    const BlockGainT Kt = llt.solve(HP);  // Kᵀ = S⁻¹ H P
    out.dx += Kt.transpose() * y;
    Matrix6d IKH = Matrix6d::Identity();
    IKH.noalias() -= Kt.transpose() * H;
    out.P = IKH * out.P * IKH.transpose() + Kt.transpose() * r_diag.asDiagonal() * Kt;
    symmetrize(out.P);
  }
  if (!out.dx.allFinite() || !out.P.allFinite()) {
    out.status = UpdateStatus::not_finite;
  }
  return out;
}

void apply_reset(const Vector6d& dx, physics::Quat& q_BN, Eigen::Vector3d& x2) {
  q_BN = physics::normalized(q_BN * physics::exp_map(dx.head<3>()));
  x2 += dx.tail<3>();
}

UpdateStatus vector_update(physics::Quat& q_BN, Eigen::Vector3d& x2, Matrix6d& P,
                           std::span<const VectorMeasurement> measurements, const UpdateOptions& options,
                           double* nis) {
  Correction c = compute_correction(q_BN, P, measurements, options.mode);
  if (c.status != UpdateStatus::applied) {
    return c.status;
  }
  if (options.covariance_reset) {
    Matrix6d T = Matrix6d::Identity();
    T.topLeftCorner<3, 3>() -= 0.5 * physics::skew(c.dx.head<3>());
    c.P = T * c.P * T.transpose();
    symmetrize(c.P);
  }
  apply_reset(c.dx, q_BN, x2);
  P = c.P;
  if (nis != nullptr) {
    *nis = c.nis;
  }
  return UpdateStatus::applied;
}

void NisStatistics::record(double nis, std::size_t vectors, bool new_information) {
  if (!std::isfinite(nis) || vectors == 0) {
    return;
  }
  last = nis;
  last_dof = static_cast<std::uint32_t>(3 * vectors);
  if (new_information) {
    per_dof_sum += nis / static_cast<double>(last_dof);
    ++count;
  }
}

void symmetrize(Matrix6d& P) {
  const Matrix6d Pt = P.transpose();
  P = 0.5 * (P + Pt);
}

CovarianceHealth check_covariance(const Matrix6d& P) {
  CovarianceHealth h;
  h.finite = P.allFinite();
  if (!h.finite) {
    return h;
  }
  const double scale = P.cwiseAbs().maxCoeff();
  h.symmetric = (P - P.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(P, Eigen::EigenvaluesOnly);
  h.min_eigenvalue = eig.eigenvalues().minCoeff();
  h.positive_definite = eig.info() == Eigen::Success && h.min_eigenvalue > 0.0;
  return h;
}

}  // namespace qvsim::estimation
