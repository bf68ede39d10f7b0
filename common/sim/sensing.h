#pragma once
// What one agent sees of the world, and what it makes of it.
// - The sensor: the others' states arrive `delay_steps` old, with Gaussian position noise, and now
//   and then a state never arrives. Every draw is keyed by (seed, agent slot, step), so every
//   process that runs an agent sees what the embedded simulator's copy of it sees, to the last bit.
// - The agent's estimate of the others now: each arrival is carried forward to the present by its
//   velocity (a state says its step, so its age is known). With noise, each arrival is blended
//   into the estimate predicted by the displacement the state reports (its velocity times dt; the
//   velocities carry no noise in this model): a complementary filter without lag, its gain the
//   running mean's 1/k at first, then kNoiseGain.
// Its own state is always exact and current: a robot knows itself from its own estimator at the
// control rate.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/scenario/scenario.h"
#include "common/sim/world.h"

namespace herding::core {

class SensedWorld {
 public:
  // Steady-state noise of the estimate: sigma sqrt(g / (2 - g)) = 0.022 sigma. So quiet because the
  // attacker's heading is the direction of a field that nearly vanishes in a formed trap
  // (docs/evaluation.md, "Robots as they are", has the gains tried).
  static constexpr double kNoiseGain = 0.001;

  SensedWorld(const SensingSpec& spec, std::size_t self_slot, double dt);

  // The world as the agent estimates it when the truth is `truth` (states fed in step order; a
  // state fed twice counts once). The view's step and time are the truth's.
  const WorldState& view(const WorldState& truth);

  // Whether the state of `step` never reaches agent `slot` (step 0, the scenario's start, always
  // does).
  static bool lost(const SensingSpec& spec, std::size_t slot, std::int64_t step);

 private:
  void takeSnapshot(const WorldState& sent);
  void estimate(std::int64_t now, bool arrived);

  SensingSpec spec_;
  std::size_t self_;
  double dt_;
  std::vector<WorldState> ring_;  // the truths of the last delay_steps + 1 steps, by step modulo
  WorldState snapshot_;           // the newest state that arrived, with its noise
  bool have_snapshot_ = false;
  WorldState filtered_;  // the estimate at the newest arrival's step
  WorldState view_;      // the estimate, carried to view_.step
  bool have_view_ = false;
  std::int64_t arrivals_ = 0;
};

}  // namespace herding::core
