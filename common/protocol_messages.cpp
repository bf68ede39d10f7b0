#include "common/protocol_messages.h"

#include <cmath>

#include "common/scenario.h"

namespace herding::core {

std::optional<std::size_t> agentSlot(const std::string& id, int defender_count) {
  if (id == kAttackerId) return 0;
  if (id.size() < 2 || id.size() > 7 || id[0] != 'd' || id[1] == '0') return std::nullopt;
  int value = 0;
  for (std::size_t i = 1; i < id.size(); ++i) {
    if (id[i] < '0' || id[i] > '9') return std::nullopt;
    value = value * 10 + (id[i] - '0');
  }
  if (value < 1 || value > defender_count) return std::nullopt;
  return static_cast<std::size_t>(value);
}

std::string slotId(std::size_t slot) {
  return slot == 0 ? std::string(kAttackerId) : defenderId(static_cast<int>(slot) - 1);
}

namespace {
void describeAgent(const AgentState& a, std::size_t slot, std::uint64_t owner, AgentStatus& out) {
  if (out.id.empty()) out.id = slotId(slot);
  out.role = slot == 0 ? AgentRole::kAttacker : AgentRole::kDefender;
  out.position = a.position;
  out.velocity = a.velocity;
  out.alive = a.alive;
  out.owner = owner;
}
}  // namespace

void describeWorldState(const WorldState& state, std::uint64_t run_id, RunPhase phase, std::int32_t outcome,
                        const std::vector<std::uint64_t>& owners, WorldStateMessage& out) {
  out.run_id = run_id;
  out.step = state.step;
  out.time = state.time;
  out.phase = phase;
  out.outcome = outcome;
  out.agents.resize(1 + state.defenders.size());
  const auto owner = [&](std::size_t slot) { return slot < owners.size() ? owners[slot] : 0; };
  describeAgent(state.attacker, 0, owner(0), out.agents[0]);
  for (std::size_t j = 0; j < state.defenders.size(); ++j) {
    describeAgent(state.defenders[j], j + 1, owner(j + 1), out.agents[j + 1]);
  }
}

bool readWorldState(const WorldStateMessage& message, int defender_count, WorldState& out, std::string& why) {
  const std::vector<AgentStatus>& agents = message.agents;
  if (agents.size() != static_cast<std::size_t>(defender_count) + 1) {
    why = "world state with " + std::to_string(agents.size()) + " agents, expected " +
          std::to_string(defender_count + 1);
    return false;
  }
  if (!std::isfinite(message.time) || message.step < 0) {
    why = "world state with a bad step or time";
    return false;
  }
  out.step = message.step;
  out.time = message.time;
  out.defenders.resize(static_cast<std::size_t>(defender_count));
  for (std::size_t slot = 0; slot < agents.size(); ++slot) {
    const AgentStatus& in = agents[slot];
    if (in.id != slotId(slot)) {
      why = "world state agent " + std::to_string(slot) + " is '" + in.id + "', expected " + slotId(slot);
      return false;
    }
    AgentState& a = slot == 0 ? out.attacker : out.defenders[slot - 1];
    a.position = in.position;
    a.velocity = in.velocity;
    a.alive = in.alive;
    if (!isFinite(a.position) || !isFinite(a.velocity)) {
      why = "world state with non-finite numbers for " + slotId(slot);
      return false;
    }
  }
  return true;
}

}  // namespace herding::core
