#include "common/sim/agent_brains.h"

namespace herding::core {

AttackerBrain::AttackerBrain(const HerdingModel& model, int index)
    : controller_(model.attacker, model.obstacles), index_(static_cast<std::size_t>(index)) {}

Vec2 AttackerBrain::command(const WorldState& state) {
  defenderPositions(state, live_defenders_);
  return controller_.command(state.attackers[index_].position, live_defenders_);
}

DefenderBrain::DefenderBrain(const HerdingModel& model, const Scenario& scenario, int index)
    : controller_(model, index), coordinator_(model, scenario) {}

DefenderCommand DefenderBrain::command(const WorldState& state) {
  observeForDefender(state, observation_);
  return controller_.command(observation_, coordinator_.update(observation_));
}

}  // namespace herding::core
