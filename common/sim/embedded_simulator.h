#pragma once
// All agents in one process: the same controllers the agent processes run, stepped in lockstep.
#include <functional>
#include <vector>

#include "common/herding/herding_model.h"
#include "common/scenario/scenario.h"
#include "common/sim/agent_brains.h"
#include "common/sim/safety_metrics.h"
#include "common/sim/world.h"

namespace herding::core {

// The agents' side of one lockstep step: every agent's brain answers the same state. The
// distributed run does the same with one brain per process.
class AgentTeam {
 public:
  AgentTeam(const Scenario& scenario, const HerdingModel& model);

  // Fills `commands` (and `defender_commands` with diagnostics) from `state`.
  void computeCommands(const WorldState& state, StepCommands& commands);

  const std::vector<DefenderCommand>& defenderCommands() const { return defender_commands_; }
  // The team plan: the shared one, or with sensing d1's.
  const TeamPlan& plan() const {
    return sensing_defenders_.empty() ? coordinator_.plan() : sensing_defenders_.front().plan();
  }

 private:
  const HerdingModel* model_;
  std::vector<AttackerBrain> attackers_;
  // One coordinator for all: each defender process runs its own on the same states, with the
  // same plan. With sensing that is not ideal every defender sees its own world, so each has its
  // own brain, as in its process.
  TeamCoordinator coordinator_;
  std::vector<DefenderBrain> sensing_defenders_;
  std::vector<DefenderController> defenders_;
  std::vector<DefenderCommand> defender_commands_;
  // Built once per step for the whole team: each defender's step is then O(1) in the team size
  // for the repulsions (docs/performance.md has the fit).
  DefenderObservation observation_;
  NeighbourGrid grid_;
  TeamHeadings headings_;  // each team's psi' once per step, not once per defender
};

class EmbeddedSimulator {
 public:
  explicit EmbeddedSimulator(const Scenario& scenario);

  // Runs `steps` steps; `on_state` sees every state from the initial one on.
  void run(std::int64_t steps, const std::function<void(const WorldState&)>& on_state = {});

  const WorldState& state() const { return state_; }
  RunSummary summary() const { return monitor_.summary(); }
  // The defenders' teams of the last step computed.
  const TeamPlan& plan() const { return team_.plan(); }

 private:
  Scenario scenario_;
  HerdingModel model_;
  AgentTeam team_;
  WorldState state_;
  RunMonitor monitor_;
  StepCommands commands_;
};

}  // namespace herding::core
