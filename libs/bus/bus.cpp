#include "bus/bus.hpp"

#include <utility>

#include "bus/cyclone/cyclone_backend.hpp"
#include "bus/discovery_ports.hpp"
#include "bus/fastdds/fastdds_backend.hpp"
#include "bus/inproc/inproc_backend.hpp"

namespace qvsim::bus {
namespace {

QosProfile load_qos(const BusConfig& config) {
  return config.qos_file.empty() ? QosProfile::built_in(config.qos_set)
                                 : QosProfile::load_file(config.qos_file, config.qos_set);
}

std::shared_ptr<detail::Backend> make_backend(const BusConfig& config) {
  switch (config.backend) {
    case BackendKind::fastdds:
      return make_fastdds_backend(config);
    case BackendKind::cyclone:
      return make_cyclone_backend(config);
    case BackendKind::inproc:
      break;
  }
  return make_inproc_backend(config);
}

}  // namespace

Bus::Bus(BusConfig config) : config_(std::move(config)) {
  validate(config_);
  if (config_.backend != BackendKind::inproc) {
    require_local_interfaces(config_);
    require_multicast_ports_free(config_);
  }
  qos_ = load_qos(config_);
  backend_ = make_backend(config_);
}

}  // namespace qvsim::bus
