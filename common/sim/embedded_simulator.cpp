#include "common/sim/embedded_simulator.h"

namespace herding::core {

AgentTeam::AgentTeam(const Scenario& scenario, const HerdingModel& model)
    : model_(&model), coordinator_(model, scenario) {
  for (int i = 0; i < scenario.attackerCount(); ++i) attackers_.emplace_back(model, scenario, i);
  for (int j = 0; j < scenario.defenderCount(); ++j) {
    defenders_.emplace_back(model, j);
    if (!scenario.sensing.ideal()) sensing_defenders_.emplace_back(model, scenario, j);
  }
  defender_commands_.resize(defenders_.size());
}

void AgentTeam::computeCommands(const WorldState& state, StepCommands& commands) {
  commands.attackers.resize(attackers_.size());
  for (std::size_t i = 0; i < attackers_.size(); ++i) commands.attackers[i] = attackers_[i].command(state);
  commands.defenders.resize(defenders_.size());
  if (!sensing_defenders_.empty()) {
    for (std::size_t j = 0; j < sensing_defenders_.size(); ++j) {
      defender_commands_[j] = sensing_defenders_[j].command(state);
      commands.defenders[j] = defender_commands_[j].velocity;
    }
    return;
  }
  observeForDefender(state, observation_);
  const TeamPlan& plan = coordinator_.update(observation_);
  headings_.reset(plan.team_size.size());
  const bool use_grid = defenders_.size() >= NeighbourGrid::kWorthFrom;
  if (use_grid) {
    grid_.build(observation_.defender_positions, observation_.defender_alive, model_->defender.defender_triplet.upper);
  }
  for (std::size_t j = 0; j < defenders_.size(); ++j) {
    defender_commands_[j] = defenders_[j].command(observation_, plan, use_grid ? &grid_ : nullptr, &headings_);
    commands.defenders[j] = defender_commands_[j].velocity;
  }
}

EmbeddedSimulator::EmbeddedSimulator(const Scenario& scenario)
    : scenario_(scenario),
      model_(buildHerdingModel(scenario_)),
      team_(scenario_, model_),
      state_(initialState(scenario_)),
      monitor_(scenario_, model_) {
  monitor_.observeState(state_);
}

void EmbeddedSimulator::run(std::int64_t steps, const std::function<void(const WorldState&)>& on_state) {
  if (on_state && state_.step == 0) on_state(state_);
  for (std::int64_t k = 0; k < steps; ++k) {
    team_.computeCommands(state_, commands_);
    stepWorld(state_, commands_, scenario_, monitor_);
    if (on_state) on_state(state_);
  }
}

}  // namespace herding::core
