#pragma once
// Test samples for every topic: a valid sample with every field set to a distinct, non-default
// value (so a field lost or swapped in a conversion shows), an exact field-by-field comparison,
// and per topic a list of invalid samples with the reason the validator must give.
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bus/topics.hpp"

namespace qvsim::bus::testing {

using AllTopicTypes = ::testing::Types<messages::TruthState, messages::VectorMeasurement, messages::GyroMeasurement,
                                       messages::ActuatorCommand, messages::AttitudeEstimate, messages::ServiceStatus,
                                       messages::Event, messages::FaultCommand>;

/// A valid sample; different seeds give different values in every field.
template <class T>
T valid_sample(std::uint64_t seed);

/// Exact equality of every field (bitwise for doubles); the failure message names the fields.
::testing::AssertionResult same(const messages::TruthState& a, const messages::TruthState& b);
::testing::AssertionResult same(const messages::VectorMeasurement& a, const messages::VectorMeasurement& b);
::testing::AssertionResult same(const messages::GyroMeasurement& a, const messages::GyroMeasurement& b);
::testing::AssertionResult same(const messages::ActuatorCommand& a, const messages::ActuatorCommand& b);
::testing::AssertionResult same(const messages::AttitudeEstimate& a, const messages::AttitudeEstimate& b);
::testing::AssertionResult same(const messages::ServiceStatus& a, const messages::ServiceStatus& b);
::testing::AssertionResult same(const messages::Event& a, const messages::Event& b);
::testing::AssertionResult same(const messages::FaultCommand& a, const messages::FaultCommand& b);

template <class T>
struct BadSample final {
  std::string label;
  T sample;
  messages::Reason reason;
  /// False if a DDS wire type cannot carry it unchanged (over a sequence bound): such samples
  /// are injected only on the in-process backend.
  bool fits_wire = true;
};

/// Invalid samples of the topic, each a valid sample with one defect.
template <class T>
std::vector<BadSample<T>> bad_samples();

}  // namespace qvsim::bus::testing
