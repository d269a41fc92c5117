#include "messages/attitude_estimate.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

AttitudeEstimate good(int n = 6) {
  AttitudeEstimate e;
  e.header = {6, 100, 10.0, 1'767'225'600'000'000'000, "estimator"};
  e.q_BN = physics::normalized(physics::quat_from_xyzw(0.3, 0.1, -0.2, 0.9));
  e.omega_BN_B = {0.07, -0.09, 0.1};
  e.gyro_bias_B = {1e-4, 0.0, -1e-4};
  e.covariance = Eigen::MatrixXd::Identity(n, n) * 1e-4;
  e.covariance(0, 1) = e.covariance(1, 0) = 5e-5;  // correlation 0.5
  e.last_nis = 5.2;
  e.nis_dof = 6;
  e.updates = 10;
  e.measurements_used = 20;
  return e;
}

TEST(AttitudeEstimate, AcceptsSixAndNineStateCovariances) {
  EXPECT_TRUE(validate(good(6)).ok());
  EXPECT_TRUE(validate(good(9)).ok());
  AttitudeEstimate first = good();
  first.nis_dof = 0;
  first.last_nis = 0.0;
  first.updates = 0;
  first.measurements_used = 0;
  EXPECT_TRUE(validate(first).ok());
}

TEST(AttitudeEstimate, CorrelationOfOneIsTheLimit) {
  AttitudeEstimate e = good();
  e.covariance(2, 3) = e.covariance(3, 2) = 1e-4;  // correlation exactly 1: positive semi-definite
  EXPECT_TRUE(validate(e).ok());
  e.covariance(2, 3) = e.covariance(3, 2) = 1.01e-4;  // the 2×2 minor is negative
  EXPECT_EQ(validate(e).reason, Reason::bad_covariance);
}

TEST(AttitudeEstimate, RejectsEachDefectWithItsReasonAndField) {
  AttitudeEstimate e = good();
  e.header.seq = 0;
  EXPECT_EQ(validate(e).reason, Reason::bad_header);

  e = good();
  e.q_BN = physics::quat_from_xyzw(0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(validate(e).reason, Reason::not_unit_quaternion);

  e = good();
  e.omega_BN_B = {0.0, 0.0, 30.0};
  EXPECT_EQ(validate(e).reason, Reason::out_of_range);
  EXPECT_EQ(validate(e).field, "omega_BN_B");

  e = good();
  e.gyro_bias_B.x() = std::nan("");
  EXPECT_EQ(validate(e).reason, Reason::non_finite);
  EXPECT_EQ(validate(e).field, "gyro_bias_B");

  for (const auto& [rows, cols] : {std::pair{5, 5}, std::pair{7, 7}, std::pair{6, 9}, std::pair{1, 36}}) {
    e = good();
    e.covariance = Eigen::MatrixXd::Identity(rows, cols);
    EXPECT_EQ(validate(e).reason, Reason::bad_size) << rows << "x" << cols;
  }

  e = good();
  e.covariance(4, 4) = std::nan("");
  EXPECT_EQ(validate(e).reason, Reason::non_finite);
  EXPECT_EQ(validate(e).field, "covariance");

  e = good();
  e.covariance(0, 1) += 1e-6;  // asymmetric by 1 % of the largest entry
  EXPECT_EQ(validate(e).reason, Reason::bad_covariance);

  e = good();
  e.covariance(5, 5) = 0.0;
  EXPECT_EQ(validate(e).reason, Reason::bad_covariance);

  e = good();
  e.last_nis = -1.0;
  EXPECT_EQ(validate(e).reason, Reason::out_of_range);
  EXPECT_EQ(validate(e).field, "last_nis");

  e = good();
  e.nis_dof = 0;
  EXPECT_EQ(validate(e).reason, Reason::inconsistent);
  EXPECT_EQ(validate(e).field, "last_nis");

  e = good();
  e.measurements_used = e.updates - 1;
  EXPECT_EQ(validate(e).reason, Reason::inconsistent);
  EXPECT_EQ(validate(e).field, "measurements_used");
}

}  // namespace
}  // namespace qvsim::messages
