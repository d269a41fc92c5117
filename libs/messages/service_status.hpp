#pragma once
// qvsim/status: every service's heartbeat (idl/qvsim.idl, ServiceStatus).
#include <cstdint>

#include "messages/header.hpp"

namespace qvsim::messages {

/// On the wire a plain number (IDL unsigned long), so an unknown value reaches validate().
enum class ServiceMode : std::uint32_t { starting = 0, running = 1, degraded = 2, safe = 3, stopping = 4, failed = 5 };

/// Whether the number is one of the enumerators.
bool is_known(ServiceMode mode);
/// "starting", "running", ...; nullptr for a value that is not known.
const char* mode_name(ServiceMode mode);

struct ServiceStatus final {
  Header header;
  ServiceMode mode = ServiceMode::starting;
  std::uint64_t heartbeat = 0;  ///< increments with every status sample
  std::uint64_t ticks = 0;      ///< ticks processed
  std::uint64_t samples_published = 0;
  std::uint64_t samples_received = 0;  ///< valid samples taken from the bus
  std::uint64_t samples_rejected = 0;  ///< invalid samples the bus refused
  std::uint64_t deadlines_missed = 0;
  double tick_jitter_rms_s = 0.0;  ///< RMS of (actual − scheduled) tick start (s)
  double tick_jitter_max_s = 0.0;  ///< largest |actual − scheduled| (s)
};

/// Header; a known mode (unknown_code); jitters finite and in [0, max_jitter_s]; RMS ≤ max
/// (inconsistent otherwise: an RMS never exceeds the largest magnitude it averages).
Verdict validate(const ServiceStatus& s, const ValidationLimits& limits = {});

}  // namespace qvsim::messages
