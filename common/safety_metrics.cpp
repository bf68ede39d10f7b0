#include "common/safety_metrics.h"

#include <algorithm>
#include <cmath>

namespace herding::core {

double criticalRatio(double minimum, double actual) {
  constexpr double kTouching = 1e9;
  if (!(actual > 0.0)) return kTouching;
  return std::min(minimum / actual, kTouching);
}

// Sec. VII, the definitions of E_rel^ao, E_rel^do, R_rel^dd, R_rel^ad.
SafetyRatios safetyRatios(const HerdingModel& model, const WorldState& state,
                          const SafetyRatios& known, const NeighbourGrid* grid) {
  SafetyRatios r;
  const Vec2& r_a = state.attacker.position;
  const bool skip_far_attacker = known.e_ao >= kFarRatio;
  const bool skip_far_defender = known.e_do >= kFarRatio;
  for (const ObstacleModel& o : model.obstacles) {
    if (!skip_far_attacker || withinReach(o, o.attacker_metric_reach, r_a)) {
      r.e_ao = std::max(r.e_ao, criticalRatio(o.formation_levels.lower,
                                              superEllipticDistance(o.shape, r_a)));
    }
    for (const AgentState& d : state.defenders) {
      if (!d.alive) continue;
      if (skip_far_defender && !withinReach(o, o.defender_metric_reach, d.position)) continue;
      r.e_do = std::max(r.e_do, criticalRatio(o.defender_levels.lower,
                                              superEllipticDistance(o.shape, d.position)));
    }
  }
  const double r_dd_min = model.defender.defender_triplet.lower;
  const double r_ad_min = model.attacker.defender_triplet.lower;
  for (std::size_t j = 0; j < state.defenders.size(); ++j) {
    const AgentState& dj = state.defenders[j];
    if (!dj.alive) continue;
    r.r_ad = std::max(r.r_ad, criticalRatio(r_ad_min, (dj.position - r_a).norm()));
  }
  // R_dd is the ratio at the closest pair (criticalRatio falls with the distance).
  if (grid) {
    const double closest = grid->closestPairDistance();
    if (std::isfinite(closest)) r.r_dd = std::max(r.r_dd, criticalRatio(r_dd_min, closest));
    return r;
  }
  for (std::size_t j = 0; j < state.defenders.size(); ++j) {
    const AgentState& dj = state.defenders[j];
    if (!dj.alive) continue;
    for (std::size_t l = j + 1; l < state.defenders.size(); ++l) {
      if (!state.defenders[l].alive) continue;
      r.r_dd = std::max(r.r_dd, criticalRatio(r_dd_min,
                                              (dj.position - state.defenders[l].position).norm()));
    }
  }
  return r;
}

RunMonitor::RunMonitor(const Scenario& scenario, const HerdingModel& model)
    : model_(&model), defender_max_speed_(scenario.defenders.max_speed), steps_to_complete_(scenario.stepCount()) {
  summary_.name = scenario.name;
}

void RunMonitor::observeState(const WorldState& state) {
  SafetyRatios& worst = summary_.max_ratio;
  const NeighbourGrid* grid = nullptr;
  if (state.defenders.size() >= NeighbourGrid::kWorthFrom) {
    observeForDefender(state, defenders_);
    // Cells a little wider than the last closest pair: the next one is found among neighbouring
    // cells without the all-pairs fallback while the team moves smoothly (exact either way).
    double cell = model_->defender.defender_triplet.upper;
    if (std::isfinite(last_closest_)) cell = std::max(cell, 1.25 * last_closest_);
    grid_.build(defenders_.defender_positions, defenders_.defender_alive, cell);
    grid = &grid_;
  }
  const SafetyRatios now = safetyRatios(*model_, state, worst, grid);
  worst.e_ao = std::max(worst.e_ao, now.e_ao);
  worst.e_do = std::max(worst.e_do, now.e_do);
  worst.r_dd = std::max(worst.r_dd, now.r_dd);
  // Only sizes the next grid's cells: R_dd = R_min / closest (criticalRatio).
  if (grid && now.r_dd > 0.0) last_closest_ = model_->defender.defender_triplet.lower / now.r_dd;
  worst.r_ad = std::max(worst.r_ad, now.r_ad);

  const Vec2& r_a = state.attacker.position;
  const bool in_safe = (r_a - model_->safe_area.center).norm() <= model_->safe_area.radius;
  if (in_safe && !summary_.t_first_entry) summary_.t_first_entry = state.time;
  // T_s is the start of the stay in S that lasts to the end: an attacker that crosses S before
  // the formation holds and is brought back later is herded from its last entry on.
  if (in_safe && !in_safe_) summary_.t_safe = state.time;
  in_safe_ = in_safe;
  if ((r_a - model_->protected_area.center).norm() <= model_->protected_area.radius &&
      !summary_.breached) {
    summary_.breached = true;
    summary_.t_breach = state.time;
  }
  summary_.steps = state.step;
  summary_.duration = state.time;
}

void RunMonitor::observeCommands(const WorldState& state, const StepCommands& commands) {
  const std::size_t slots = 1 + state.defenders.size();
  for (std::size_t slot = 0; slot < slots; ++slot) {
    if (rejectedCommand(state, commands, slot)) {
      ++summary_.rejected_commands;
    } else if (slot > 0 && state.defenders[slot - 1].alive && slot - 1 < commands.defenders.size()) {
      observeDefenderCommand(commands.defenders[slot - 1]);
    }
  }
}

void RunMonitor::observeDefenderCommand(const Vec2& commanded_velocity) {
  summary_.max_defender_speed_ratio =
      std::max(summary_.max_defender_speed_ratio, commanded_velocity.norm() / defender_max_speed_);
}

RunSummary RunMonitor::summary() const {
  RunSummary s = summary_;
  s.completed = s.steps >= steps_to_complete_;
  s.herded = in_safe_;
  if (!s.herded) s.t_safe.reset();
  const SafetyRatios& w = s.max_ratio;
  s.success = s.completed && s.herded && !s.breached && w.e_ao < 1.0 && w.e_do < 1.0 && w.r_dd < 1.0 &&
              w.r_ad < 1.0 && s.max_defender_speed_ratio <= 1.0;
  return s;
}

void stepWorld(WorldState& state, const StepCommands& commands, const Scenario& scenario, RunMonitor& monitor) {
  monitor.observeCommands(state, commands);
  advanceWorld(state, commands, scenario);
  monitor.observeState(state);
}

}  // namespace herding::core
