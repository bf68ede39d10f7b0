#include "common/herding/dynamics_governor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/herding/herding_model.h"
#include "test_support.h"

namespace herding::core {
namespace {

DynamicsSpec model(DynamicsModel m) {
  DynamicsSpec d;
  d.model = m;
  d.max_turn_rate = 2.0;
  d.max_acceleration = 2.0;
  return d;
}

// Obstacle 2 of the paper: 2 m x 2 m round (11, 5).
const ObstacleModel& obstacle() { return testing::paperModel().obstacles[2]; }

// Approaching the west face head-on from `gap` m beyond the upper level, at 3 m/s.
TEST(DynamicsGovernor, BoundsTheApproachSpeedToWhatTheModelClears) {
  const std::vector<ObstacleModel> obstacles{obstacle()};
  const Vec2 r(11.0 - 1.0 - 1.0, 5.0);  // 1 m west of the face
  const Vec2 towards(3.0, 0.0), along(0.0, 3.0), away(-3.0, 0.0);
  const DynamicsSpec si = model(DynamicsModel::kSingleIntegrator);
  EXPECT_EQ(boundApproachSpeed(towards, r, obstacles, 5.0, si), towards);
  for (const DynamicsModel m : {DynamicsModel::kUnicycle, DynamicsModel::kDoubleIntegrator}) {
    const DynamicsSpec d = model(m);
    const Vec2 bounded = boundApproachSpeed(towards, r, obstacles, 5.0, d);
    EXPECT_LT(bounded.x(), 3.0);
    EXPECT_GT(bounded.x(), 0.0);
    EXPECT_NEAR(bounded.y(), 0.0, 1e-12);
    // Along the face and away from it nothing is bounded.
    EXPECT_NEAR((boundApproachSpeed(along, r, obstacles, 5.0, d) - along).norm(), 0.0, 1e-12);
    EXPECT_EQ(boundApproachSpeed(away, r, obstacles, 5.0, d), away);
    // Closer, slower; beyond the reach, free.
    const Vec2 closer = boundApproachSpeed(towards, Vec2(r.x() + 0.5, r.y()), obstacles, 5.0, d);
    EXPECT_LT(closer.x(), bounded.x());
    EXPECT_EQ(boundApproachSpeed(towards, Vec2(r.x() - 10.0, r.y()), obstacles, 5.0, d), towards);
  }
  EXPECT_EQ(clearableApproachSpeed(model(DynamicsModel::kDoubleIntegrator), 2.0), 2.0);  // sqrt(a gap)
  EXPECT_EQ(clearableApproachSpeed(model(DynamicsModel::kUnicycle), 0.5), 1.0);          // omega gap
  EXPECT_EQ(clearableApproachSpeed(model(DynamicsModel::kUnicycle), -0.5), 0.0);
}

// Relative to the other agent: chasing one that runs away as fast is not approaching.
TEST(DynamicsGovernor, BoundsTheRelativeApproachToAnotherAgent) {
  const DynamicsSpec d = model(DynamicsModel::kDoubleIntegrator);
  const std::vector<Vec2> others{{1.0, 0.0}};
  const std::vector<bool> alive{true};
  const Vec2 v(3.0, 0.0);
  EXPECT_EQ(boundRelativeApproach(v, {0.0, 0.0}, others, {Vec2(3.0, 0.0)}, alive, -1, 0.4, 5.0, d), v);
  const Vec2 bounded = boundRelativeApproach(v, {0.0, 0.0}, others, {Vec2::Zero()}, alive, -1, 0.4, 5.0, d);
  EXPECT_NEAR(bounded.x(), std::sqrt(2.0 * 0.6), 1e-12);
  // Itself and the dead are skipped.
  EXPECT_EQ(boundRelativeApproach(v, {0.0, 0.0}, others, {Vec2::Zero()}, alive, 0, 0.4, 5.0, d), v);
  EXPECT_EQ(boundRelativeApproach(v, {0.0, 0.0}, others, {Vec2::Zero()}, {false}, -1, 0.4, 5.0, d), v);
}

}  // namespace
}  // namespace herding::core
