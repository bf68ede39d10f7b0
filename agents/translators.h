#pragma once
// Conversions between the wire messages of idl/herding.idl and the core's plain structs, with the
// checks that keep a malformed or hostile message out of the core.
#include <cstdint>
#include <string>
#include <vector>

#include "common/scenario.h"
#include "common/world.h"
#include "herding.h"

namespace herding::dds {

// The scenario as published by the world: its canonical YAML (core::toYaml).
void describeScenario(const core::Scenario& scenario, std::uint64_t run_id,
                      msg::ScenarioDescription& out);
// Parses and validates it with the one loader; throws core::ScenarioError.
core::Scenario scenarioFromMessage(const msg::ScenarioDescription& message);

struct StateExtras {
  std::uint64_t run_id = 0;
  msg::RunPhase phase = msg::PHASE_RUNNING;
  std::int32_t outcome = -1;
  const std::vector<std::uint64_t>* owners = nullptr;  // per agent, attacker first
};

// Fills `out` in place (its buffers are reused from step to step).
void fillStateMessage(const core::WorldState& state, const StateExtras& extras, msg::WorldState& out);

// The world state of a message for a scenario with `defender_count` defenders. False, with the
// reason, if it does not fit: wrong agent count or ids, non-finite numbers.
bool stateFromMessage(const msg::WorldState& message, int defender_count, core::WorldState& out,
                      std::string& why);

// The agent's index for an id: -1 for the attacker, 0..N-1 for d1..dN; -2 if not an id of the
// scenario.
int agentIndex(const std::string& id, int defender_count);

}  // namespace herding::dds
