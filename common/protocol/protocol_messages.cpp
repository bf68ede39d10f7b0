#include "common/protocol/protocol_messages.h"

#include <cmath>

#include "common/scenario/scenario.h"

namespace herding::core {

std::optional<std::size_t> agentSlot(const std::string& id, const Scenario& scenario) { return scenario.slotOf(id); }

std::string slotId(std::size_t slot, const Scenario& scenario) { return scenario.agentId(slot); }

namespace {
void describeAgent(const Scenario& scenario, const AgentState& a, std::size_t slot, std::uint64_t owner,
                   AgentStatus& out) {
  if (out.id.empty()) out.id = scenario.agentId(slot);
  out.role = slot < scenario.attackers.size() ? AgentRole::kAttacker : AgentRole::kDefender;
  out.position = a.position;
  out.velocity = a.velocity;
  out.alive = a.alive;
  out.owner = owner;
}
}  // namespace

void describeWorldState(const Scenario& scenario, const WorldState& state, std::uint64_t run_id, RunPhase phase,
                        std::int32_t outcome, const std::vector<std::uint64_t>& owners, WorldStateMessage& out) {
  out.run_id = run_id;
  out.step = state.step;
  out.time = state.time;
  out.phase = phase;
  out.outcome = outcome;
  out.agents.resize(state.slotCount());
  for (std::size_t slot = 0; slot < state.slotCount(); ++slot) {
    describeAgent(scenario, state.agent(slot), slot, slot < owners.size() ? owners[slot] : 0, out.agents[slot]);
  }
}

bool readWorldState(const WorldStateMessage& message, const Scenario& scenario, WorldState& out, std::string& why) {
  const std::vector<AgentStatus>& agents = message.agents;
  if (agents.size() != scenario.agentCount()) {
    why = "world state with " + std::to_string(agents.size()) + " agents, expected " +
          std::to_string(scenario.agentCount());
    return false;
  }
  if (!std::isfinite(message.time) || message.step < 0) {
    why = "world state with a bad step or time";
    return false;
  }
  out.step = message.step;
  out.time = message.time;
  out.attackers.resize(scenario.attackers.size());
  out.defenders.resize(static_cast<std::size_t>(scenario.defenderCount()));
  for (std::size_t slot = 0; slot < agents.size(); ++slot) {
    const AgentStatus& in = agents[slot];
    if (in.id != scenario.agentId(slot)) {
      why = "world state agent " + std::to_string(slot) + " is '" + in.id + "', expected " + scenario.agentId(slot);
      return false;
    }
    const AgentRole role = slot < scenario.attackers.size() ? AgentRole::kAttacker : AgentRole::kDefender;
    if (in.role != role) {
      why = "world state agent " + in.id + " has the wrong role";
      return false;
    }
    AgentState& a = out.agent(slot);
    a.position = in.position;
    a.velocity = in.velocity;
    a.alive = in.alive;
    if (!isFinite(a.position) || !isFinite(a.velocity)) {
      why = "world state with non-finite numbers for " + in.id;
      return false;
    }
  }
  return true;
}

}  // namespace herding::core
