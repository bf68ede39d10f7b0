#pragma once
// The success metrics of Sec. VII: the critical relative distances E_rel^ao, E_rel^do, R_rel^dd,
// R_rel^ad, the defenders' speed ratio, capture (T_s) and breach of P.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "common/herding/herding_model.h"
#include "common/math/neighbour_grid.h"
#include "common/sim/team_assignment.h"
#include "common/sim/world.h"

namespace herding::core {

// xi / E, the ratio of Sec. VII, with E <= 0 (inside the rectangle's corners' contour) taken as
// touching: a huge finite ratio so every output stays a number.
double criticalRatio(double minimum, double actual);

struct SafetyRatios {
  double e_ao = 0.0;  // max_k xi_ok^m / E_ok^a
  double e_do = 0.0;  // max_k max_j xi_ok^{dj,m} / E_ok^dj
  double r_dd = 0.0;  // max_{j != l} R_d^{d,m} / R_dl^dj
  double r_ad = 0.0;  // max_j R_d^{a,m} / R_dj^a
};

// The ratios of one state (live defenders only). An obstacle ratio that is certainly below a rung
// of kMetricRatioLadder under the matching entry of `known` is not computed (it cannot raise that
// running maximum); with the default `known` every ratio is exact. `grid`, a grid of this
// state's live defenders, finds R_dd's closest pair in O(N) instead of looking at every pair.
SafetyRatios safetyRatios(const HerdingModel& model, const WorldState& state, const SafetyRatios& known = {},
                          const NeighbourGrid* grid = nullptr);

// An agent the world lost (its liveliness expired) or took back (restarted with the same id).
struct AgentEvent {
  std::string id;
  double time = 0.0;  // simulated time of the state in which it changed
};

// A standby world took the run over from a primary that went silent.
struct WorldTakeover {
  double time = 0.0;  // simulated time of the state it took over at
  std::int64_t step = 0;
  double wall_s = 0.0;  // wall-clock s from the old world's last state to the new one's first
};

// One attacker's outcome in a scenario with `attackers:`. Its ratios are its team's (Sec. VII's
// four, per team): E_ao of the attacker, R_ad of the attacker to every live defender, E_do of the
// team's defenders, R_dd of the team's defenders to every other live defender; maxima over the run,
// a defender counting for the team it was on at each state (a group's team for every member).
struct AttackerOutcome {
  std::string id;
  bool herded = false;
  std::optional<double> t_safe;
  std::optional<double> t_first_entry;
  bool breached = false;
  std::optional<double> t_breach;
  SafetyRatios max_ratio;
  std::vector<std::string> team;  // the defenders on its group's arc at the end, by rank
  std::string group;              // its group at the end, by its lead's id (attacker_groups.h)
};

struct RunSummary {
  std::string name;
  // Several attackers (a scenario with `attackers:`): herded means every one herded, T_s is the
  // last attacker's, breached any one's, and the ratios are the maxima over all agents.
  bool lists_attackers = false;
  std::vector<AttackerOutcome> attackers;
  bool success = false;
  bool completed = false;               // the run reached its duration (not interrupted or aborted)
  bool herded = false;                  // entered S and stayed there to the end
  std::optional<double> t_safe;         // T_s: start of the stay in S that lasts to the end
  std::optional<double> t_first_entry;  // first entry into S (equal to T_s if it never left)
  bool breached = false;                // the attacker entered P
  std::optional<double> t_breach;
  SafetyRatios max_ratio;
  double max_defender_speed_ratio = 0.0;  // commanded speed / v_max_d
  std::int64_t steps = 0;
  double duration = 0.0;
  std::int64_t rejected_commands = 0;          // non-finite or malformed commands (agent held still)
  std::int64_t late_commands = 0;              // real-time runs: a command for an older step was applied
  std::int64_t missing_commands = 0;           // real-time runs: no command yet, the agent held still
  std::vector<AgentEvent> lost_agents;         // agents that died during the run, in order
  std::vector<AgentEvent> rejoined_agents;     // agents that came back with the same id
  std::vector<WorldTakeover> world_takeovers;  // standby worlds that took the run over, in order
  bool has_dynamics = false;                   // some kind is not a single integrator (Scenario::hasDynamics)
  DynamicsClamps clamps;                       // then: the inputs the world bounded
};

// Accumulates the metrics over a run. Feed it every state, from the initial one on, and before
// each step the commands that make it (stepWorld does both).
class RunMonitor {
 public:
  RunMonitor(const Scenario& scenario, const HerdingModel& model);

  void observeState(const WorldState& state);
  // The commands applied to `state`: the commanded speed of each live defender with a finite
  // command, and every rejected command (rejectedCommand).
  void observeCommands(const WorldState& state, const StepCommands& commands);
  // Commands the world refused before they could apply (a step never published, an unknown id,
  // a writer outside the agent's partition).
  void countRejected(std::int64_t rejected) { summary_.rejected_commands += rejected; }
  void countLate(std::int64_t late) { summary_.late_commands += late; }
  void countMissing(std::int64_t missing) { summary_.missing_commands += missing; }
  void loseAgent(const std::string& id, double time) { summary_.lost_agents.push_back({id, time}); }
  void rejoinAgent(const std::string& id, double time) { summary_.rejoined_agents.push_back({id, time}); }
  void takeOver(const WorldTakeover& takeover) { summary_.world_takeovers.push_back(takeover); }
  DynamicsClamps& clamps() { return summary_.clamps; }

  // The summary so far, with success decided on what was seen.
  RunSummary summary() const;

 private:
  void observeDefenderCommand(const Vec2& commanded_velocity);

  void observeTeams(const WorldState& state);

  const HerdingModel* model_;
  double defender_max_speed_;
  std::int64_t steps_to_complete_;
  DefenderObservation defenders_;  // this state's defenders, for grid_
  NeighbourGrid grid_;
  double last_closest_ = std::numeric_limits<double>::infinity();
  RunSummary summary_;
  std::vector<bool> in_safe_;  // per attacker
  // The defenders' teams, as every defender computes them: for the per-team outcome.
  TeamCoordinator teams_;
  std::vector<std::string> defender_ids_;
};

// One step of the world with its accounting, the same in herd_sim and herd_world: the commands
// observed on the state they answer, the step applied, the new state observed.
void stepWorld(WorldState& state, const StepCommands& commands, const Scenario& scenario, RunMonitor& monitor);

}  // namespace herding::core
