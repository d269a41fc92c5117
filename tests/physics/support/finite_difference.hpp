#pragma once
// Central-difference Jacobians, the independent oracle for analytic derivatives. Test-only.
//
//   second order:  J e_i ≈ [f(x + δe_i) − f(x − δe_i)] / (2δ)                          error O(δ²)
//   fourth order:  J e_i ≈ [−f(x+2δe_i) + 8f(x+δe_i) − 8f(x−δe_i) + f(x−2δe_i)] / (12δ)  error O(δ⁴)
// Round-off (and the tolerance of any iteration inside f) enters as ~ε_f/δ, so the fourth-order
// form allows a larger δ for the same truncation error.
#include <Eigen/Core>

namespace qvsim::physics::testing {

template <class F>
Eigen::MatrixXd central_difference_jacobian(F&& f, const Eigen::VectorXd& x, double step) {
  const Eigen::Index n = x.size();
  Eigen::MatrixXd jac;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::VectorXd xp = x;
    Eigen::VectorXd xm = x;
    xp[i] += step;
    xm[i] -= step;
    const Eigen::VectorXd col = (f(xp) - f(xm)) / (2.0 * step);
    if (i == 0) {
      jac.resize(col.size(), n);
    }
    jac.col(i) = col;
  }
  return jac;
}

template <class F>
Eigen::MatrixXd central_difference_jacobian_4th(F&& f, const Eigen::VectorXd& x, double step) {
  const Eigen::Index n = x.size();
  Eigen::MatrixXd jac;
  for (Eigen::Index i = 0; i < n; ++i) {
    auto at = [&](double offset) {
      Eigen::VectorXd xi = x;
      xi[i] += offset;
      return Eigen::VectorXd(f(xi));
    };
    const Eigen::VectorXd col = (-at(2.0 * step) + 8.0 * at(step) - 8.0 * at(-step) + at(-2.0 * step)) / (12.0 * step);
    if (i == 0) {
      jac.resize(col.size(), n);
    }
    jac.col(i) = col;
  }
  return jac;
}

}  // namespace qvsim::physics::testing
