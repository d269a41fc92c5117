#pragma once
// A bus for the tests (libs/bus; the inproc backend unless a test asks for DDS, whose participant
// then needs a network namespace with loopback only), and a header stamped as Writer::write would
// for samples a test sends with write_raw.
#include <chrono>
#include <cstdint>
#include <string>

#include "bus/bus.hpp"

namespace qvsim::testing {

inline bus::Bus make_test_bus(std::uint32_t domain, const std::string& service, bool lockstep,
                              bus::BackendKind backend = bus::BackendKind::inproc) {
  bus::BusConfig config;
  config.backend = backend;
  config.domain_id = domain;
  config.service = service;
  config.qos_set = lockstep ? bus::QosSet::lockstep : bus::QosSet::realtime;
  return bus::Bus(config);
}

/// A correctly stamped header for write_raw (which stamps nothing).
inline void stamp(messages::Header& h, std::uint64_t seq) {
  h.seq = seq;
  h.source = "test";
  h.wall_time_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace qvsim::testing
