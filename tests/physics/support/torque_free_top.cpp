#include "physics/support/torque_free_top.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "physics/support/jacobi_elliptic.hpp"

namespace qvsim::physics::testing {
namespace {

// 8-point Gauss–Legendre on [−1, 1] (exact for polynomials of degree 15).
constexpr std::array<double, 8> kGaussNodes = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                               -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                               0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kGaussWeights = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                                 0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                                 0.2223810344533745, 0.1012285362903763};

Matrix3d rot_x(double c, double s) {
  Matrix3d r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}

Matrix3d rot_z(double c, double s) {
  Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

}  // namespace

TorqueFreeTop::TorqueFreeTop(const Vector3d& principal_inertia, const Vector3d& omega0_B, const Quat& q0_BN)
    : inertia_(principal_inertia) {
  const Vector3d& i = inertia_;
  if (!(i[0] > 0.0 && i[0] < i[1] && i[1] < i[2])) {
    throw std::invalid_argument("TorqueFreeTop needs 0 < I1 < I2 < I3");
  }
  const Vector3d& w = omega0_B;
  const Vector3d w2 = w.cwiseProduct(w);
  energy_ = 0.5 * i.dot(w2);
  momentum_ = i.cwiseProduct(w).norm();
  // 2EI₃ − M², M² − 2EI₁ and M² − 2EI₂ as sums of terms without cancellation.
  const double d3 = i[0] * (i[2] - i[0]) * w2[0] + i[1] * (i[2] - i[1]) * w2[1];
  const double d1 = i[1] * (i[1] - i[0]) * w2[1] + i[2] * (i[2] - i[0]) * w2[2];
  const double d2 = i[2] * (i[2] - i[1]) * w2[2] - i[0] * (i[1] - i[0]) * w2[0];
  const double prod = i[0] * i[1] * i[2];
  if (d2 > 0.0) {  // major axis
    a_ = 0;
    amp_a_ = std::sqrt(d3 / (i[0] * (i[2] - i[0])));
    amp_2_ = std::sqrt(d3 / (i[1] * (i[2] - i[1])));
    amp_c_ = std::sqrt(d1 / (i[2] * (i[2] - i[0])));
    lambda_ = std::sqrt((i[2] - i[1]) * d1 / prod);
    m_ = (i[1] - i[0]) * d3 / ((i[2] - i[1]) * d1);
    j_ = 1;  // (j, k, a) = (2, 3, 1)
    k_ = 2;
  } else if (d2 < 0.0) {  // minor axis
    a_ = 2;
    amp_a_ = std::sqrt(d1 / (i[2] * (i[2] - i[0])));
    amp_2_ = std::sqrt(d1 / (i[1] * (i[1] - i[0])));
    amp_c_ = std::sqrt(d3 / (i[0] * (i[2] - i[0])));
    lambda_ = std::sqrt((i[1] - i[0]) * d3 / prod);
    m_ = (i[2] - i[1]) * d1 / ((i[1] - i[0]) * d3);
    j_ = 0;  // (j, k, a) = (1, 2, 3)
    k_ = 1;
  } else {
    throw std::invalid_argument("TorqueFreeTop: start on the separatrix M^2 = 2 E I2");
  }
  const int c = 2 - a_;
  sigma_ = std::signbit(w[c]) ? -1.0 : 1.0;
  const double sn0 = amp_2_ > 0.0 ? w[1] / (sigma_ * amp_2_) : 0.0;
  const double cn0 = amp_a_ > 0.0 ? w[a_] / amp_a_ : 1.0;
  u0_ = elliptic_f(std::atan2(sn0, cn0), m_);

  // One period of φ̇, tabulated at the panel boundaries.
  period_phi_ = 2.0 * complete_elliptic_k(m_) / lambda_;
  const double width = period_phi_ / kPanels;
  phi_table_[0] = 0.0;
  for (int p = 0; p < kPanels; ++p) {
    double sum = 0.0;
    for (int g = 0; g < 8; ++g) {
      sum += kGaussWeights[g] * precession_rate((p + 0.5 + 0.5 * kGaussNodes[g]) * width);
    }
    phi_table_[p + 1] = phi_table_[p] + 0.5 * width * sum;
  }

  // Inertial frame: R(q₀) = R_NH R_HB(0).
  const Matrix3d r0 = dcm(normalized(q0_BN));
  n_from_h_frame_ = r0 * h_frame_from_body(0.0).transpose();
  momentum_N_ = r0 * i.cwiseProduct(w);
}

double TorqueFreeTop::omega_period_s() const { return 2.0 * period_phi_; }

Vector3d TorqueFreeTop::omega_B(double t_s) const {
  const JacobiValues v = jacobi_elliptic(lambda_ * t_s + u0_, m_);
  Vector3d w;
  w[a_] = amp_a_ * v.cn;
  w[1] = sigma_ * amp_2_ * v.sn;
  w[2 - a_] = sigma_ * amp_c_ * v.dn;
  return w;
}

double TorqueFreeTop::precession_rate(double t_s) const {
  const Vector3d w = omega_B(t_s);
  const double ij = inertia_[j_];
  const double ik = inertia_[k_];
  const double wj2 = w[j_] * w[j_];
  const double wk2 = w[k_] * w[k_];
  return momentum_ * (ij * wj2 + ik * wk2) / (ij * ij * wj2 + ik * ik * wk2);
}

double TorqueFreeTop::precession_angle(double t_s) const {
  const double periods = std::floor(t_s / period_phi_);
  const double r = t_s - periods * period_phi_;
  const double width = period_phi_ / kPanels;
  const int p = std::min(kPanels - 1, static_cast<int>(r / width));
  const double t_start = periods * period_phi_ + p * width;  // the rate is periodic; t is absolute
  const double part = t_s - t_start;
  double sum = 0.0;
  for (int g = 0; g < 8; ++g) {
    sum += kGaussWeights[g] * precession_rate(t_start + 0.5 * part * (1.0 + kGaussNodes[g]));
  }
  return periods * phi_table_[kPanels] + phi_table_[p] + 0.5 * part * sum;
}

Matrix3d TorqueFreeTop::h_frame_from_body(double t_s) const {
  const Vector3d b = inertia_.cwiseProduct(omega_B(t_s)) / momentum_;
  // (j, k, a) components: b = (sin θ sin ψ, sin θ cos ψ, cos θ); sin θ > 0 always (see header).
  const double sin_theta = std::hypot(b[j_], b[k_]);
  const double cos_theta = b[a_];
  const double sin_psi = b[j_] / sin_theta;
  const double cos_psi = b[k_] / sin_theta;
  const double phi = precession_angle(t_s);
  Matrix3d perm = Matrix3d::Zero();  // (j, k, a) components = perm · body components
  perm(0, j_) = 1.0;
  perm(1, k_) = 1.0;
  perm(2, a_) = 1.0;
  return rot_z(std::cos(phi), std::sin(phi)) * rot_x(cos_theta, sin_theta) * rot_z(cos_psi, sin_psi) * perm;
}

Quat TorqueFreeTop::q_BN(double t_s) const {
  const Matrix3d r = n_from_h_frame_ * h_frame_from_body(t_s);
  return Quat(r);
}

}  // namespace qvsim::physics::testing
