#include "bus/wire_packing.hpp"

#include <array>
#include <string>

#include <gtest/gtest.h>

namespace qvsim::bus::wire {
namespace {

TEST(WirePacking, QuaternionIsScalarLast) {
  std::array<double, 4> out{};
  put(physics::quat_from_xyzw(0.1, 0.2, 0.3, 0.9), out.data());
  EXPECT_EQ(out, (std::array<double, 4>{0.1, 0.2, 0.3, 0.9}));
  const physics::Quat q = quat(out.data());
  EXPECT_EQ(q.x(), 0.1);
  EXPECT_EQ(q.w(), 0.9);
}

TEST(WirePacking, MatricesTravelRowMajor) {
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  std::array<double, 6> out{};
  put_row_major(m, out.data());
  EXPECT_EQ(out, (std::array<double, 6>{1, 2, 3, 4, 5, 6}));
  const std::array<double, 4> square = {1, 2, 3, 4};
  const Eigen::MatrixXd back = square_from_row_major(square.data(), 4);
  ASSERT_EQ(back.rows(), 2);
  EXPECT_EQ(back(0, 1), 2.0);
  EXPECT_EQ(back(1, 0), 3.0);
}

TEST(WirePacking, ANonSquareLengthStaysVisible) {
  const std::array<double, 5> five = {1, 2, 3, 4, 5};
  const Eigen::MatrixXd m = square_from_row_major(five.data(), 5);
  EXPECT_EQ(m.rows(), 1);
  EXPECT_EQ(m.cols(), 5);
  EXPECT_EQ(m(0, 4), 5.0);
  EXPECT_EQ(square_from_row_major(nullptr, 0).size(), 0);
}

TEST(WirePacking, TextIsCutAtTheBoundAndTerminated) {
  char out[5];
  put_text("abcdefg", out, 4);
  EXPECT_EQ(std::string(out), "abcd");
  put_text("ab", out, 4);
  EXPECT_EQ(std::string(out), "ab");
  put_text(std::string("a\0b", 3), out, 4);
  EXPECT_EQ(std::string(out), "a");  // as a C string reads it
}

}  // namespace
}  // namespace qvsim::bus::wire
