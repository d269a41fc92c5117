#pragma once
// The Cyclone DDS 0.10 backend (C API). Vendor-free header: the vendor and generated types stay
// in cyclone_backend.cpp and cyclone_conversions.{hpp,cpp}. See docs/dds.md for the domain
// configuration (interfaces by address, explicit config string) and the interop settings.
#include <memory>
#include <string>

#include "bus/backend.hpp"

namespace qvsim::bus {

/// Throws BusError if the domain or participant cannot be created.
std::shared_ptr<detail::Backend> make_cyclone_backend(const BusConfig& config);

/// The XML configuration the backend gives dds_create_domain for this config.
std::string cyclone_domain_config(const BusConfig& config);

}  // namespace qvsim::bus
