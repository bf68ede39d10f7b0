#include "common/math/blending.h"

#include <gtest/gtest.h>

namespace herding::core {
namespace {

const Triplet kTriplets[] = {{0.3, 0.6, 0.65}, {0.2, 0.3, 0.4}, {0.0, 1.0, 5.0}, {2.0, 2.0, 9.0}};

TEST(Blending, IsOneUpToBarAndZeroFromUpper) {
  for (const Triplet& t : kTriplets) {
    EXPECT_EQ(blend(t.lower - 1.0, t), 1.0);  // docs/paper.md E9: 1 below delta^m
    EXPECT_EQ(blend(t.lower, t), 1.0);
    EXPECT_EQ(blend(t.bar, t), 1.0);
    EXPECT_EQ(blend(t.upper, t), 0.0);
    EXPECT_EQ(blend(t.upper + 1.0, t), 0.0);
  }
}

TEST(Blending, MatchesThePapersCubicCoefficients) {
  for (const Triplet& t : kTriplets) {
    const CubicCoefficients c = blendCoefficients(t);
    for (int i = 1; i < 100; ++i) {
      const double d = t.bar + (t.upper - t.bar) * i / 100.0;
      EXPECT_NEAR(blend(d, t), ((c.a * d + c.b) * d + c.c) * d + c.d, 1e-9) << d;
    }
  }
}

TEST(Blending, IsContinuouslyDifferentiableAndMonotone) {
  for (const Triplet& t : kTriplets) {
    const double h = 1e-7 * (t.upper - t.bar);
    // One-sided slopes at both joints vanish, as do the flat pieces' slopes.
    for (double joint : {t.bar, t.upper}) {
      EXPECT_NEAR((blend(joint + h, t) - blend(joint, t)) / h, 0.0, 1e-5);
      EXPECT_NEAR((blend(joint, t) - blend(joint - h, t)) / h, 0.0, 1e-5);
    }
    double previous = 1.0;
    for (int i = 0; i <= 1000; ++i) {
      const double value = blend(t.bar + (t.upper - t.bar) * i / 1000.0, t);
      EXPECT_LE(value, previous + 1e-15);
      EXPECT_GE(value, 0.0);
      previous = value;
    }
  }
}

TEST(Blending, RejectsMisorderedTriplets) {
  EXPECT_TRUE(isValidTriplet({0.3, 0.6, 0.65}));
  EXPECT_FALSE(isValidTriplet({0.3, 0.8, 0.65}));  // docs/paper.md E3: the paper's literal values
  EXPECT_FALSE(isValidTriplet({0.5, 0.4, 0.65}));
}

}  // namespace
}  // namespace herding::core
