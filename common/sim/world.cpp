#include "common/sim/world.h"

#include <cmath>

#include "common/math/angles.h"

namespace herding::core {

WorldState initialState(const Scenario& scenario) {
  WorldState state;
  const auto heading = [](const DynamicsSpec& d) {
    return d.model == DynamicsModel::kUnicycle ? wrapPi(d.initial_heading) : 0.0;
  };
  for (const AttackerSpec& a : scenario.attackers) {
    AgentState attacker;
    attacker.position = a.position;
    attacker.heading = heading(scenario.attacker_dynamics);
    state.attackers.push_back(attacker);
  }
  for (const Vec2& p : scenario.defenders.positions) {
    AgentState defender;
    defender.position = p;
    defender.heading = heading(scenario.defender_dynamics);
    state.defenders.push_back(defender);
  }
  return state;
}

// Eq. (constraints).
Vec2 clampSpeed(const Vec2& v, double max_speed) {
  const double speed = v.norm();
  return speed > max_speed ? Vec2(v * (max_speed / speed)) : v;
}

double stepTime(std::int64_t step, double dt) {
  double scale = 1.0;
  for (int decimals = 0; decimals <= 9; ++decimals, scale *= 10.0) {
    const double units = std::round(dt * scale);
    // A true decimal's dt * 10^e is an integer to within its rounding (below 1e-6 for dt * 10^e
    // up to 1e9); 1/3 at nine decimals is 0.33 off.
    if (units >= 1.0 && std::abs(dt * scale - units) <= 1e-6) {
      // step * units and scale are exact integers in a double (below 2^53): one correctly rounded
      // division gives the double nearest to the decimal product.
      const double product = static_cast<double>(step) * units;
      if (std::abs(product) < 9007199254740992.0) return product / scale;
      break;
    }
  }
  return static_cast<double>(step) * dt;
}

Vec2 StepCommands::slot(std::size_t slot) const {
  if (slot < attackers.size()) return attackers[slot];
  // Defender slots follow however many attacker commands there are: callers size both.
  const std::size_t j = slot - attackers.size();
  return j < defenders.size() ? defenders[j] : Vec2::Zero();
}

void StepCommands::setSlot(std::size_t slot, const Vec2& v) {
  if (slot < attackers.size())
    attackers[slot] = v;
  else
    defenders[slot - attackers.size()] = v;
}

namespace {
Vec2 commandOf(const WorldState& state, const StepCommands& commands, std::size_t slot) {
  if (slot < state.attackers.size()) {
    return slot < commands.attackers.size() ? commands.attackers[slot] : Vec2::Zero();
  }
  const std::size_t j = slot - state.attackers.size();
  return j < commands.defenders.size() ? commands.defenders[j] : Vec2::Zero();
}

// Eqs. (attackDyn1), (defendDyn1): r += v dt.
void applyCommand(AgentState& agent, const Vec2& command, double max_speed, double dt) {
  agent.velocity = (agent.alive && isFinite(command)) ? clampSpeed(command, max_speed) : Vec2::Zero();
  agent.position += agent.velocity * dt;
}

// The other models: the command is the robot's velocity setpoint, tracked under its bounds.
void applyModel(AgentState& agent, const Vec2& command, double max_speed, const DynamicsSpec& dynamics, double dt,
                DynamicsClamps* clamps) {
  const bool applies = agent.alive && isFinite(command);
  if (dynamics.model == DynamicsModel::kUnicycle) {
    const UnicycleInput input =
        applies ? unicycleTracking(agent.heading, command, max_speed, dynamics, clamps) : UnicycleInput{};
    const Vec2 displacement = integrateUnicycle(agent.heading, input, dt);
    agent.velocity = displacement / dt;
    agent.position += displacement;
    return;
  }
  // Double integrator, exact at constant acceleration: r += v dt + a dt^2 / 2, v += a dt. Holding
  // still is braking towards zero velocity.
  const Vec2 acceleration = doubleIntegratorTracking(agent.velocity, applies ? command : Vec2::Zero(), max_speed,
                                                     dynamics, dt, applies ? clamps : nullptr);
  agent.position += agent.velocity * dt + 0.5 * dt * dt * acceleration;
  agent.velocity += acceleration * dt;
}

void moveAgent(AgentState& agent, const Vec2& command, double max_speed, const DynamicsSpec& dynamics, double dt,
               DynamicsClamps* clamps) {
  if (dynamics.isSingleIntegrator())
    applyCommand(agent, command, max_speed, dt);
  else
    applyModel(agent, command, max_speed, dynamics, dt, clamps);
}
}  // namespace

bool rejectedCommand(const WorldState& state, const StepCommands& commands, std::size_t slot) {
  return state.agent(slot).alive && !isFinite(commandOf(state, commands, slot));
}

void advanceWorld(WorldState& state, const StepCommands& commands, const Scenario& scenario, DynamicsClamps* clamps) {
  const std::size_t m = state.attackers.size();
  for (std::size_t i = 0; i < m; ++i) {
    moveAgent(state.attackers[i], commandOf(state, commands, i), scenario.attackers[i].max_speed,
              scenario.attacker_dynamics, scenario.dt, clamps);
  }
  for (std::size_t j = 0; j < state.defenders.size(); ++j) {
    moveAgent(state.defenders[j], commandOf(state, commands, m + j), scenario.defenders.max_speed,
              scenario.defender_dynamics, scenario.dt, clamps);
  }
  ++state.step;
  // Time from the step count, not by accumulation, so every process agrees to the last bit.
  state.time = stepTime(state.step, scenario.dt);
}

void observeForDefender(const WorldState& state, DefenderObservation& observation) {
  observation.time = state.time;
  const std::size_t m = state.attackers.size();
  observation.attacker_positions.resize(m);
  observation.attacker_velocities.resize(m);
  observation.attacker_alive.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    observation.attacker_positions[i] = state.attackers[i].position;
    observation.attacker_velocities[i] = state.attackers[i].velocity;
    observation.attacker_alive[i] = state.attackers[i].alive;
  }
  const std::size_t n = state.defenders.size();
  observation.defender_positions.resize(n);
  observation.defender_velocities.resize(n);
  observation.defender_alive.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    observation.defender_positions[j] = state.defenders[j].position;
    observation.defender_velocities[j] = state.defenders[j].velocity;
    observation.defender_alive[j] = state.defenders[j].alive;
  }
}

void defenderPositions(const WorldState& state, std::vector<Vec2>& positions) {
  positions.clear();
  for (const AgentState& d : state.defenders) {
    if (d.alive) positions.push_back(d.position);
  }
}

}  // namespace herding::core
