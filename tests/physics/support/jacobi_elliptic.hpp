#pragma once
// Jacobi elliptic functions and the elliptic integral of the first kind, parameter m = k² in
// [0, 1), written from Abramowitz & Stegun §16.4 / §17.6 for the analytic torque-free top. Test-only.
//
//   am(u|m) = φ with u = F(φ|m) = ∫₀^φ dθ / √(1 − m sin²θ)
//   sn = sin am,  cn = cos am,  dn = √(1 − m sn²)   (dn > 0 for m < 1)
//   K(m) = F(π/2|m) = π / (2 AGM(1, √(1 − m)))
//
// am is computed by the descending Landen (arithmetic–geometric mean) scale: a₀ = 1, b₀ = √(1−m),
// c₀ = √m, aₙ = (aₙ₋₁ + bₙ₋₁)/2, bₙ = √(aₙ₋₁ bₙ₋₁), cₙ = (aₙ₋₁ − bₙ₋₁)/2 until cₙ is negligible;
// then φ_N = 2^N a_N u and φₙ₋₁ = ½[φₙ + asin((cₙ/aₙ) sin φₙ)] down to φ₀ = am(u).
// dn is taken from √(1 − m sn²) rather than the ratio cos φ₀ / cos(φ₁ − φ₀), which is 0/0 at u = K.

namespace qvsim::physics::testing {

struct JacobiValues final {
  double sn = 0.0;
  double cn = 1.0;
  double dn = 1.0;
  double am = 0.0;  ///< amplitude φ, continuous and increasing in u
};

/// sn, cn, dn, am of (u | m); throws std::invalid_argument unless 0 ≤ m < 1.
JacobiValues jacobi_elliptic(double u, double m);

/// Complete elliptic integral of the first kind K(m) by the AGM; 0 ≤ m < 1.
double complete_elliptic_k(double m);

/// Incomplete elliptic integral F(φ|m), for any real φ, as the inverse of am (Newton on am(u) = φ,
/// with dam/du = dn > 0).
double elliptic_f(double phi, double m);

}  // namespace qvsim::physics::testing
