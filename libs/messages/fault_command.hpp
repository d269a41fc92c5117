#pragma once
// qvsim/fault: a fault injection request (idl/qvsim.idl, FaultCommand), from the launcher (the
// scenario's faults) or an operator (`qvsim fault`). Topic kinds are applied by the target
// service's publish-path shim (bus/fault_shim.hpp, services/common/fault_listener.hpp); process and
// network kinds by the launcher (launch/fault_supervisor.hpp). docs/services.md, "Faults".
#include <cstddef>
#include <array>
#include <chrono>
#include <cstdint>
#include <string>

#include "messages/header.hpp"

namespace qvsim::messages {

inline constexpr std::size_t kMaxTargetChars = 32;  ///< IDL string<32>
inline constexpr std::size_t kMaxTopicChars = 64;   ///< IDL string<64>

/// Longest delay a FaultCommand may ask for (a larger one is a typo, and would hold the writer's
/// samples in memory for that long).
inline constexpr double kMaxFaultDelay_s = 60.0;

/// Longest a reordered sample is held back waiting for a later one (bus::FaultShim; a lockstep
/// consumer's barrier waits this long at most, so the scenario loader bounds the outage by it).
inline constexpr std::chrono::milliseconds kReorderHold{100};

/// What the fault does, and which of FaultCommand's fields it reads:
///   topic faults, on `topic` in the publishing path of `target` (a service or "*"), for samples
///   with header.tick in [start_tick, start_tick + duration_ticks) (start_tick 0: from the first
///   sample written after the command arrives; duration_ticks 0: until cleared):
///     drop — `probability`;  delay — `delay_s` of wall clock, in [0, kMaxFaultDelay_s];
///     duplicate — `probability` (the sample is sent twice, same seq);
///     reorder — `probability` (the sample is held back behind the next one);
///   launcher faults (durations: duration_ticks × dynamics.tick_s of wall clock, like the
///   scenario's kill and pause):
///     kill — `target` service, SIGKILL; `restart_after_s` ≥ 0 (0: the restart policy decides);
///     pause — SIGSTOP for the duration;
///     loss — packet loss `probability` between the hosts of services `target` and `peer` (a
///            deployment only); partition — the host of service `target` cut off from the others;
///   clear — ends the faults of `fault_id` (0: every fault) at `target` (and `topic`, if given).
/// Every field a kind does not read is 0 or "": one meaning per field (the wire message once
/// carried the loss peer in `topic` and a probability, a delay or a restart time in one number).
enum class FaultKind : std::uint32_t {
  clear = 0,
  drop = 1,
  delay = 2,
  duplicate = 3,
  reorder = 4,
  kill = 5,
  pause = 6,
  loss = 7,
  partition = 8,
};

/// The kinds a scenario's `faults:` and `qvsim fault` may name: every kind but clear, in the order
/// of scenarios/README.md.
inline constexpr std::array kInjectableFaultKinds = {FaultKind::kill, FaultKind::pause,     FaultKind::delay,
                                                     FaultKind::drop, FaultKind::duplicate, FaultKind::reorder,
                                                     FaultKind::loss, FaultKind::partition};

/// Its name ("drop", ...), or "unknown".
const char* fault_kind_name(FaultKind kind);
/// The kind applied in a service's publishing path (drop, delay, duplicate, reorder).
bool is_topic_fault(FaultKind kind);
/// The kind applied between the hosts of a deployment (loss, partition).
bool is_network_fault(FaultKind kind);

bool is_known(FaultKind kind);

struct FaultCommand final {
  Header header;
  std::uint64_t fault_id = 0;  ///< operator-chosen, echoed in events
  std::string target;          ///< service name, or "*" for every service
  std::string topic;           ///< topic faults and clear: topic name ("" for the service itself)
  std::string peer;            ///< loss: the other service
  FaultKind kind = FaultKind::clear;
  double probability = 0.0;      ///< drop, duplicate, reorder, loss
  double delay_s = 0.0;          ///< delay
  double restart_after_s = 0.0;  ///< kill
  std::uint64_t start_tick = 0;
  std::uint64_t duration_ticks = 0;  ///< 0 = until cleared
};

/// Header; known kind (unknown_code); target 1..32, topic ≤ 64 and peer ≤ 32 printable characters
/// (bad_text); a topic fault names its topic and a loss its peer, and no other kind gives either
/// (bad_text); each number finite (non_finite), in its range for a kind that reads it and 0 for one
/// that does not (out_of_range).
Verdict validate(const FaultCommand& f, const ValidationLimits& limits = {});

}  // namespace qvsim::messages
