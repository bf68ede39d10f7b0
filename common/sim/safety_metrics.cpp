#include "common/sim/safety_metrics.h"

#include <algorithm>
#include <cmath>

namespace herding::core {

double criticalRatio(double minimum, double actual) {
  constexpr double kTouching = 1e9;
  if (!(actual > 0.0)) return kTouching;
  return std::min(minimum / actual, kTouching);
}

// Sec. VII, the definitions of E_rel^ao, E_rel^do, R_rel^dd, R_rel^ad.
SafetyRatios safetyRatios(const HerdingModel& model, const WorldState& state, const SafetyRatios& known,
                          const NeighbourGrid* grid) {
  SafetyRatios r;
  // The metric box of the largest ladder ratio safely below the known maximum (-1: none).
  auto rung = [](double known_max) {
    int k = -1;
    for (std::size_t i = 0; i < kMetricRatioLadder.size(); ++i) {
      if (kMetricRatioLadder[i] * (1.0 + 1e-9) <= known_max) k = static_cast<int>(i);
    }
    return k;
  };
  const int attacker_rung = rung(known.e_ao);
  const int defender_rung = rung(known.e_do);
  const bool skip_far_attacker = attacker_rung >= 0;
  const bool skip_far_defender = defender_rung >= 0;
  for (const ObstacleModel& o : model.obstacles) {
    for (const AgentState& a : state.attackers) {
      if (!skip_far_attacker ||
          withinReach(o, o.attacker_metric_reach[static_cast<std::size_t>(attacker_rung)], a.position)) {
        r.e_ao = std::max(r.e_ao, criticalRatio(o.formation_levels.lower, superEllipticDistance(o.shape, a.position)));
      }
    }
    for (const AgentState& d : state.defenders) {
      if (!d.alive) continue;
      if (skip_far_defender &&
          !withinReach(o, o.defender_metric_reach[static_cast<std::size_t>(defender_rung)], d.position))
        continue;
      r.e_do = std::max(r.e_do, criticalRatio(o.defender_levels.lower, superEllipticDistance(o.shape, d.position)));
    }
  }
  const double r_dd_min = model.defender.defender_triplet.lower;
  const double r_ad_min = model.attacker.defender_triplet.lower;
  for (const AgentState& a : state.attackers) {
    for (std::size_t j = 0; j < state.defenders.size(); ++j) {
      const AgentState& dj = state.defenders[j];
      if (!dj.alive) continue;
      r.r_ad = std::max(r.r_ad, criticalRatio(r_ad_min, (dj.position - a.position).norm()));
    }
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
      r.r_dd = std::max(r.r_dd, criticalRatio(r_dd_min, (dj.position - state.defenders[l].position).norm()));
    }
  }
  return r;
}

RunMonitor::RunMonitor(const Scenario& scenario, const HerdingModel& model)
    : model_(&model),
      defender_max_speed_(scenario.defenders.max_speed),
      steps_to_complete_(scenario.stepCount()),
      teams_(model, scenario) {
  summary_.name = scenario.name;
  summary_.lists_attackers = scenario.listsAttackers();
  summary_.has_dynamics = scenario.hasDynamics();
  for (const AttackerSpec& a : scenario.attackers) {
    AttackerOutcome outcome;
    outcome.id = a.id;
    summary_.attackers.push_back(outcome);
  }
  in_safe_.assign(scenario.attackers.size(), false);
  for (int j = 0; j < scenario.defenderCount(); ++j) defender_ids_.push_back(defenderId(j));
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

  for (std::size_t a = 0; a < state.attackers.size(); ++a) {
    AttackerOutcome& out = summary_.attackers[a];
    const Vec2& r_a = state.attackers[a].position;
    const bool in_safe = (r_a - model_->safe_area.center).norm() <= model_->safe_area.radius;
    if (in_safe && !out.t_first_entry) out.t_first_entry = state.time;
    // T_s is the start of the stay in S that lasts to the end: an attacker that crosses S before
    // the formation holds and is brought back later is herded from its last entry on.
    if (in_safe && !in_safe_[a]) out.t_safe = state.time;
    in_safe_[a] = in_safe;
    if ((r_a - model_->protected_area.center).norm() <= model_->protected_area.radius && !out.breached) {
      out.breached = true;
      out.t_breach = state.time;
    }
  }
  if (summary_.lists_attackers) observeTeams(state);
  summary_.steps = state.step;
  summary_.duration = state.time;
}

void RunMonitor::observeCommands(const WorldState& state, const StepCommands& commands) {
  const std::size_t m = state.attackers.size();
  for (std::size_t slot = 0; slot < state.slotCount(); ++slot) {
    if (rejectedCommand(state, commands, slot)) {
      ++summary_.rejected_commands;
    } else if (slot >= m && state.defenders[slot - m].alive && slot - m < commands.defenders.size()) {
      observeDefenderCommand(commands.defenders[slot - m]);
    }
  }
}

void RunMonitor::observeDefenderCommand(const Vec2& commanded_velocity) {
  summary_.max_defender_speed_ratio =
      std::max(summary_.max_defender_speed_ratio, commanded_velocity.norm() / defender_max_speed_);
}

// The per-team ratios of one state (AttackerOutcome) and the teams as they stand.
void RunMonitor::observeTeams(const WorldState& state) {
  observeForDefender(state, defenders_);
  const TeamPlan& plan = teams_.update(defenders_);
  const double r_dd_min = model_->defender.defender_triplet.lower;
  const double r_ad_min = model_->attacker.defender_triplet.lower;
  const std::size_t n = state.defenders.size();
  for (std::size_t a = 0; a < state.attackers.size(); ++a) {
    SafetyRatios& worst = summary_.attackers[a].max_ratio;
    const Vec2& r_a = state.attackers[a].position;
    for (const ObstacleModel& o : model_->obstacles) {
      worst.e_ao = std::max(worst.e_ao, criticalRatio(o.formation_levels.lower, superEllipticDistance(o.shape, r_a)));
    }
    for (const AgentState& d : state.defenders) {
      if (d.alive) worst.r_ad = std::max(worst.r_ad, criticalRatio(r_ad_min, (d.position - r_a).norm()));
    }
  }
  for (std::size_t j = 0; j < n; ++j) {
    const AgentState& dj = state.defenders[j];
    const int lead = plan.attacker_of[j];
    if (!dj.alive || lead < 0) continue;
    double e_do = 0.0;
    double r_dd = 0.0;
    for (const ObstacleModel& o : model_->obstacles) {
      e_do = std::max(e_do, criticalRatio(o.defender_levels.lower, superEllipticDistance(o.shape, dj.position)));
    }
    for (std::size_t l = 0; l < n; ++l) {
      if (l == j || !state.defenders[l].alive) continue;
      r_dd = std::max(r_dd, criticalRatio(r_dd_min, (dj.position - state.defenders[l].position).norm()));
    }
    for (std::size_t a = 0; a < state.attackers.size(); ++a) {
      if (static_cast<int>(a) != lead && plan.group_of[a] != lead) continue;
      SafetyRatios& worst = summary_.attackers[a].max_ratio;
      worst.e_do = std::max(worst.e_do, e_do);
      worst.r_dd = std::max(worst.r_dd, r_dd);
    }
  }
}

RunSummary RunMonitor::summary() const {
  RunSummary s = summary_;
  s.completed = s.steps >= steps_to_complete_;
  // Every attacker herded, T_s the last one's; a breach is any attacker's, the first.
  s.herded = true;
  for (std::size_t a = 0; a < s.attackers.size(); ++a) {
    AttackerOutcome& out = s.attackers[a];
    out.herded = in_safe_[a];
    if (!out.herded) out.t_safe.reset();
    s.herded = s.herded && out.herded;
    if (out.t_safe && (!s.t_safe || *out.t_safe > *s.t_safe)) s.t_safe = out.t_safe;
    if (out.breached && (!s.t_breach || *out.t_breach < *s.t_breach)) s.t_breach = out.t_breach;
    s.breached = s.breached || out.breached;
    out.team.clear();
    const TeamPlan& plan = teams_.plan();
    const int lead = plan.group_of[a] >= 0 ? plan.group_of[a] : static_cast<int>(a);
    out.group = summary_.attackers[static_cast<std::size_t>(lead)].id;
    for (int rank = 1; rank <= plan.team_size[static_cast<std::size_t>(lead)]; ++rank) {
      for (std::size_t j = 0; j < plan.rank.size(); ++j) {
        if (plan.attacker_of[j] == lead && plan.rank[j] == rank) out.team.push_back(defender_ids_[j]);
      }
    }
  }
  // The first entry of the last attacker to enter S; none until every one has entered.
  for (const AttackerOutcome& out : s.attackers) {
    if (!out.t_first_entry) {
      s.t_first_entry.reset();
      break;
    }
    if (!s.t_first_entry || *out.t_first_entry > *s.t_first_entry) s.t_first_entry = out.t_first_entry;
  }
  if (!s.herded) s.t_safe.reset();
  const SafetyRatios& w = s.max_ratio;
  s.success = s.completed && s.herded && !s.breached && w.e_ao < 1.0 && w.e_do < 1.0 && w.r_dd < 1.0 && w.r_ad < 1.0 &&
              s.max_defender_speed_ratio <= 1.0;
  return s;
}

void stepWorld(WorldState& state, const StepCommands& commands, const Scenario& scenario, RunMonitor& monitor) {
  monitor.observeCommands(state, commands);
  advanceWorld(state, commands, scenario, &monitor.clamps());
  monitor.observeState(state);
}

}  // namespace herding::core
