#pragma once
// The world's state and its integration: Eqs. (attackDyn1), (defendDyn1) with the speed bounds of
// Eq. (constraints), as explicit Euler steps.
#include <cstdint>
#include <vector>

#include "common/defender_controller.h"
#include "common/scenario.h"
#include "common/types.h"

namespace herding::core {

struct AgentState {
  Vec2 position{0.0, 0.0};
  Vec2 velocity{0.0, 0.0};  // the velocity applied over the last step (zero at t = 0)
  bool alive = true;
};

struct WorldState {
  std::int64_t step = 0;
  double time = 0.0;
  AgentState attacker;
  std::vector<AgentState> defenders;
};

// The commands for one step, as the agents asked for them.
struct StepCommands {
  Vec2 attacker{0.0, 0.0};
  std::vector<Vec2> defenders;
};

WorldState initialState(const Scenario& scenario);

// Eq. (constraints): scales v down to max_speed if it is faster.
Vec2 clampSpeed(const Vec2& v, double max_speed);

// The simulated time of `step`: step * dt without the drift of a binary dt (16270 steps of 0.01 s
// are 162.7 s, not 162.70000000000002). A dt of at most 9 decimals m / 10^e gives the double nearest
// to step * m / 10^e; any other dt gives step * dt.
double stepTime(std::int64_t step, double dt);

// Applies one step: each command is clamped to its agent's max speed; a non-finite command is
// rejected and that agent holds still. Dead agents hold still.
void advanceWorld(WorldState& state, const StepCommands& commands, const Scenario& scenario);

// Whether agent `slot`'s command (0 the attacker, j defender dj) is one the world rejects: a
// non-finite velocity from a live agent. A dead agent's command is not applied, nor counted.
bool rejectedCommand(const WorldState& state, const StepCommands& commands, std::size_t slot);

// What every defender observes of the state (the same in every process).
void observeForDefender(const WorldState& state, DefenderObservation& observation);

// The live defenders' positions, as the attacker senses them.
void defenderPositions(const WorldState& state, std::vector<Vec2>& positions);

}  // namespace herding::core
