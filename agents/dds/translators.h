#pragma once
// Conversions between the generated wire types of idl/herding.idl and the core's plain messages
// (common/protocol/protocol_messages.h): field for field, nothing decided here. What a message must satisfy
// is checked by the protocol state machines that read it.
#include "common/protocol/protocol_messages.h"
#include "common/scenario/scenario.h"
#include "herding.h"

namespace herding::dds {

void toWire(const core::ScenarioAnnouncement& in, msg::ScenarioDescription& out);
void fromWire(const msg::ScenarioDescription& in, core::ScenarioAnnouncement& out);

// Both reuse `out`'s buffers from step to step.
void toWire(const core::WorldStateMessage& in, msg::WorldState& out);
void fromWire(const msg::WorldState& in, core::WorldStateMessage& out);

void toWire(const core::CommandMessage& in, msg::Command& out);
void fromWire(const msg::Command& in, core::CommandMessage& out);

void toWire(const core::DiagnosticsMessage& in, msg::Diagnostics& out);
void fromWire(const msg::Diagnostics& in, core::DiagnosticsMessage& out);

// The scenario a world published, parsed and validated by the one loader; throws
// core::ScenarioError naming the world's scenario as the origin.
core::Scenario scenarioFromWire(const msg::ScenarioDescription& message);

}  // namespace herding::dds
