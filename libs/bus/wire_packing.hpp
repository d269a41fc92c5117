#pragma once
// Vendor-free helpers both DDS backends' conversions share, so they flatten the domain types
// identically: vectors and quaternions to fixed arrays ([x, y, z, w] for quaternions), matrices
// row-major, texts cut at the wire bound.
#include <cstddef>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "physics/quaternion.hpp"

namespace qvsim::bus::wire {

inline void put(const Eigen::Vector3d& v, double* out) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}
inline void put(const physics::Quat& q, double* out) {
  out[0] = q.x();
  out[1] = q.y();
  out[2] = q.z();
  out[3] = q.w();
}
inline Eigen::Vector3d vector3(const double* in) { return {in[0], in[1], in[2]}; }
inline physics::Quat quat(const double* in) { return physics::quat_from_xyzw(in[0], in[1], in[2], in[3]); }

/// Row-major copy of m into out[0 .. rows·cols).
void put_row_major(const Eigen::MatrixXd& m, double* out);

/// The n × n matrix of a row-major sequence of length n². A length that is not a square (or 0)
/// gives a 1 × length matrix, which the validator rejects as bad_size: the sample is counted,
/// not silently reshaped.
Eigen::MatrixXd square_from_row_major(const double* in, std::size_t length);

/// Copies s into a char array of capacity + 1 bytes, cut at capacity characters (or at an
/// embedded NUL, as a C string would be), NUL-terminated.
void put_text(std::string_view s, char* out, std::size_t capacity);

}  // namespace qvsim::bus::wire
