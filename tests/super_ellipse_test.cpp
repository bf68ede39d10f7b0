#include "common/math/super_ellipse.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/math/angles.h"
#include "test_support.h"

namespace herding::core {
namespace {

TEST(SuperEllipse, DistanceIsZeroAtTheRectanglesCorners) {
  for (const ObstacleModel& o : testing::paperModel().obstacles) {
    const Vec2 half(0.5 * o.rect.width, 0.5 * o.rect.height);
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Vec2 corner = o.rect.center + Vec2(sx * half.x(), sy * half.y());
        EXPECT_NEAR(superEllipticDistance(o.shape, corner), 0.0, 1e-12);
      }
    }
  }
}

TEST(SuperEllipse, DistanceIsXiMAtTheInflatedCorners) {
  const double inflation = formationInflation(testing::paperScenario().herding, 0.1);
  EXPECT_DOUBLE_EQ(inflation, 0.85);  // rho_f + R_safe = 0.55 + 0.1 + 0.2
  for (const ObstacleModel& o : testing::paperModel().obstacles) {
    const Vec2 corner = o.rect.center + Vec2(0.5 * o.rect.width + inflation, 0.5 * o.rect.height + inflation);
    EXPECT_NEAR(superEllipticDistance(o.shape, corner), o.formation_levels.lower, 1e-12);
  }
}

TEST(SuperEllipse, ExponentIsTheFixedPointOfEqSuperQuadCont2) {
  for (const ObstacleModel& o : testing::paperModel().obstacles) {
    const double n = o.shape.n;
    EXPECT_NEAR(n, 1.0 / (1.0 - std::exp(-inflationLevel(o.rect, 0.85, n))), 1e-12);
    // docs/paper.md: n_ok ranges 1.07..1.23 for the paper's obstacles.
    EXPECT_GT(n, 1.06);
    EXPECT_LT(n, 1.24);
  }
}

TEST(SuperEllipse, TangentIsTangentToTheContourAndCounterClockwise) {
  for (const ObstacleModel& o : testing::paperModel().obstacles) {
    for (int i = 0; i < 360; ++i) {
      const double beta = 2.0 * kPi * (i + 0.5) / 360.0;
      const Vec2 point = o.rect.center + 3.0 * unitFromAngle(beta);
      const double level = superEllipticDistance(o.shape, point);
      const Vec2 tangent = unitFromAngle(tangentAngle(o.shape, beta));
      const double h = 1e-6;
      // Moving along the tangent keeps E constant to first order ...
      EXPECT_NEAR((superEllipticDistance(o.shape, point + h * tangent) - level) / h, 0.0, 1e-4);
      // ... and turns counter-clockwise round the centre (docs/paper.md E5).
      const Vec2 radial = point - o.rect.center;
      EXPECT_GT(radial.x() * tangent.y() - radial.y() * tangent.x(), 0.0);
    }
  }
}

TEST(Angles, WrapIntoTheirRanges) {
  for (double a : {-7.0, -kPi, -1e-17, 0.0, 1.0, kPi, 2.0 * kPi, 13.0}) {
    const double w = wrapTwoPi(a);
    EXPECT_GE(w, 0.0);
    EXPECT_LT(w, 2.0 * kPi);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    const double p = wrapPi(a);
    EXPECT_GE(p, -kPi);
    EXPECT_LT(p, kPi);
    EXPECT_NEAR(std::sin(p), std::sin(a), 1e-12);
  }
}

}  // namespace
}  // namespace herding::core
