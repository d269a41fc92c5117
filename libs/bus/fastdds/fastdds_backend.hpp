#pragma once
// The Fast DDS 2.9 backend (DDS-layer API). Vendor-free header: the vendor and generated types
// stay in fastdds_backend.cpp and fastdds_conversions.{hpp,cpp}. See docs/dds.md for the
// participant (UDPv4 only, whitelisted interfaces, no data sharing) and the interop settings.
#include <memory>

#include "bus/backend.hpp"

namespace qvsim::bus {

/// Throws BusError if the participant cannot be created.
std::shared_ptr<detail::Backend> make_fastdds_backend(const BusConfig& config);

}  // namespace qvsim::bus
