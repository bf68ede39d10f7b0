#pragma once
// The attacker's vector field and control: Eqs. (attackVectField1) and (attack_control).
#include <vector>

#include "common/herding/obstacle_model.h"
#include "common/math/blending.h"
#include "common/math/types.h"

namespace herding::core {

struct AttackerModel {
  Vec2 target{0.0, 0.0};       // r_p, the centre of the protected area
  double max_speed = 1.0;      // v_max_a: the attacker always moves at this speed (Sec. VII)
  double sensing_radius = 10;  // rho_a^s
  double deadlock_eps = 0.01;  // epsilon_a of Eq. (attack_control)
  Triplet defender_triplet;    // (R_d^{a,m}, R_bar_d^a, R_d^{a,u}), docs/paper.md E3
};

// The obstacle part of Eq. (attackVectField1): the attacker models each obstacle it senses as a
// disc round r_ok. `sum` is bar F_o^a [C(gamma), S(gamma)] of Eq. (attackVectField3).
struct ObstaclePush {
  Vec2 sum{0.0, 0.0};  // sum_k sigma_ok^a F_ok^a
  double keep = 1.0;   // prod_k (1 - sigma_ok^a)
};
ObstaclePush attackerObstaclePush(const std::vector<ObstacleModel>& obstacles, const Vec2& r_a, double sensing_radius);

// Eq. (attackVectField1) at r_a with the live defenders' positions.
Vec2 attackerField(const AttackerModel& model, const std::vector<ObstacleModel>& obstacles, const Vec2& r_a,
                   const std::vector<Vec2>& defenders);

// Eq. (attack_control): moves along F^a at full speed; where F^a vanishes it turns by epsilon_a
// from its previous heading to leave the deadlock.
class AttackerController {
 public:
  AttackerController(const AttackerModel& model, const std::vector<ObstacleModel>& obstacles);

  Vec2 command(const Vec2& r_a, const std::vector<Vec2>& defenders);

 private:
  AttackerModel model_;
  std::vector<ObstacleModel> obstacles_;
  double heading_ = 0.0;  // theta^-: the heading of the previous command
};

}  // namespace herding::core
