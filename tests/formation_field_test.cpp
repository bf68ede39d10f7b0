#include "common/herding/formation_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_support.h"

namespace herding::core {
namespace {

const Vec2& safeCenter() { return testing::paperModel().safe_area.center; }

FieldSample sample(double x, double y) {
  return formationField(testing::paperModel().obstacles, safeCenter(), Vec2(x, y));
}

bool insideMinimum(const Vec2& r) {
  for (const ObstacleModel& o : testing::paperModel().obstacles) {
    if (superEllipticDistance(o.shape, r) <= o.formation_levels.lower) return true;
  }
  return false;
}

// The spot values of docs/paper.md for the paper's scenario.
TEST(FormationField, MatchesThePaperNotesSpotValues) {
  const FieldSample a = sample(15, 37);
  EXPECT_NEAR(a.field.x(), -0.656179, 1e-6);
  EXPECT_NEAR(a.field.y(), 0.754606, 1e-6);
  EXPECT_EQ(a.sigma, 0.0);
  const FieldSample b = sample(15, 38.6);
  EXPECT_NEAR(b.field.x(), -0.809743, 1e-6);
  EXPECT_NEAR(b.field.y(), 0.094503, 1e-6);
  EXPECT_NEAR(b.sigma, 0.556439, 1e-6);
  const FieldSample c = sample(9, 19.2);
  EXPECT_NEAR(c.field.x(), -0.982014, 1e-6);
  EXPECT_NEAR(c.field.y(), 0.188806, 1e-6);
  EXPECT_EQ(c.sigma, 1.0);
}

// Theorem 2: |F^f| = 1 where sigma is 0 or 1, and F^f never vanishes in W_s but at r_s.
TEST(FormationField, IsUnitWhereUnblendedAndNeverVanishesOutsideOm) {
  double smallest = 1.0;
  long blended = 0;
  for (double x = -20.0; x <= 35.0; x += 0.05) {
    for (double y = -10.0; y <= 75.0; y += 0.05) {
      const Vec2 r(x, y);
      if (insideMinimum(r) || (r - safeCenter()).norm() < 1e-3) continue;
      const FieldSample s = formationField(testing::paperModel().obstacles, safeCenter(), r);
      const double norm = s.field.norm();
      if (s.sigma == 0.0 || s.sigma == 1.0) {
        ASSERT_NEAR(norm, 1.0, 1e-12) << x << "," << y;
      } else {
        ++blended;
      }
      smallest = std::min(smallest, norm);
    }
  }
  EXPECT_GT(blended, 10000);  // the grid does sample the blending zones densely
  EXPECT_GT(smallest, 0.1) << "smallest |F^f| on the grid";
  RecordProperty("smallest_field_norm", std::to_string(smallest));
}

// Theorem 2: the field is a safe and globally attractive plan: integral curves from anywhere
// outside O^m reach S without entering O^m.
TEST(FormationField, IntegralCurvesReachTheSafeAreaWithoutEnteringOm) {
  const double step = 0.02;
  int starts = 0;
  for (double x0 = -20.0; x0 <= 35.0; x0 += 2.5) {
    for (double y0 = -10.0; y0 <= 75.0; y0 += 2.5) {
      Vec2 r(x0, y0);
      if (insideMinimum(r)) continue;
      ++starts;
      bool reached = false;
      for (int k = 0; k < 20000 && !reached; ++k) {
        r += step * unitOrZero(formationField(testing::paperModel().obstacles, safeCenter(), r).field);
        ASSERT_FALSE(insideMinimum(r)) << "from " << x0 << "," << y0 << " entered O^m at " << r.transpose();
        reached = (r - safeCenter()).norm() < testing::paperModel().safe_area.radius;
      }
      EXPECT_TRUE(reached) << "from " << x0 << "," << y0;
    }
  }
  EXPECT_GT(starts, 700);
}

TEST(FormationField, AttractiveFieldVanishesOnlyAtTheSafeCentre) {
  EXPECT_EQ(attractiveField(safeCenter(), safeCenter()), Vec2::Zero());
  EXPECT_NEAR(attractiveField(Vec2(3, 4), Vec2::Zero()).norm(), 1.0, 1e-15);
}

// Eq. (fieldAngle): on the ray towards the target the field points straight at it; across the
// opposite ray it flips by pi (the split, docs/paper.md E5).
TEST(FormationField, RepulsiveFieldPointsAtTheTargetAndSplitsBehind) {
  for (const ObstacleModel& o : testing::paperModel().obstacles) {
    const Vec2 towards = unitOrZero(safeCenter() - o.rect.center);
    const Vec2 r = o.rect.center + 4.0 * towards;
    EXPECT_NEAR(unitFromAngle(repulsiveFieldAngle(o.shape, r, o.safe_bearing)).dot(towards), 1.0, 1e-12);
    const Vec2 normal(-towards.y(), towards.x());
    const Vec2 behind = o.rect.center - 4.0 * towards;
    const Vec2 left = unitFromAngle(repulsiveFieldAngle(o.shape, behind + 1e-6 * normal, o.safe_bearing));
    const Vec2 right = unitFromAngle(repulsiveFieldAngle(o.shape, behind - 1e-6 * normal, o.safe_bearing));
    EXPECT_NEAR(left.dot(right), -1.0, 1e-4);
    // Both halves flow away from the split ray, round their own side.
    EXPECT_GT(left.dot(normal), 0.0);
    EXPECT_LT(right.dot(normal), 0.0);
  }
}

}  // namespace
}  // namespace herding::core
