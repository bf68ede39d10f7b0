#include "common/world.h"

namespace herding::core {

WorldState initialState(const Scenario& scenario) {
  WorldState state;
  state.attacker.position = scenario.attacker.position;
  for (const Vec2& p : scenario.defenders.positions) {
    AgentState defender;
    defender.position = p;
    state.defenders.push_back(defender);
  }
  return state;
}

// Eq. (constraints).
Vec2 clampSpeed(const Vec2& v, double max_speed) {
  const double speed = v.norm();
  return speed > max_speed ? Vec2(v * (max_speed / speed)) : v;
}

namespace {
// Eqs. (attackDyn1), (defendDyn1): r += v dt.
bool applyCommand(AgentState& agent, const Vec2& command, double max_speed, double dt) {
  const bool valid = isFinite(command);
  agent.velocity = (valid && agent.alive) ? clampSpeed(command, max_speed) : Vec2::Zero();
  agent.position += agent.velocity * dt;
  return valid;
}
}  // namespace

int advanceWorld(WorldState& state, const StepCommands& commands, const Scenario& scenario) {
  int rejected = 0;
  rejected += applyCommand(state.attacker, commands.attacker, scenario.attacker.max_speed,
                           scenario.dt) ? 0 : 1;
  for (std::size_t j = 0; j < state.defenders.size(); ++j) {
    const Vec2 command = j < commands.defenders.size() ? commands.defenders[j] : Vec2::Zero();
    rejected += applyCommand(state.defenders[j], command, scenario.defenders.max_speed,
                             scenario.dt) ? 0 : 1;
  }
  ++state.step;
  // Time from the step count, not by accumulation, so every process agrees to the last bit.
  state.time = static_cast<double>(state.step) * scenario.dt;
  return rejected;
}

void observeForDefender(const WorldState& state, DefenderObservation& observation) {
  observation.time = state.time;
  observation.attacker_position = state.attacker.position;
  observation.attacker_velocity = state.attacker.velocity;
  const std::size_t n = state.defenders.size();
  observation.defender_positions.resize(n);
  observation.defender_alive.resize(n);
  observation.live_rank.resize(n);
  observation.live_count = 0;
  for (std::size_t j = 0; j < n; ++j) {
    observation.defender_positions[j] = state.defenders[j].position;
    observation.defender_alive[j] = state.defenders[j].alive;
    observation.live_rank[j] = state.defenders[j].alive ? ++observation.live_count : 0;
  }
}

void defenderPositions(const WorldState& state, std::vector<Vec2>& positions) {
  positions.clear();
  for (const AgentState& d : state.defenders) {
    if (d.alive) positions.push_back(d.position);
  }
}

}  // namespace herding::core
