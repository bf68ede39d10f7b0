#pragma once
// One agent's whole decision from a world state: what the embedded simulator runs for each agent
// and what each agent process runs for itself, so both give the same commands to the last bit.
#include <optional>
#include <vector>

#include "common/herding/attacker_controller.h"
#include "common/herding/defender_controller.h"
#include "common/herding/herding_model.h"
#include "common/scenario/scenario.h"
#include "common/sim/sensing.h"
#include "common/sim/team_assignment.h"
#include "common/sim/world.h"

namespace herding::core {

class AttackerBrain {
 public:
  // Attacker `index` of the scenario's list (0 for the one of `attacker:`).
  AttackerBrain(const HerdingModel& model, const Scenario& scenario, int index);
  // Senses the live defenders (scenario.sensing) and answers Eq. (attack_control).
  Vec2 command(const WorldState& state);

 private:
  AttackerController controller_;
  std::size_t index_;
  std::optional<SensedWorld> sensing_;  // unless the scenario's sensing is ideal
  std::vector<Vec2> live_defenders_;
};

// A defender process's brain: its own TeamCoordinator (the same plan as every other defender's)
// and its controller.
class DefenderBrain {
 public:
  DefenderBrain(const HerdingModel& model, const Scenario& scenario, int index);
  // Senses the world (scenario.sensing), plans with its team and answers its controller.
  DefenderCommand command(const WorldState& state);
  const TeamPlan& plan() const { return coordinator_.plan(); }

 private:
  DefenderController controller_;
  TeamCoordinator coordinator_;
  std::optional<SensedWorld> sensing_;
  DefenderObservation observation_;
};

}  // namespace herding::core
