#pragma once
// In-process plumbing for the service tests: buses (the inproc backend unless a test asks for
// DDS), a quiet logger, a small scenario, and a recorder of what crosses the bus.
#include <mutex>
#include <vector>

#include <spdlog/logger.h>
#include <spdlog/sinks/null_sink.h>

#include "../support/test_bus.hpp"
#include "bus/bus.hpp"
#include "common/run_events.hpp"
#include "core/sim_scenario.hpp"

namespace qvsim::services::testing {

using qvsim::testing::stamp;
/// A DDS backend creates a participant: such a test runs in a network namespace (loopback only).
inline bus::Bus make_bus(std::uint32_t domain, const std::string& service, bool lockstep,
                         bus::BackendKind backend = bus::BackendKind::inproc) {
  return qvsim::testing::make_test_bus(domain, service, lockstep, backend);
}

/// Warnings and errors still show; info chatter does not.
inline std::shared_ptr<spdlog::logger> quiet_logger(const std::string& name) {
  auto log = std::make_shared<spdlog::logger>(name, std::make_shared<spdlog::sinks::null_sink_mt>());
  return log;
}

/// A smallsat with three orthogonal wheels, lockstep at h = 0.01 s, control at 10 Hz.
inline core::SimScenario small_scenario(double duration_s) {
  core::SimScenario s;
  s.duration_s = duration_s;
  s.dynamics.tick_s = 0.01;
  s.dynamics.lockstep = true;
  s.dynamics.lockstep_timeout_s = 5.0;
  s.spacecraft.inertia_B = Eigen::Vector3d(10, 12, 8).asDiagonal();
  for (int i = 0; i < 3; ++i) {
    s.spacecraft.wheels.push_back(core::WheelConfig{Eigen::Vector3d::Unit(i), 0.05, 1.0});
  }
  s.initial.omega_BN_B = Eigen::Vector3d(0.05, -0.04, 0.03);
  s.initial.wheel_momenta_N_m_s = Eigen::Vector3d::Zero();
  s.controller.period_s = 0.1;
  s.estimator.output_period_s = 0.1;
  return s;
}

/// Every sample of topic T, recorded from the delivering thread (callback mode: no queue limit).
template <class T>
class Recorder final {
 public:
  explicit Recorder(const bus::Bus& bus)
      : reader_(bus.reader<T>(bus::ReaderOptions<T>{.on_sample = [this](const T& s) {
                                                      const std::lock_guard lock(mutex_);
                                                      samples_.push_back(s);
                                                    }})) {}

  std::vector<T> samples() const {
    const std::lock_guard lock(mutex_);
    return samples_;
  }
  bus::ReaderStats stats() const { return reader_.stats(); }

 private:
  mutable std::mutex mutex_;
  std::vector<T> samples_;
  bus::Reader<T> reader_;  // last: destroyed first, so no callback outlives the vector
};

inline bool has_event(const std::vector<messages::Event>& events, messages::EventKind kind, EventCode code) {
  for (const auto& e : events) {
    if (e.kind == kind && e.code == static_cast<std::uint32_t>(code)) {
      return true;
    }
  }
  return false;
}

}  // namespace qvsim::services::testing
