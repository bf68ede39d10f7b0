#include "common/sim/team_assignment.h"

#include <algorithm>
#include <limits>
#include <tuple>

#include "common/herding/arc_formation.h"
#include "common/math/min_cost_assignment.h"
#include "common/scenario/scenario.h"

namespace herding::core {

void assignToSlots(const std::vector<Vec2>& positions, const std::vector<int>& defenders,
                   const std::vector<TeamSlots>& teams, TeamPlan& plan) {
  std::vector<std::pair<int, int>> slots;  // (attacker, rank) per column
  std::vector<Vec2> goals;
  for (const TeamSlots& team : teams) {
    for (std::size_t k = 0; k < team.goals.size(); ++k) {
      slots.emplace_back(team.attacker, static_cast<int>(k) + 1);
      goals.push_back(team.goals[k]);
    }
  }
  const std::size_t n = defenders.size();
  std::vector<std::vector<double>> cost(n, std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < n; ++k) {
      cost[i][k] = (positions[static_cast<std::size_t>(defenders[i])] - goals[k]).norm();
    }
  }
  const std::vector<int> slot_of = minimumCostAssignment(cost);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = static_cast<std::size_t>(defenders[i]);
    plan.attacker_of[j] = slots[static_cast<std::size_t>(slot_of[i])].first;
    plan.rank[j] = slots[static_cast<std::size_t>(slot_of[i])].second;
  }
}

std::vector<int> teamSizes(const HerdingModel& model, const std::vector<Vec2>& attacker_positions,
                           const std::vector<int>& in_play, const std::vector<std::optional<double>>& safe_entry_time,
                           int live, int max_size) {
  std::vector<int> sizes(attacker_positions.size(), 0);
  std::vector<std::tuple<bool, double, int>> order;  // herded last, then far from P last
  for (int a : in_play) {
    const std::size_t i = static_cast<std::size_t>(a);
    order.emplace_back(safe_entry_time[i].has_value(), (attacker_positions[i] - model.protected_area.center).norm(), a);
  }
  std::sort(order.begin(), order.end());
  const int fit = live >= kMinimumTeamSize ? live / kMinimumTeamSize : live;
  const std::size_t teams = std::min(order.size(), static_cast<std::size_t>(std::max(fit, 0)));
  // One defender at a time round the teams in priority order: sizes differ by at most one, the
  // larger first, none above max_size (the largest team the scenario's validation checked).
  int left = live;
  for (bool placed = true; left > 0 && placed;) {
    placed = false;
    for (std::size_t t = 0; t < teams && left > 0; ++t) {
      int& size = sizes[static_cast<std::size_t>(std::get<2>(order[t]))];
      if (size >= max_size) continue;
      ++size;
      --left;
      placed = true;
    }
  }
  return sizes;
}

TeamCoordinator::TeamCoordinator(const HerdingModel& model, int attackers, int defenders, int max_team_size)
    : model_(&model), max_team_size_(max_team_size) {
  const std::size_t m = static_cast<std::size_t>(attackers);
  const std::size_t n = static_cast<std::size_t>(defenders);
  plan_.attacker_of.assign(n, -1);
  plan_.rank.assign(n, 0);
  plan_.team_size.assign(m, 0);
  plan_.safe_entry_time.assign(m, std::nullopt);
  plan_.group_of.assign(m, -1);

  plan_.target.assign(m, HerdTarget{});
  sensed_.assign(m, false);
}

TeamCoordinator::TeamCoordinator(const HerdingModel& model, const Scenario& scenario)
    : TeamCoordinator(model, scenario.attackerCount(), scenario.defenderCount(),
                      balancedTeamSizes(scenario.defenderCount(), scenario.attackerCount()).back()) {}

// A lone attacker in S; a group with the circle round its centroid through its farthest member in
// S, so that the trap's orbit round r_s (which keeps the centroid's distance) keeps every member in.
static bool insideSafeArea(const HerdingModel& m, const HerdTarget& target) {
  double extent = 0.0;
  for (const Vec2& p : target.member_positions) extent = std::max(extent, (p - target.position).norm());
  return (target.position - m.safe_area.center).norm() + extent <= m.safe_area.radius;
}

const TeamPlan& TeamCoordinator::update(const DefenderObservation& obs) {
  const HerdingModel& m = *model_;
  const std::size_t attackers = plan_.team_size.size();
  // Assumption 1, docs/paper.md G2: an attacker is herded from its entry into SZ on (latched).
  for (std::size_t a = 0; a < attackers; ++a) {
    if (!sensed_[a] && (obs.attacker_positions[a] - m.protected_area.center).norm() <= m.defender.sensing_radius) {
      sensed_[a] = true;
    }
  }
  if (attackers == 1) {
    assignOne(obs);
    plan_.group_of[0] = sensed_[0] ? 0 : -1;
    updateTargets(obs);
  } else {
    in_play_.resize(attackers);
    for (std::size_t a = 0; a < attackers; ++a) in_play_[a] = sensed_[a] && obs.attacker_alive[a];
    plan_.group_of = groupAttackers(obs.attacker_positions, in_play_, plan_.group_of, m.defender.grouping);
    scratch_key_.assign(obs.defender_alive.begin(), obs.defender_alive.end());
    scratch_key_.insert(scratch_key_.end(), plan_.group_of.begin(), plan_.group_of.end());
    if (scratch_key_ != live_key_) {
      live_key_.swap(scratch_key_);
      assignTeams(obs);
    } else {
      updateTargets(obs);
      if (countFronts(obs)) assignTeams(obs);  // a group's arc grew or shrank past its slots
    }
  }
  // T_s: the first time the attacker (a group: its centroid) is in S (docs/paper.md E6: latched);
  // with the safe approach only once its team's formation holds (docs/paper.md G9). A group's
  // members all take it then (a member that had one before starts its trap again with the group).
  for (std::size_t a = 0; a < attackers; ++a) {
    if (plan_.team_size[a] == 0 || plan_.target[a].safe_entry_time) continue;
    if (insideSafeArea(m, plan_.target[a]) && (m.defender.approach == Approach::kPaper || formationHolds(obs, a))) {
      for (std::size_t b = 0; b < attackers; ++b) {
        if (b == a || plan_.group_of[b] == static_cast<int>(a)) plan_.safe_entry_time[b] = obs.time;
      }
      plan_.target[a].safe_entry_time = obs.time;
    }
  }
  return plan_;
}

void TeamCoordinator::updateTargets(const DefenderObservation& obs) {
  for (std::size_t a = 0; a < plan_.target.size(); ++a) {
    if (plan_.group_of[a] != static_cast<int>(a)) continue;
    updateHerdTarget(model_->defender, obs.attacker_positions, obs.attacker_velocities, plan_.safe_entry_time,
                     plan_.group_of, static_cast<int>(a), plan_.target[a]);
  }
}

bool TeamCoordinator::countFronts(const DefenderObservation& obs) {
  bool changed = false;
  for (std::size_t a = 0; a < plan_.target.size(); ++a) {
    HerdTarget& t = plan_.target[a];
    if (plan_.group_of[a] != static_cast<int>(a) || t.members < 2 || plan_.team_size[a] < 2) continue;
    const double psi_prime = targetPsiPrime(*model_, t, obs.time, plan_.team_size[a], 0.0, nullptr);
    const double length = groupArcLength(t.member_positions, model_->defender.formation_radius, psi_prime, t.spread);
    const int front = groupFront(model_->defender, length, plan_.team_size[a], t.front);
    changed = changed || front != t.front;
    t.front = front;
  }
  return changed;
}

// The paper's one arc: every live defender, ranked in index order, once the attacker is sensed.
// The attacker's liveness is not looked at: a lost attacker process holds still where it was.
void TeamCoordinator::assignOne(const DefenderObservation& obs) {
  int count = 0;
  for (std::size_t j = 0; j < obs.defender_alive.size(); ++j) {
    const bool member = sensed_[0] && obs.defender_alive[j];
    plan_.rank[j] = member ? ++count : 0;
    plan_.attacker_of[j] = member ? 0 : -1;
  }
  plan_.team_size[0] = count;
}

void TeamCoordinator::assignTeams(const DefenderObservation& obs) {
  std::vector<int> live, in_play;
  for (std::size_t j = 0; j < obs.defender_alive.size(); ++j) {
    if (obs.defender_alive[j]) live.push_back(static_cast<int>(j));
  }
  for (std::size_t a = 0; a < plan_.team_size.size(); ++a) {
    if (sensed_[a] && obs.attacker_alive[a]) in_play.push_back(static_cast<int>(a));
  }
  plan_.team_size = teamSizes(*model_, obs.attacker_positions, in_play, plan_.safe_entry_time,
                              static_cast<int>(live.size()), max_team_size_);
  // A group's team is its members' teams together (its lead's).
  for (std::size_t a = 0; a < plan_.team_size.size(); ++a) {
    const int lead = plan_.group_of[a];
    if (lead < 0 || lead == static_cast<int>(a)) continue;
    plan_.team_size[static_cast<std::size_t>(lead)] += plan_.team_size[a];
    plan_.team_size[a] = 0;
  }
  updateTargets(obs);  // the slots are placed round the new groups
  for (HerdTarget& t : plan_.target) t.front = 0;
  countFronts(obs);
  std::fill(plan_.attacker_of.begin(), plan_.attacker_of.end(), -1);
  std::fill(plan_.rank.begin(), plan_.rank.end(), 0);
  std::vector<TeamSlots> teams;
  int placed = 0;
  for (std::size_t a = 0; a < plan_.team_size.size(); ++a) {
    const int size = plan_.team_size[a];
    if (size == 0) continue;
    TeamSlots team;
    team.attacker = static_cast<int>(a);
    for (int k = 1; k <= size; ++k) {
      team.goals.push_back(arcGoal(*model_, plan_.target[a], obs.time, k, size));
    }
    placed += size;
    teams.push_back(std::move(team));
  }
  // Spare defenders (more than the teams can take) are left out of the problem by their distance
  // to the nearest slot: the closest `placed` defenders are assigned, the others hold.
  if (placed < static_cast<int>(live.size())) {
    std::vector<std::pair<double, int>> by_distance;
    for (int j : live) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const TeamSlots& t : teams) {
        for (const Vec2& g : t.goals)
          nearest = std::min(nearest, (obs.defender_positions[static_cast<std::size_t>(j)] - g).norm());
      }
      by_distance.emplace_back(nearest, j);
    }
    std::sort(by_distance.begin(), by_distance.end());
    live.clear();
    for (int k = 0; k < placed; ++k) live.push_back(by_distance[static_cast<std::size_t>(k)].second);
    std::sort(live.begin(), live.end());
  }
  if (!live.empty()) assignToSlots(obs.defender_positions, live, teams, plan_);
  ++assignments_;
  last_assignment_time_ = obs.time;
}

bool TeamCoordinator::formationHolds(const DefenderObservation& obs, std::size_t a) const {
  const HerdingModel& m = *model_;
  const int count = plan_.team_size[a];
  const HerdTarget& target = plan_.target[a];
  const double psi_prime = targetPsiPrime(m, target, obs.time, count, 0.0, nullptr);  // no T_s yet
  for (std::size_t j = 0; j < plan_.attacker_of.size(); ++j) {
    if (plan_.attacker_of[j] != static_cast<int>(a)) continue;
    const Vec2 goal = targetGoal(m, target, psi_prime, plan_.rank[j], count);
    if ((obs.defender_positions[j] - goal).norm() > m.defender.formation_tolerance) return false;
  }
  return true;
}

}  // namespace herding::core
