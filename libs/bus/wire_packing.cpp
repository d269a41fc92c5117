#include "bus/wire_packing.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace qvsim::bus::wire {

void put_row_major(const Eigen::MatrixXd& m, double* out) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      out[r * m.cols() + c] = m(r, c);
    }
  }
}

Eigen::MatrixXd square_from_row_major(const double* in, std::size_t length) {
  const auto n = static_cast<Eigen::Index>(std::llround(std::sqrt(static_cast<double>(length))));
  const bool square = length > 0 && static_cast<std::size_t>(n * n) == length;
  const Eigen::Index rows = square ? n : 1;
  const Eigen::Index cols = square ? n : static_cast<Eigen::Index>(length);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) {
      m(r, c) = in[r * cols + c];
    }
  }
  return m;
}

void put_text(std::string_view s, char* out, std::size_t capacity) {
  const std::size_t n = std::min(s.size(), capacity);
  std::memcpy(out, s.data(), n);
  out[n] = '\0';
}

}  // namespace qvsim::bus::wire
