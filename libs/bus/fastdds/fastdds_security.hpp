#pragma once
// DDS Security on a Fast DDS 2.9 participant: the builtin plugins (PKI-DH authentication,
// Access-Permissions, AES-GCM-GMAC) configured by dds.sec.* participant properties pointing at
// the keystore's files (bus/security.hpp; recipe measured in dds_notes.md §7).
#include "bus/bus_config.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}

namespace qvsim::bus::fastdds {

/// Adds the security properties of config.security to `qos`; nothing without it. Throws BusError
/// naming a missing keystore file (Fast DDS itself reports only "initialization error").
void apply_security(const BusConfig& config, eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace qvsim::bus::fastdds
