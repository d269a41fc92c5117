#pragma once
// One conversion pair per topic between the domain types (libs/messages) and Cyclone idlc's C
// structs (generated from idl/qvsim.idl into the build tree). Only libs/bus/cyclone includes
// this. to_wire cuts texts at the IDL bound; where the wire type has a sequence, `out` points
// into `scratch`, which must outlive the write. from_wire is total: whatever arrives becomes a
// domain sample and the reader's validator judges it.
#include <vector>

#include "bus/topics.hpp"
#include "qvsim.h"

namespace qvsim::bus::cyclone {

void to_wire(const messages::TruthState& in, qvsim_TruthState& out);
void from_wire(const qvsim_TruthState& in, messages::TruthState& out);

void to_wire(const messages::VectorMeasurement& in, qvsim_VectorMeasurement& out);
void from_wire(const qvsim_VectorMeasurement& in, messages::VectorMeasurement& out);

void to_wire(const messages::GyroMeasurement& in, qvsim_GyroMeasurement& out);
void from_wire(const qvsim_GyroMeasurement& in, messages::GyroMeasurement& out);

void to_wire(const messages::ActuatorCommand& in, qvsim_ActuatorCommand& out, std::vector<double>& scratch);
void from_wire(const qvsim_ActuatorCommand& in, messages::ActuatorCommand& out);

void to_wire(const messages::AttitudeEstimate& in, qvsim_AttitudeEstimate& out, std::vector<double>& scratch);
void from_wire(const qvsim_AttitudeEstimate& in, messages::AttitudeEstimate& out);

void to_wire(const messages::ServiceStatus& in, qvsim_ServiceStatus& out);
void from_wire(const qvsim_ServiceStatus& in, messages::ServiceStatus& out);

void to_wire(const messages::Event& in, qvsim_Event& out);
void from_wire(const qvsim_Event& in, messages::Event& out);

void to_wire(const messages::FaultCommand& in, qvsim_FaultCommand& out);
void from_wire(const qvsim_FaultCommand& in, messages::FaultCommand& out);

}  // namespace qvsim::bus::cyclone
