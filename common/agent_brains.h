#pragma once
// One agent's whole decision from a world state: what the embedded simulator runs for each agent
// and what each agent process runs for itself, so both give the same commands to the last bit.
#include <vector>

#include "common/attacker_controller.h"
#include "common/defender_controller.h"
#include "common/herding_model.h"
#include "common/world.h"

namespace herding::core {

class AttackerBrain {
 public:
  explicit AttackerBrain(const HerdingModel& model);
  // Senses the live defenders and answers Eq. (attack_control).
  Vec2 command(const WorldState& state);

 private:
  AttackerController controller_;
  std::vector<Vec2> live_defenders_;
};

class DefenderBrain {
 public:
  DefenderBrain(const HerdingModel& model, int index);
  DefenderCommand command(const WorldState& state);
  // For a team that shares one observation and one grid of the defenders per step.
  DefenderCommand command(const DefenderObservation& observation, const NeighbourGrid& neighbours);

 private:
  DefenderController controller_;
  DefenderObservation observation_;
};

}  // namespace herding::core
