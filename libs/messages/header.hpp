#pragma once
// The header every topic sample starts with (idl/qvsim.idl, struct Header).
#include <cstddef>
#include <cstdint>
#include <string>

#include "messages/validation.hpp"

namespace qvsim::messages {

/// Longest `source` the wire type holds (IDL string<32>).
inline constexpr std::size_t kMaxSourceChars = 32;

struct Header final {
  std::uint64_t seq = 0;          ///< per writer, from 1; 0 is never valid
  std::uint64_t tick = 0;         ///< simulation tick the sample belongs to
  double sim_time_s = 0.0;        ///< simulation time of the sample (s), ≥ 0
  std::int64_t wall_time_ns = 0;  ///< wall clock at publication, ns since the Unix epoch (UTC)
  std::string source;             ///< writing service, 1..32 printable characters
};

/// bad_header: seq 0 or a bad source; bad_timestamp: sim time outside [0, max_sim_time_s] or
/// non-finite, wall clock outside [min_wall_time_ns, max_wall_time_ns] (0 = never stamped).
Verdict validate(const Header& header, const ValidationLimits& limits);

}  // namespace qvsim::messages
