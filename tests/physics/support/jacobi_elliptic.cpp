#include "physics/support/jacobi_elliptic.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace qvsim::physics::testing {
namespace {

void check_parameter(double m) {
  if (!(m >= 0.0 && m < 1.0)) {
    throw std::invalid_argument("elliptic parameter m must lie in [0, 1)");
  }
}

}  // namespace

JacobiValues jacobi_elliptic(double u, double m) {
  check_parameter(m);
  // The AGM converges quadratically: 2^-52 is reached in at most ~7 levels for m ≤ 1 − 1e-16.
  constexpr int kMaxLevels = 16;
  std::array<double, kMaxLevels + 1> a{};
  std::array<double, kMaxLevels + 1> c{};
  a[0] = 1.0;
  double b = std::sqrt(1.0 - m);
  c[0] = std::sqrt(m);
  int n = 0;
  while (n < kMaxLevels && std::abs(c[n]) > 1e-17 * a[n]) {
    a[n + 1] = 0.5 * (a[n] + b);
    c[n + 1] = 0.5 * (a[n] - b);
    b = std::sqrt(a[n] * b);
    ++n;
  }
  double phi = std::ldexp(a[n] * u, n);
  for (int i = n; i >= 1; --i) {
    phi = 0.5 * (phi + std::asin(c[i] / a[i] * std::sin(phi)));
  }
  JacobiValues v;
  v.am = phi;
  v.sn = std::sin(phi);
  v.cn = std::cos(phi);
  v.dn = std::sqrt(1.0 - m * v.sn * v.sn);
  return v;
}

double complete_elliptic_k(double m) {
  check_parameter(m);
  double a = 1.0;
  double b = std::sqrt(1.0 - m);
  // Quadratic convergence; the cap only guards against a and b alternating in the last bit.
  for (int i = 0; i < 32 && std::abs(a - b) > 2e-16 * a; ++i) {
    const double a_next = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = a_next;
  }
  return std::numbers::pi / (a + b);  // π / (2 AGM), AGM ≈ (a + b)/2 at convergence
}

double elliptic_f(double phi, double m) {
  check_parameter(m);
  // F(nπ + φ_r) = 2nK + F(φ_r) with |φ_r| ≤ π/2, and F(φ_r) ∈ [−K, K]: Newton on am(u) = φ_r
  // (dam/du = dn > 0), kept inside a shrinking bracket because dn can be as small as √(1 − m).
  const double k = complete_elliptic_k(m);
  const double n = std::round(phi / std::numbers::pi);
  const double phi_r = phi - n * std::numbers::pi;
  double lo = -k;
  double hi = k;
  double u = phi_r * (2.0 * k / std::numbers::pi);
  for (int i = 0; i < 200; ++i) {
    const JacobiValues v = jacobi_elliptic(u, m);
    const double err = v.am - phi_r;
    if (err > 0.0) {
      hi = u;
    } else {
      lo = u;
    }
    double next = u - err / v.dn;
    if (!(next > lo && next < hi)) {
      next = 0.5 * (lo + hi);
    }
    const double du = next - u;
    u = next;
    if (std::abs(du) <= 1e-9 * (1.0 + k)) {
      // Quadratic convergence: one more step reaches the round-off floor of am itself.
      const JacobiValues w = jacobi_elliptic(u, m);
      return 2.0 * n * k + (u - (w.am - phi_r) / w.dn);
    }
  }
  throw std::runtime_error("elliptic_f: Newton on am(u) = phi did not converge");
}

}  // namespace qvsim::physics::testing
