#include "common/herding/attacker_controller.h"

#include <cmath>

namespace herding::core {

ObstaclePush attackerObstaclePush(const std::vector<ObstacleModel>& obstacles, const Vec2& r_a, double sensing_radius) {
  ObstaclePush push;
  for (const ObstacleModel& o : obstacles) {
    const Vec2 away = r_a - o.rect.center;
    const double distance = away.norm();
    if (distance > sensing_radius) continue;  // k not in N_ao
    const double sigma = blend(distance, o.attacker_distances);
    if (sigma <= 0.0) continue;
    push.keep *= 1.0 - sigma;
    push.sum += sigma * unitOrZero(away);  // F_ok^a = -(r_ok - r_a)/|r_ok - r_a|
  }
  return push;
}

// Eq. (attackVectField1).
Vec2 attackerField(const AttackerModel& model, const std::vector<ObstacleModel>& obstacles, const Vec2& r_a,
                   const std::vector<Vec2>& defenders) {
  const ObstaclePush push = attackerObstaclePush(obstacles, r_a, model.sensing_radius);
  double keep = push.keep;
  Vec2 repulsion = push.sum;
  for (const Vec2& r_d : defenders) {
    const Vec2 away = r_a - r_d;
    const double distance = away.norm();
    if (distance > model.sensing_radius) continue;  // j not in N_ad
    const double sigma = blend(distance, model.defender_triplet);
    if (sigma <= 0.0) continue;
    keep *= 1.0 - sigma;
    repulsion += sigma * unitOrZero(away);  // F_dj^a
  }
  return keep * unitOrZero(model.target - r_a) + repulsion;  // F_p^a
}

AttackerController::AttackerController(const AttackerModel& model, const std::vector<ObstacleModel>& obstacles)
    : model_(model), obstacles_(obstacles) {}

// Eq. (attack_control) with |v_a| = v_max_a.
Vec2 AttackerController::command(const Vec2& r_a, const std::vector<Vec2>& defenders) {
  const Vec2 field = attackerField(model_, obstacles_, r_a, defenders);
  constexpr double kVanishing = 1e-12;
  if (field.norm() > kVanishing) {
    heading_ = std::atan2(field.y(), field.x());
  } else {
    heading_ += model_.deadlock_eps;
  }
  return model_.max_speed * unitFromAngle(heading_);
}

}  // namespace herding::core
