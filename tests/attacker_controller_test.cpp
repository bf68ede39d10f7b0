#include "common/herding/attacker_controller.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/herding/arc_formation.h"
#include "test_support.h"

namespace herding::core {
namespace {

TEST(AttackerController, RunsStraightAtTheProtectedAreaAtFullSpeedWhenAlone) {
  const AttackerModel& model = testing::paperModel().attacker;
  AttackerController attacker(model, {});
  const Vec2 v = attacker.command(Vec2(30, 40), {});
  EXPECT_NEAR(v.norm(), model.max_speed, 1e-12);
  EXPECT_NEAR(v.normalized().dot(Vec2(-30, -40).normalized()), 1.0, 1e-12);
}

TEST(AttackerController, IsRepelledByACloseDefender) {
  const AttackerModel& model = testing::paperModel().attacker;
  const Vec2 r_a(30, 40);
  // Inside R_bar the defender's repulsion replaces the attraction entirely (sigma = 1).
  const Vec2 f = attackerField(model, {}, r_a, {Vec2(30, 39.5)});
  EXPECT_NEAR(f.normalized().dot(Vec2(0, 1)), 1.0, 1e-12);
}

// docs/paper.md E2: psi' = psi + asin((F_o/Delta_S) sin(psi - gamma)) makes F^a point along +psi
// when the defenders sit on the arc at alpha_j = psi' + pi + Delta_j.
TEST(AttackerController, ArcAtPsiPrimeSteersTheAttackerAlongPsi) {
  const HerdingModel& m = testing::paperModel();
  const int count = 3;
  const double spread = m.defender.spread;
  int checked = 0;
  for (const ObstacleModel& o : m.obstacles) {
    for (int i = 0; i < 24; ++i) {
      // Points inside the attacker's blending zone of this obstacle.
      const double radius = 0.5 * (o.attacker_distances.bar + o.attacker_distances.upper);
      const Vec2 r_a = o.rect.center + radius * unitFromAngle(2.0 * kPi * i / 24.0);
      const ObstaclePush push = attackerObstaclePush(m.obstacles, r_a, m.attacker.sensing_radius);
      const double magnitude = push.sum.norm();
      if (magnitude == 0.0) continue;
      for (double psi : {-2.5, -1.0, 0.0, 0.7, 2.0, 3.0}) {
        const double psi_prime =
            solvePsiPrime(psi, magnitude, std::atan2(push.sum.y(), push.sum.x()), arcMagnitude(count, spread));
        std::vector<Vec2> arc;
        for (int j = 1; j <= count; ++j) {
          arc.push_back(
              goalPosition(r_a, m.defender.formation_radius, arcAngle(psi_prime, arcOffset(j, count, spread))));
        }
        const Vec2 f = attackerField(m.attacker, m.obstacles, r_a, arc);
        EXPECT_NEAR(f.normalized().dot(unitFromAngle(psi)), 1.0, 1e-9) << psi;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

// Eq. (attack_control): where F^a vanishes the attacker turns by epsilon_a from its last heading.
TEST(AttackerController, LeavesADeadlockByTurningEpsilon) {
  const AttackerModel& model = testing::paperModel().attacker;
  AttackerController attacker(model, {});
  const Vec2 r_a(0, 5);
  const std::vector<Vec2> pinch = {Vec2(0.4, 5), Vec2(-0.4, 5)};  // both sigma = 1, opposite
  ASSERT_NEAR(attackerField(model, {}, r_a, pinch).norm(), 0.0, 1e-15);
  const Vec2 free_run = attacker.command(r_a, {});
  const double heading = std::atan2(free_run.y(), free_run.x());
  const Vec2 first = attacker.command(r_a, pinch);
  const Vec2 second = attacker.command(r_a, pinch);
  EXPECT_NEAR(first.norm(), model.max_speed, 1e-12);
  EXPECT_NEAR(std::atan2(first.y(), first.x()), heading + model.deadlock_eps, 1e-12);
  EXPECT_NEAR(std::atan2(second.y(), second.x()), heading + 2.0 * model.deadlock_eps, 1e-12);
}

}  // namespace
}  // namespace herding::core
