#pragma once
// One conversion pair per topic between the domain types (libs/messages) and fastddsgen's types
// (generated from idl/qvsim.idl into the build tree). Only libs/bus/fastdds includes this.
// to_wire cuts texts at the IDL bound; from_wire is total: whatever arrives becomes a domain
// sample and the reader's validator judges it.
#include "bus/topics.hpp"
#include "qvsim.h"

namespace qvsim::bus::fastdds {

void to_wire(const messages::TruthState& in, ::qvsim::TruthState& out);
void from_wire(const ::qvsim::TruthState& in, messages::TruthState& out);

void to_wire(const messages::VectorMeasurement& in, ::qvsim::VectorMeasurement& out);
void from_wire(const ::qvsim::VectorMeasurement& in, messages::VectorMeasurement& out);

void to_wire(const messages::GyroMeasurement& in, ::qvsim::GyroMeasurement& out);
void from_wire(const ::qvsim::GyroMeasurement& in, messages::GyroMeasurement& out);

void to_wire(const messages::ActuatorCommand& in, ::qvsim::ActuatorCommand& out);
void from_wire(const ::qvsim::ActuatorCommand& in, messages::ActuatorCommand& out);

void to_wire(const messages::AttitudeEstimate& in, ::qvsim::AttitudeEstimate& out);
void from_wire(const ::qvsim::AttitudeEstimate& in, messages::AttitudeEstimate& out);

void to_wire(const messages::ServiceStatus& in, ::qvsim::ServiceStatus& out);
void from_wire(const ::qvsim::ServiceStatus& in, messages::ServiceStatus& out);

void to_wire(const messages::Event& in, ::qvsim::Event& out);
void from_wire(const ::qvsim::Event& in, messages::Event& out);

void to_wire(const messages::FaultCommand& in, ::qvsim::FaultCommand& out);
void from_wire(const ::qvsim::FaultCommand& in, messages::FaultCommand& out);

}  // namespace qvsim::bus::fastdds
