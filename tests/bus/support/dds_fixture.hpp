#pragma once
// Shared by the DDS tests: a loopback-only BusConfig for a backend and a domain id, and bounded
// waits. Each test uses its own domain id, so tests running in parallel never meet:
//   dds_interop_test 10–41, dds_backend_test 42–47, dds_qos_test 50–65,
//   dds_rejection_test 70–85, network_rule_test 89–99, dds_security_test 100–109, discovery_ports_test 86–88,
//   dds_discovery_test 110–114, cdr_codec/raw_reader 210–215 (in-process tests use ids too, with
//   no network). System tests: tests/system/*.cpp name theirs (140–199, 225–228).
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "bus/bus.hpp"

namespace qvsim::bus::testing {

inline constexpr std::chrono::seconds kMatchTimeout{10};

inline BusConfig dds_config(BackendKind backend, std::uint32_t domain, std::string service) {
  BusConfig config;
  config.backend = backend;
  config.domain_id = domain;
  config.service = std::move(service);
  return config;  // interfaces: the loopback default
}

/// Writes `sample` every 20 ms until the reader holds at least one sample or the timeout passes
/// (a best-effort sample sent while discovery is still settling may be dropped), then returns
/// everything the reader took.
template <class T>
std::vector<T> send_until_received(Writer<T>& writer, Reader<T>& reader, const T& sample,
                                   std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::vector<T> got;
  while (got.empty() && std::chrono::steady_clock::now() < deadline) {
    writer.write_raw(sample);
    if (reader.wait(std::chrono::milliseconds(20))) {
      got = reader.take();
    }
  }
  return got;
}

/// Collects samples until `count` arrived or the timeout passed.
template <class T>
std::vector<T> collect(Reader<T>& reader, std::size_t count, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::vector<T> got;
  while (got.size() < count && std::chrono::steady_clock::now() < deadline) {
    if (reader.wait(std::chrono::milliseconds(20))) {
      for (T& s : reader.take()) {
        got.push_back(std::move(s));
      }
    }
  }
  return got;
}

}  // namespace qvsim::bus::testing
