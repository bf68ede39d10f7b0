#pragma once
// A herding scenario as written in scenarios/*.yaml, and its validation.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/math/blending.h"
#include "common/math/types.h"

namespace herding::core {

struct AttackerSpec {
  std::string id = "attacker";  // "attacker" for the one of `attacker:`, a1..aM for `attackers:`
  Vec2 position{0.0, 0.0};
  double radius = 0.1;           // rho_a
  double max_speed = 1.0;        // v_max_a
  double sensing_radius = 10.0;  // rho_a^s
};

struct DefenderTeamSpec {
  double radius = 0.1;           // rho_d
  double max_speed = 3.0;        // v_max_d
  double sensing_radius = 70.0;  // rho_d^s, round the protected area
  std::vector<Vec2> positions;   // d1..dN in this order
};

// How defenders approach their slots (docs/paper.md G6, G8, G9).
enum class Approach {
  kPaper,  // the paper's controller, as printed (with the errata)
  kSafe,   // + a detour round the attacker, P treated as an obstacle of F^f, T_s once formed
};

// Every tunable of the method. Defaults are the values of docs/paper.md that work for Sec. VII.
struct HerdingParams {
  Approach approach = Approach::kPaper;
  double spread_deg = 100.0;                    // Delta
  double formation_radius = 0.55;               // R_ad
  double safe_margin = 0.2;                     // R_safe
  double transition_time = 3.0;                 // Delta T_t
  double trap_eps = 0.01;                       // epsilon_s
  double k_d2 = 0.5;                            // exponent of the finite-time law
  double psi_prime_rate_max = 1.0;              // psi'_dot_max
  double deadlock_eps = 0.01;                   // epsilon_a
  Triplet attacker_defender{0.3, 0.6, 0.65};    // (R_d^{a,m}, R_bar_d^a, R_d^{a,u}), docs/paper.md E3
  Triplet defender_defender{0.2, 0.3, 0.4};     // (R_d^{d,m}, R_bar_d^d, R_d^{d,u})
  double formation_obstacle_bar_extra = 0.3;    // xi_bar at rho_f + R_safe + this
  double formation_obstacle_upper_extra = 1.5;  // xi^u at rho_f + R_safe + this
  Triplet defender_obstacle{0.1, 0.15, 0.25};   // margins off the rectangle's edge
  double attacker_obstacle_bar_extra = 0.5;     // R_bar^a_ok = R^{a,m}_ok + this
  double attacker_obstacle_upper_extra = 1.5;   // R^{a,u}_ok = R^{a,m}_ok + this (<= rho_a^s)
};

// How an agent kind moves (docs/architecture.md "Dynamics"). The agents command the paper's
// velocity; the robot's own tracking law (common/sim/agent_dynamics.h) turns it into the model's
// input, and the world integrates the model.
enum class DynamicsModel {
  kSingleIntegrator,  // r' = v, |v| <= max_speed: the paper's Eqs. (attackDyn1), (defendDyn1)
  kUnicycle,          // x' = v cos(theta), y' = v sin(theta), theta' = omega; |v|, |omega| bounded
  kDoubleIntegrator,  // r'' = a, |a| <= max_acceleration, |r'| <= max_speed
};

struct DynamicsSpec {
  DynamicsModel model = DynamicsModel::kSingleIntegrator;
  double max_turn_rate = 2.0;     // unicycle: |omega| bound, rad/s
  double offset = 0.05;           // unicycle: the point ahead of the axle the tracking law steers, m
  double initial_heading = 0.0;   // unicycle: theta at t = 0, rad (every agent of the kind)
  double max_acceleration = 2.0;  // double integrator: |a| bound, m/s^2

  bool isSingleIntegrator() const { return model == DynamicsModel::kSingleIntegrator; }
};

// What each agent sees of the others (never of itself, never the truth the world keeps): Gaussian
// position noise, a delay in steps and lost states, all drawn from `seed`, the agent and the step
// (common/sim/sensing.h).
struct SensingSpec {
  double position_sigma = 0.0;  // m, per axis
  int delay_steps = 0;
  double state_loss = 0.0;  // probability that a state never reaches an agent
  std::uint64_t seed = 1;

  bool ideal() const { return position_sigma == 0.0 && delay_steps == 0 && state_loss == 0.0; }
};

struct Scenario {
  std::string name;
  double dt = 0.01;
  double duration = 150.0;
  Circle protected_area;
  Circle safe_area;
  std::vector<Rectangle> obstacles;
  // One entry for a file with `attacker:` (id "attacker"), M entries for `attackers:`. Every
  // attacker shares radius, max_speed and sensing_radius (one attacker model; validateScenario).
  std::vector<AttackerSpec> attackers{AttackerSpec{}};
  DefenderTeamSpec defenders;
  HerdingParams herding;
  DynamicsSpec defender_dynamics;  // `dynamics.defenders`
  DynamicsSpec attacker_dynamics;  // `dynamics.attackers`: every attacker
  SensingSpec sensing;

  std::int64_t stepCount() const;
  // Some kind moves other than as the paper's single integrator.
  bool hasDynamics() const {
    return !defender_dynamics.isSingleIntegrator() || !attacker_dynamics.isSingleIntegrator();
  }
  bool hasUnicycles() const {
    return defender_dynamics.model == DynamicsModel::kUnicycle || attacker_dynamics.model == DynamicsModel::kUnicycle;
  }
  int defenderCount() const { return static_cast<int>(defenders.positions.size()); }
  int attackerCount() const { return static_cast<int>(attackers.size()); }
  // The attacker parameters every attacker shares.
  const AttackerSpec& attackerModel() const { return attackers.front(); }
  // Written as `attackers:` (a list): any scenario but the one attacker named "attacker".
  bool listsAttackers() const { return attackers.size() != 1 || attackers.front().id != "attacker"; }

  // Agents by slot, the order of every world state: the attackers in file order, then d1..dN.
  std::size_t agentCount() const { return attackers.size() + defenders.positions.size(); }
  std::string agentId(std::size_t slot) const;
  std::optional<std::size_t> slotOf(const std::string& id) const;
};

// "d1".."dN" for index 0..N-1.
std::string defenderId(int index);
// Whether `id` has the form of a defender's id: "d" and digits (d1, d17; also d0, d01, which no
// scenario has). Such an id is never an attacker's.
bool looksLikeDefenderId(const std::string& id);
// "a1".."aM" for index 0..M-1: the ids of `attackers:` entries without an `id`.
std::string listedAttackerId(int index);
inline const char* kAttackerId = "attacker";

// Team sizes for `defenders` live defenders and `attackers` attackers with a team: as equal as
// possible (floor and ceil of N / M). Every size the split can give for the scenario's N and M.
std::vector<int> balancedTeamSizes(int defenders, int attackers);
inline constexpr int kMinimumTeamSize = 2;  // the arc formation needs two defenders

// A violated rule: the dotted key it is about and what is wrong, with the numbers.
struct Violation {
  std::string key;
  std::string message;
};

}  // namespace herding::core
