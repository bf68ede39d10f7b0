#include "common/agent_brains.h"

namespace herding::core {

AttackerBrain::AttackerBrain(const HerdingModel& model) : controller_(model.attacker, model.obstacles) {}

Vec2 AttackerBrain::command(const WorldState& state) {
  defenderPositions(state, live_defenders_);
  return controller_.command(state.attacker.position, live_defenders_);
}

DefenderBrain::DefenderBrain(const HerdingModel& model, int index) : controller_(model, index) {}

DefenderCommand DefenderBrain::command(const WorldState& state) {
  observeForDefender(state, observation_);
  return controller_.command(observation_);
}

DefenderCommand DefenderBrain::command(const DefenderObservation& observation, const NeighbourGrid& neighbours) {
  return controller_.command(observation, &neighbours);
}

}  // namespace herding::core
