#pragma once
// The world's state and its integration: Eqs. (attackDyn1), (defendDyn1) with the speed bounds of
// Eq. (constraints), as explicit Euler steps.
#include <cstdint>
#include <vector>

#include "common/herding/defender_controller.h"
#include "common/math/types.h"
#include "common/scenario/scenario.h"
#include "common/sim/agent_dynamics.h"

namespace herding::core {

struct AgentState {
  Vec2 position{0.0, 0.0};
  // The velocity applied over the last step (zero at t = 0): the displacement over dt; for a
  // double integrator its velocity at the state's time (the model's state).
  Vec2 velocity{0.0, 0.0};
  double heading = 0.0;  // unicycles: theta, in [-pi, pi); 0 for the other models
  bool alive = true;
};

struct WorldState {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<AgentState> attackers;  // in the scenario's order
  std::vector<AgentState> defenders;  // d1..dN

  // By slot (Scenario::agentId): the attackers, then the defenders.
  std::size_t slotCount() const { return attackers.size() + defenders.size(); }
  AgentState& agent(std::size_t slot) {
    return slot < attackers.size() ? attackers[slot] : defenders[slot - attackers.size()];
  }
  const AgentState& agent(std::size_t slot) const {
    return slot < attackers.size() ? attackers[slot] : defenders[slot - attackers.size()];
  }
};

// The commands for one step, as the agents asked for them, in the state's slot order.
struct StepCommands {
  std::vector<Vec2> attackers;
  std::vector<Vec2> defenders;

  // Slot `slot`'s command; a missing one holds still.
  Vec2 slot(std::size_t slot) const;
  void setSlot(std::size_t slot, const Vec2& v);
};

WorldState initialState(const Scenario& scenario);

// Eq. (constraints): scales v down to max_speed if it is faster.
Vec2 clampSpeed(const Vec2& v, double max_speed);

// The simulated time of `step`: step * dt without the drift of a binary dt (16270 steps of 0.01 s
// are 162.7 s, not 162.70000000000002). A dt of at most 9 decimals m / 10^e gives the double nearest
// to step * m / 10^e; any other dt gives step * dt.
double stepTime(std::int64_t step, double dt);

// Applies one step: each command is clamped to its agent's max speed; a non-finite command is
// rejected and that agent holds still (a single integrator stops, a unicycle's inputs are zero, a
// double integrator brakes at its bound), and so do dead agents. Kinds with other dynamics track
// their command under the model's bounds (agent_dynamics.h), each bounding counted in `clamps`.
void advanceWorld(WorldState& state, const StepCommands& commands, const Scenario& scenario,
                  DynamicsClamps* clamps = nullptr);

// Whether agent `slot`'s command (WorldState::agent) is one the world rejects: a
// non-finite velocity from a live agent. A dead agent's command is not applied, nor counted.
bool rejectedCommand(const WorldState& state, const StepCommands& commands, std::size_t slot);

// What every defender observes of the state (the same in every process); the team plan is not
// touched (TeamCoordinator fills it).
void observeForDefender(const WorldState& state, DefenderObservation& observation);

// The live defenders' positions, as the attackers sense them.
void defenderPositions(const WorldState& state, std::vector<Vec2>& positions);

}  // namespace herding::core
