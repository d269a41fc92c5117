#include "bus/fastdds/fastdds_security.hpp"

#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "bus/security.hpp"

namespace qvsim::bus::fastdds {

void apply_security(const BusConfig& config, eprosima::fastdds::dds::DomainParticipantQos& qos) {
  if (!config.security) {
    return;
  }
  const SecurityFiles files = security_files(config);
  const auto uri = [](const std::filesystem::path& p) { return "file://" + p.string(); };
  auto& properties = qos.properties().properties();
  const auto set = [&properties](std::string name, std::string value) {
    properties.emplace_back(std::move(name), std::move(value));
  };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files.identity_ca));
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files.certificate));
  set("dds.sec.auth.builtin.PKI-DH.private_key", uri(files.private_key));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(files.identity_ca));
  set("dds.sec.access.builtin.Access-Permissions.governance", uri(files.governance));
  set("dds.sec.access.builtin.Access-Permissions.permissions", uri(files.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace qvsim::bus::fastdds
