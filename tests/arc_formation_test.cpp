#include "common/herding/arc_formation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace herding::core {
namespace {

constexpr double kDeg = kPi / 180.0;

TEST(ArcFormation, OffsetsAreSymmetricAndSpanTheSpread) {
  for (int n = 2; n <= 7; ++n) {
    const double spread = 150.0 * kDeg;
    EXPECT_NEAR(arcOffset(1, n, spread), -0.5 * spread, 1e-12);
    EXPECT_NEAR(arcOffset(n, n, spread), 0.5 * spread, 1e-12);
    for (int j = 1; j <= n; ++j) {
      EXPECT_NEAR(arcOffset(j, n, spread), -arcOffset(n + 1 - j, n, spread), 1e-12);
    }
  }
  EXPECT_EQ(arcOffset(1, 1, 1.0), 0.0);
}

TEST(ArcFormation, MinimumSpreadOfThePaperIs78Degrees) {
  EXPECT_NEAR(minimumSpread(3, 0.2, 0.3) / kDeg, 77.88, 0.01);  // docs/paper.md: 77.9 deg
}

// docs/paper.md E1: Delta_S is the magnitude of the sum of the arc's unit repulsions.
TEST(ArcFormation, ArcMagnitudeIsTheNormOfTheSummedRepulsions) {
  for (int n = 2; n <= 8; ++n) {
    for (double spread_deg : {60.0, 100.0, 150.0, 200.0}) {
      const double spread = spread_deg * kDeg;
      if (spread >= kPi * (2.0 * n - 2.0) / n) continue;  // beyond it the repulsions cancel
      const double psi_prime = 0.3;
      Vec2 sum = Vec2::Zero();
      for (int j = 1; j <= n; ++j) sum -= unitFromAngle(arcAngle(psi_prime, arcOffset(j, n, spread)));
      EXPECT_NEAR(sum.norm(), arcMagnitude(n, spread), 1e-12);
      // ... and it points along psi' (docs/paper.md E1: the sign dropped in Eq. attackVectField2).
      EXPECT_NEAR(sum.normalized().dot(unitFromAngle(psi_prime)), 1.0, 1e-12);
    }
  }
}

// docs/paper.md G1: with the paper's values 80 deg violates the neighbour chord, 100 deg satisfies it.
TEST(ArcFormation, NeighbourChordDecidesTheSpread) {
  EXPECT_LT(neighbourChord(3, 80.0 * kDeg, 0.55), 0.4);
  EXPECT_GE(neighbourChord(3, 100.0 * kDeg, 0.55), 0.4);
  // The chord is the real distance between neighbours on the arc.
  const double spread = 100.0 * kDeg;
  const Vec2 a = goalPosition(Vec2::Zero(), 0.55, arcAngle(0.0, arcOffset(1, 3, spread)));
  const Vec2 b = goalPosition(Vec2::Zero(), 0.55, arcAngle(0.0, arcOffset(2, 3, spread)));
  EXPECT_NEAR((a - b).norm(), neighbourChord(3, spread, 0.55), 1e-12);
}

// Eq. (desiredDefVel) is the time derivative of Eq. (desiredDefPos).
TEST(ArcFormation, GoalVelocityIsTheDerivativeOfTheGoal) {
  const Vec2 r0(3, -2);
  const Vec2 v_a(0.6, 0.8);
  const double psi0 = 1.1;
  const double rate = -0.7;
  const double offset = 0.4;
  const double h = 1e-6;
  const auto goal = [&](double t) { return goalPosition(r0 + v_a * t, 0.55, arcAngle(psi0 + rate * t, offset)); };
  const Vec2 numeric = (goal(h) - goal(-h)) / (2.0 * h);
  const Vec2 analytic = goalVelocity(v_a, 0.55, arcAngle(psi0, offset), rate);
  EXPECT_NEAR((numeric - analytic).norm(), 0.0, 1e-8);
}

// docs/paper.md E2: solving Eq. (desired_psi_dash) for psi'.
TEST(ArcFormation, PsiPrimeSatisfiesEqDesiredPsiDash) {
  const double arc = arcMagnitude(3, 100.0 * kDeg);
  for (double psi : {-3.0, -1.2, 0.0, 0.5, 2.9}) {
    for (double gamma : {-2.0, 0.1, 1.5}) {
      for (double push : {0.0, 0.5, 1.0}) {
        const double pp = solvePsiPrime(psi, push, gamma, arc);
        EXPECT_NEAR(arc * std::sin(pp - psi), push * std::sin(psi - gamma), 1e-12);
        EXPECT_GT(std::cos(pp - psi), 0.0);  // the +psi branch
      }
    }
  }
}

// The slot in one call (one sine and cosine) is Eqs. (desiredDefPos) and (desiredDefVel) to the
// bit: the embedded and distributed runs' bytes rest on it.
TEST(ArcFormation, ArcSlotIsGoalPositionAndGoalVelocityToTheBit) {
  const Vec2 r_a(1.25, -3.5), v_a(-0.3, 0.7);
  for (int k = -400; k <= 400; ++k) {
    const double alpha = 0.0173 * k;
    const double rate = 0.01 * (k % 17);
    const ArcSlot slot = arcSlot(r_a, v_a, 13.87, alpha, rate);
    const Vec2 position = goalPosition(r_a, 13.87, alpha);
    const Vec2 velocity = goalVelocity(v_a, 13.87, alpha, rate);
    EXPECT_EQ(slot.position.x(), position.x());
    EXPECT_EQ(slot.position.y(), position.y());
    EXPECT_EQ(slot.velocity.x(), velocity.x());
    EXPECT_EQ(slot.velocity.y(), velocity.y());
  }
}

}  // namespace
}  // namespace herding::core
