#include "agents/translators.h"

#include <cmath>

#include "common/scenario_loader.h"

namespace herding::dds {

void describeScenario(const core::Scenario& scenario, std::uint64_t run_id,
                      msg::ScenarioDescription& out) {
  out.run_id(run_id);
  out.name(scenario.name);
  out.yaml(core::toYaml(scenario));
  out.defender_count(static_cast<uint32_t>(scenario.defenderCount()));
}

core::Scenario scenarioFromMessage(const msg::ScenarioDescription& message) {
  return core::parseScenario(message.yaml(),
                             "scenario '" + message.name() + "' from the world");
}

namespace {
void fillAgent(const core::AgentState& a, const std::string& id, msg::AgentRole role,
               std::uint64_t owner, msg::AgentStatus& out) {
  out.id(id);
  out.role(role);
  out.position().x(a.position.x());
  out.position().y(a.position.y());
  out.velocity().x(a.velocity.x());
  out.velocity().y(a.velocity.y());
  out.alive(a.alive);
  out.owner(owner);
}

bool readAgent(const msg::AgentStatus& in, core::AgentState& out) {
  out.position = {in.position().x(), in.position().y()};
  out.velocity = {in.velocity().x(), in.velocity().y()};
  out.alive = in.alive();
  return core::isFinite(out.position) && core::isFinite(out.velocity);
}
}  // namespace

void fillStateMessage(const core::WorldState& state, const StateExtras& extras, msg::WorldState& out) {
  out.run_id(extras.run_id);
  out.step(state.step);
  out.time(state.time);
  out.phase(extras.phase);
  out.outcome(extras.outcome);
  std::vector<msg::AgentStatus>& agents = out.agents();
  agents.resize(1 + state.defenders.size());
  const auto owner = [&](std::size_t i) {
    return extras.owners && i < extras.owners->size() ? (*extras.owners)[i] : 0;
  };
  fillAgent(state.attacker, core::kAttackerId, msg::ROLE_ATTACKER, owner(0), agents[0]);
  for (std::size_t j = 0; j < state.defenders.size(); ++j) {
    fillAgent(state.defenders[j], core::defenderId(static_cast<int>(j)), msg::ROLE_DEFENDER,
              owner(j + 1), agents[j + 1]);
  }
}

bool stateFromMessage(const msg::WorldState& message, int defender_count, core::WorldState& out,
                      std::string& why) {
  const std::vector<msg::AgentStatus>& agents = message.agents();
  if (agents.size() != static_cast<std::size_t>(defender_count) + 1) {
    why = "world state with " + std::to_string(agents.size()) + " agents, expected " +
          std::to_string(defender_count + 1);
    return false;
  }
  if (!std::isfinite(message.time()) || message.step() < 0) {
    why = "world state with a bad step or time";
    return false;
  }
  out.step = message.step();
  out.time = message.time();
  out.defenders.resize(static_cast<std::size_t>(defender_count));
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const std::string expected = i == 0 ? core::kAttackerId : core::defenderId(static_cast<int>(i - 1));
    if (agents[i].id() != expected) {
      why = "world state agent " + std::to_string(i) + " is '" + agents[i].id() + "', expected " + expected;
      return false;
    }
    if (!readAgent(agents[i], i == 0 ? out.attacker : out.defenders[i - 1])) {
      why = "world state with non-finite numbers for " + expected;
      return false;
    }
  }
  return true;
}

int agentIndex(const std::string& id, int defender_count) {
  if (id == core::kAttackerId) return -1;
  if (id.size() < 2 || id[0] != 'd' || id[1] == '0') return -2;
  int value = 0;
  for (std::size_t i = 1; i < id.size(); ++i) {
    if (id[i] < '0' || id[i] > '9' || value > 100000) return -2;
    value = value * 10 + (id[i] - '0');
  }
  return value >= 1 && value <= defender_count ? value - 1 : -2;
}

}  // namespace herding::dds
