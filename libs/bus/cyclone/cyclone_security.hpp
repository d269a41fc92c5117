#pragma once
// DDS Security on a Cyclone DDS 0.10 domain: the <Security> element of the domain configuration,
// with the three builtin plugins by full path and the keystore's files (bus/security.hpp;
// recipe measured in dds_notes.md §7).
//
// Debian ships the plugins in a libddsc0debian/ subfolder of the library directory, off the
// loader's search path, so they are looked up next to the loaded libddsc: DIR/libddsc0debian/
// first, then DIR itself.
//
// Cyclone configures security per domain, and a process has one domain object per id
// (cyclone_backend.cpp): all Buses of one process on one domain id must then use the same
// identity (or none); a second one is refused with "domain N is already in use in this process
// with another configuration".
#include <string>

#include "bus/bus_config.hpp"

namespace qvsim::bus {

/// A configuration fragment "<CycloneDDS><Domain Id="any"><Security>...</Security></Domain>
/// </CycloneDDS>" for config.security (Cyclone merges the fragments of a configuration string), ""
/// without it. Throws BusError naming a missing keystore file or plugin library.
std::string cyclone_security_config(const BusConfig& config);

}  // namespace qvsim::bus
