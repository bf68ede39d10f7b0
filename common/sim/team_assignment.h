#pragma once
// Several attackers (beyond the paper, which herds one; its authors' later multi-swarm work splits
// the defenders into teams by an assignment): which defenders herd which attacker, on which slot of
// its arc. Every defender process runs its own TeamCoordinator on the same world states and so
// computes the same plan: no messages, and the distributed run stays the embedded one.
#include <cstdint>
#include <optional>
#include <vector>

#include "common/herding/defender_controller.h"
#include "common/herding/herding_model.h"
#include "common/math/types.h"
#include "common/scenario/scenario.h"

namespace herding::core {

// One team to form: its attacker and the goals of its arc's slots, rank 1..N_team in order.
struct TeamSlots {
  int attacker = 0;
  std::vector<Vec2> goals;
};

// Minimum total distance (so minimum total time to reach at the common v_max_d) from the defenders
// to the slots, each defender to one slot; the slots must number as many as the defenders. Writes
// attacker_of and rank of `plan` for the defenders listed in `defenders` (indices into the
// positions), leaving the others as they are.
void assignToSlots(const std::vector<Vec2>& positions, const std::vector<int>& defenders,
                   const std::vector<TeamSlots>& teams, TeamPlan& plan);

// Which attackers get a team, and how big, when `live` defenders face the attackers `in_play`
// (indices): as many teams of at least kMinimumTeamSize as there are defenders for (a lone live
// defender still takes one), sizes as equal as possible; teams go first to the attackers not yet
// herded (no T_s), then the nearest to P, then the lowest index; the larger teams too. Returns the
// size per attacker (0: no team).
std::vector<int> teamSizes(const HerdingModel& model, const std::vector<Vec2>& attacker_positions,
                           const std::vector<int>& in_play, const std::vector<std::optional<double>>& safe_entry_time,
                           int live, int max_size);

class TeamCoordinator {
 public:
  // `max_team_size`: the largest team the scenario's validation checked, ceil(N / M)
  // (balancedTeamSizes); defenders beyond it wait as spares until another attacker is sensed.
  TeamCoordinator(const HerdingModel& model, int attackers, int defenders, int max_team_size);
  // For a scenario: its attacker and defender counts and largest team.
  explicit TeamCoordinator(const HerdingModel& model, const Scenario& scenario);

  // The plan for this state. Latches, per attacker, "sensed" (inside rho_d^s round r_p, G2) and
  // T_s (E6; with the safe approach once its team holds the formation, G9); with several attackers
  // groups the attackers in play (sensed, alive; groupAttackers), one team per group, and
  // re-assigns every team whenever the live defenders, the attackers in play or the groups change,
  // keeping the plan otherwise; the targets follow their members at every state. One attacker: its
  // team is every live defender in index order, the paper's arc, exactly as with one controller.
  const TeamPlan& update(const DefenderObservation& observation);
  const TeamPlan& plan() const { return plan_; }
  // How many times the teams were (re)assigned, and at which time the last one was.
  int assignments() const { return assignments_; }
  double lastAssignmentTime() const { return last_assignment_time_; }

 private:
  void assignOne(const DefenderObservation& obs);
  void assignTeams(const DefenderObservation& obs);
  // Every member of lead a's team within formation_tolerance of its slot (safe approach, G9).
  bool formationHolds(const DefenderObservation& obs, std::size_t a) const;
  void updateTargets(const DefenderObservation& obs);
  // Recounts the slots on each group's arc (groupFront); true if any count changed.
  bool countFronts(const DefenderObservation& obs);

  const HerdingModel* model_;
  int max_team_size_;
  TeamPlan plan_;
  std::vector<bool> sensed_;
  std::vector<int> live_key_;  // the live defenders, then the attackers' groups, at the last assignment
  std::vector<int> scratch_key_;
  std::vector<bool> in_play_;
  int assignments_ = 0;
  double last_assignment_time_ = 0.0;
};

}  // namespace herding::core
