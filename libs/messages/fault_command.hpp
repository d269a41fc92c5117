#pragma once
// qvsim/fault: an operator's fault injection request (idl/qvsim.idl, FaultCommand). Only the
// message is defined here; the fault shim that applies it comes later.
#include <cstddef>
#include <cstdint>
#include <string>

#include "messages/header.hpp"

namespace qvsim::messages {

inline constexpr std::size_t kMaxTargetChars = 32;  ///< IDL string<32>
inline constexpr std::size_t kMaxTopicChars = 64;   ///< IDL string<64>

/// What the fault does; `magnitude` means: drop — probability in [0, 1]; delay — seconds ≥ 0;
/// corrupt — probability in [0, 1]; bias — an additive offset in the topic's units; clear,
/// freeze, stop — unused (any finite value).
enum class FaultKind : std::uint32_t { clear = 0, drop = 1, delay = 2, corrupt = 3, freeze = 4, bias = 5, stop = 6 };

bool is_known(FaultKind kind);

struct FaultCommand final {
  Header header;
  std::uint64_t fault_id = 0;  ///< operator-chosen, echoed in events
  std::string target;          ///< service name, or "*" for every service
  std::string topic;           ///< topic name, or "" for the service itself
  FaultKind kind = FaultKind::clear;
  double magnitude = 0.0;
  std::uint64_t start_tick = 0;
  std::uint64_t duration_ticks = 0;  ///< 0 = until cleared
};

/// Header; known kind (unknown_code); target 1..32 and topic ≤ 64 printable characters
/// (bad_text); finite magnitude in the kind's range (non_finite / out_of_range).
Verdict validate(const FaultCommand& f, const ValidationLimits& limits = {});

}  // namespace qvsim::messages
