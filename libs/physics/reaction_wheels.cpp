#include "physics/reaction_wheels.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace qvsim::physics {

ReactionWheels::ReactionWheels(std::vector<ReactionWheel> wheels, const Eigen::VectorXd& momenta_N_m_s)
    : wheels_(std::move(wheels)), spin_axes_B_(3, static_cast<Eigen::Index>(wheels_.size())), h_(momenta_N_m_s) {
  if (h_.size() != static_cast<Eigen::Index>(wheels_.size())) {
    throw std::invalid_argument("ReactionWheels: expected one momentum per wheel");
  }
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    spin_axes_B_.col(static_cast<Eigen::Index>(i)) = wheels_[i].spin_axis_B;
  }
}

ReactionWheels::Step ReactionWheels::feasible(const Eigen::VectorXd& commanded_N_m, double dt_s) const {
  Step step;
  step.torques_N_m = commanded_N_m;
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    const auto w = static_cast<Eigen::Index>(i);
    const ReactionWheel& wheel = wheels_[i];
    double tau = std::clamp(commanded_N_m[w], -wheel.max_torque_N_m, wheel.max_torque_N_m);
    if (tau != commanded_N_m[w]) {
      ++step.torque_limited;
    }
    const double lo = (-wheel.max_momentum_N_m_s - h_[w]) / dt_s;
    const double hi = (wheel.max_momentum_N_m_s - h_[w]) / dt_s;
    if (tau > hi || tau < lo) {
      tau = std::clamp(tau, std::min(lo, 0.0), std::max(hi, 0.0));
      ++step.momentum_limited;
    }
    step.torques_N_m[w] = tau;
  }
  return step;
}

void ReactionWheels::advance(const Eigen::VectorXd& torques_N_m, double dt_s) {
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    const auto w = static_cast<Eigen::Index>(i);
    const double limit = wheels_[i].max_momentum_N_m_s;
    h_[w] = std::clamp(h_[w] + torques_N_m[w] * dt_s, -limit, limit);
  }
}

}  // namespace qvsim::physics
