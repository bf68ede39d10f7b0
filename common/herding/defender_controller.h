#pragma once
// One defender's herding controller: the formation heading psi (Eq. formationHeadAngle2), psi' and
// its rate, the goal on the arc, the field F^dj (Eq. defendCombVectField1) and the control law
// (Eq. defendCont1). Each defender runs its own instance on what it observes.
#include <optional>
#include <vector>

#include "common/herding/attacker_groups.h"
#include "common/herding/herding_model.h"
#include "common/math/neighbour_grid.h"
#include "common/math/types.h"

namespace herding::core {

// What a defender observes at one step (Assumption 1 and Sec. VI).
struct DefenderObservation {
  double time = 0.0;
  std::vector<Vec2> attacker_positions;   // every attacker, by index
  std::vector<Vec2> attacker_velocities;  // each attacker's last applied velocity
  std::vector<bool> attacker_alive;
  std::vector<Vec2> defender_positions;   // every defender, by index
  std::vector<Vec2> defender_velocities;  // each defender's last applied velocity (dynamics_governor.h)
  std::vector<bool> defender_alive;       // the arc is formed by the live ones only
};

// The defenders' split into teams at one state, one team per group of attackers (TeamCoordinator),
// named by its lead (its lowest index). With one attacker the team is every live defender, ranked in
// index order: the paper's arc.
struct TeamPlan {
  std::vector<int> attacker_of;  // per defender: the lead of the group its team herds, -1 none (dead,
                                 // spare, or no attacker sensed yet: it holds, docs/paper.md G2)
  std::vector<int> rank;         // per defender: its slot j = 1..N_team on the team's arc, 0 none
  std::vector<int> team_size;    // per attacker: N_team of the group it leads, 0 without a team
  std::vector<std::optional<double>> safe_entry_time;  // per attacker: its T_s (E6, G9)
  std::vector<int> group_of;       // per attacker: its group's lead (attacker_groups.h), -1 not in play
  std::vector<HerdTarget> target;  // per lead with a team: what the team herds, at this state
};

enum class DefenderMode {
  kHold,   // the attacker has not entered the sensing zone yet (docs/paper.md G2)
  kTrack,  // no conflict: r_g_dot + v^0 (first case of Eq. defendCont1)
  kAvoid,  // in some obstacle's or defender's blending zone: v^0 only
};
const char* toString(DefenderMode mode);

struct DefenderCommand {
  Vec2 velocity{0.0, 0.0};  // as commanded, before the world clamps it to v_max
  Vec2 goal{0.0, 0.0};      // r_gj
  double psi = 0.0;
  double psi_prime = 0.0;
  double psi_prime_rate = 0.0;
  DefenderMode mode = DefenderMode::kHold;
};

// Eq. (formationHeadAngle2) rotation term with docs/paper.md E6:
// 0 before T_s, (pi/2 - eps_s)(t - T_s)/Delta T_t during the transition, pi/2 - eps_s after.
double trapRotation(double time, std::optional<double> safe_entry_time, double transition_time, double trap_eps);

// Eq. (formationHeadAngle2): the heading of F^f at r_a plus the trap rotation.
double formationHeading(const HerdingModel& model, const Vec2& r_a, double time, std::optional<double> safe_entry_time);

// psi' at (r_a, t) for an arc of `count` defenders: Eq. (desired_psi_dash) via docs/paper.md E2, with
// F_o and gamma from the attacker's own obstacle model (Eq. attackVectField3).
double formationPsiPrime(const HerdingModel& model, const Vec2& r_a, double time, std::optional<double> safe_entry_time,
                         int count, double* psi = nullptr);
// The same for a team's target (attacker_groups.h): at its centre, with its arc's count, spread and
// T_s, the target moved by `shift` seconds along its velocity (for the rate).
double targetPsiPrime(const HerdingModel& model, const HerdTarget& target, double time, int count, double shift,
                      double* psi);

// psi, psi' and the rate of psi' of a team's target at one step (Eq. desired_psi_dash and its
// central difference, docs/paper.md E2): the same for every member of the team, so a process that
// steps a whole team computes it once per team (TeamHeadings).
struct TargetHeading {
  double psi = 0.0;
  double psi_prime = 0.0;
  double psi_prime_ahead = 0.0;   // psi' with the target a rate step ahead along its velocity
  double psi_prime_behind = 0.0;  // and behind
  double psi_prime_rate = 0.0;    // bounded by psi'_dot_max where `bound_rate`
};
TargetHeading targetHeading(const HerdingModel& model, const HerdTarget& target, double time, int count,
                            bool bound_rate);

// The TargetHeading of each team of one plan, computed on first use: the defenders of one
// observation share it (AgentTeam steps them all; a defender's own process asks for its team's).
class TeamHeadings {
 public:
  // Forgets the last step's: `teams` is the plan's attacker count.
  void reset(std::size_t teams);
  const TargetHeading& of(const HerdingModel& model, const DefenderObservation& observation, const TeamPlan& plan,
                          int attacker);

 private:
  std::vector<TargetHeading> headings_;
  std::vector<bool> known_;
};

// Slot `rank` of `count` round a target at psi': the paper's arc (Eq. desiredDefPos) for one
// attacker, the group's arc (groupArcGoal) for several.
Vec2 targetGoal(const HerdingModel& model, const HerdTarget& target, double psi_prime, int rank, int count);

struct DefenderField {
  Vec2 field{0.0, 0.0};
  bool conflict = false;       // some sigma_ok^dj or sigma_dl^dj is non-zero
  bool near_obstacle = false;  // some sigma_ok^dj is non-zero
  bool detour = false;         // safe approach: within the attacker's detour zone
};

// Eq. (defendCombVectField1) with docs/paper.md E4 (the defender product uses sigma_dl(R_dl)).
// F_ok^dj is Eq. (defendRepulsField1), the field angle taken towards r_gj.
// Dead defenders are not sensed. `neighbours`, when given, lists in ascending order every defender
// that may be within delta^u of r_dj (NeighbourGrid::candidates); the others are skipped unseen,
// which gives the same field to the last bit as looking at all of them.
DefenderField defenderField(const HerdingModel& model, const Vec2& r_dj, const Vec2& r_gj,
                            const std::vector<Vec2>& defenders, const std::vector<bool>& alive, int self,
                            const std::vector<int>* neighbours = nullptr);

// The goal r_gj of slot `rank` on an arc of `count` round attacker r_a: Eqs. (desired_psi_dash),
// (desiredDefPos).
Vec2 arcGoal(const HerdingModel& model, const Vec2& r_a, double time, std::optional<double> safe_entry_time, int rank,
             int count);
// The same round a target.
Vec2 arcGoal(const HerdingModel& model, const HerdTarget& target, double time, int rank, int count);

class DefenderController {
 public:
  DefenderController(const HerdingModel& model, int index);

  // Herds the attacker `plan` gives this defender's team (holds without one). `neighbours`: a grid
  // of the live defenders with cells of at least delta^u (optional; the embedded simulator builds
  // one per step for all defenders, so a step is O(N)).
  // `headings`: the plan's, shared with the team's other defenders of this observation (optional).
  DefenderCommand command(const DefenderObservation& observation, const TeamPlan& plan,
                          const NeighbourGrid* neighbours = nullptr, TeamHeadings* headings = nullptr);

 private:
  const HerdingModel* model_;
  int index_;
  std::vector<int> nearby_;    // scratch for the grid's candidates
  std::vector<Vec2> moved_;    // scratch: a group's members a rate step ahead or behind
  TeamHeadings own_headings_;  // when not given any
};

}  // namespace herding::core
