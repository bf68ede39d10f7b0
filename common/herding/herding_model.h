#pragma once
// Everything the controllers need, derived once from a validated scenario.
#include <vector>

#include "common/herding/attacker_controller.h"
#include "common/herding/finite_time_control.h"
#include "common/herding/obstacle_model.h"
#include "common/scenario/scenario.h"

namespace herding::core {

// How attackers are grouped and a group's arc sized (common/herding/attacker_groups.h).
struct AttackerGrouping {
  double join_distance = 3.0;             // m: attackers closer than this join one group
  double split_distance = 4.0;            // m: a group's members stay together while closer than this
  double group_spread = 4.0 * kPi / 3.0;  // rad: a group's arc spans at least this (the scenario's Delta if more)
  double chord_target = 0.55;             // m: a group arc's neighbour chord when its slots are (re)counted
  double chord_max = 1.0;                 // m: and the most it may grow to, below 2 R_bar_d^a = 1.2
  double second_row_gap = 0.8;            // m: a group's second row beyond its arc (> R_d^{a,u} - R_ad + R_d^{d,u})
};

struct DefenderModel {
  double max_speed = 3.0;
  double radius = 0.1;
  double sensing_radius = 70.0;    // rho_d^s round r_p (docs/paper.md G2: latched once sensed)
  double formation_radius = 0.55;  // R_ad
  double spread = 0.0;             // Delta, rad
  double transition_time = 3.0;    // Delta T_t
  double trap_eps = 0.01;          // epsilon_s
  Triplet defender_triplet;        // (R_d^{d,m}, R_bar_d^d, R_d^{d,u})
  FiniteTimeGains gains;
  double rate_step = 1e-3;          // s: half-width of the central difference for psi'_dot
  double psi_prime_rate_max = 1.0;  // psi'_dot_max of Sec. VI (k_d0 assumes it); enforced with several attackers
  Approach approach = Approach::kPaper;
  Triplet attacker_avoidance;         // safe approach: defenders flow round the attacker inside this
  double formation_tolerance = 0.05;  // safe approach: T_s counts once every |e_j| is below this
  AttackerGrouping grouping;          // several attackers
  DynamicsSpec dynamics;              // the scenario's dynamics.defenders
  bool bound_psi_prime_rate = false;  // |psi'_dot| <= psi'_dot_max with one attacker too (defender_controller.cpp)
  double obstacle_clear_reach = 5.0;  // m off a rectangle: farther obstacles bound nothing (dynamics_governor.h)
  double attacker_keep_off = 0.4;     // m: R_d^{a,m} + 0.1, what dynamics_governor.h keeps off an attacker
};

// Safe approach: P as an obstacle of the formation field (this project's remedy for docs/paper.md G8), in distance from
// r_p.
struct ProtectedZone {
  bool active = false;
  Triplet distances;   // sigma 1 up to bar, 0 from upper
  SuperEllipse shape;  // a circle round r_p (n = 1), for the field angle of Eq. (fieldAngle)
  TargetBearing safe_bearing;
};

struct HerdingModel {
  Circle protected_area;
  Circle safe_area;
  std::vector<ObstacleModel> obstacles;
  AttackerModel attacker;
  DefenderModel defender;
  ProtectedZone protected_zone;
};

// rho_f + R_safe: how far the formation keeps its centre from an obstacle's edge (Sec. V).
double formationInflation(const HerdingParams& herding, double defender_radius);

// Builds the model; the scenario must have passed validateScenario().
HerdingModel buildHerdingModel(const Scenario& scenario);

}  // namespace herding::core
