#include "common/sim/agent_brains.h"

namespace herding::core {

AttackerBrain::AttackerBrain(const HerdingModel& model, const Scenario& scenario, int index)
    : controller_(model.attacker, model.obstacles), index_(static_cast<std::size_t>(index)) {
  if (!scenario.sensing.ideal()) sensing_.emplace(scenario.sensing, index_, scenario.dt);
}

Vec2 AttackerBrain::command(const WorldState& truth) {
  const WorldState& state = sensing_ ? sensing_->view(truth) : truth;
  defenderPositions(state, live_defenders_);
  return controller_.command(state.attackers[index_].position, live_defenders_);
}

DefenderBrain::DefenderBrain(const HerdingModel& model, const Scenario& scenario, int index)
    : controller_(model, index), coordinator_(model, scenario) {
  if (!scenario.sensing.ideal())
    sensing_.emplace(scenario.sensing, scenario.attackers.size() + static_cast<std::size_t>(index), scenario.dt);
}

DefenderCommand DefenderBrain::command(const WorldState& truth) {
  const WorldState& state = sensing_ ? sensing_->view(truth) : truth;
  observeForDefender(state, observation_);
  return controller_.command(observation_, coordinator_.update(observation_));
}

}  // namespace herding::core
