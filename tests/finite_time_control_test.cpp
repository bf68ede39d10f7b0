#include "common/herding/finite_time_control.h"

#include <gtest/gtest.h>

#include <cmath>

namespace herding::core {
namespace {

// docs/paper.md: with v_d = 3, v_a = 1, R_ad = 0.55, psi'_max = 1, k_d2 = 0.5.
FiniteTimeGains paperGains() { return finiteTimeGains(3.0, 1.0, 0.55, 1.0, 0.5); }

TEST(FiniteTimeControl, GainsMatchThePaperNotes) {
  const FiniteTimeGains g = paperGains();
  EXPECT_NEAR(g.k_d0, 1.45, 1e-12);
  EXPECT_NEAR(g.e_t, 1.0887, 1e-4);
  EXPECT_NEAR(g.k_d1, 1.1067, 1e-4);
  EXPECT_NEAR(1.0 - std::pow(std::tanh(g.e_t), 2), g.k_d2 * std::tanh(g.e_t) / g.e_t, 1e-12);
}

// Eq. (defendCont0) is C^1 in |e| at e_t: that is what fixes k_d1 and e_t.
TEST(FiniteTimeControl, SpeedIsContinuouslyDifferentiableAtTheSwitch) {
  for (double k2 : {0.2, 0.5, 0.8}) {
    const FiniteTimeGains g = finiteTimeGains(3.0, 1.0, 0.55, 1.0, k2);
    const auto speed = [&](double e) { return finiteTimeVelocity(Vec2(e, 0), Vec2(-1, 0), g).norm(); };
    const double h = 1e-6;
    EXPECT_NEAR(speed(g.e_t - 1e-12), speed(g.e_t + 1e-12), 1e-9);
    EXPECT_NEAR((speed(g.e_t) - speed(g.e_t - h)) / h, (speed(g.e_t + 2 * h) - speed(g.e_t + h)) / h, 1e-4);
  }
}

TEST(FiniteTimeControl, IsBoundedByKd0AndZeroWithoutAField) {
  const FiniteTimeGains g = paperGains();
  for (double e : {0.0, 0.01, 1.0, 5.0, 1e6}) {
    EXPECT_LE(finiteTimeVelocity(Vec2(e, 0), Vec2(-1, 0), g).norm(), g.k_d0 + 1e-12);
  }
  EXPECT_EQ(finiteTimeVelocity(Vec2(1, 0), Vec2::Zero(), g), Vec2::Zero());
}

// Theorem 3: free of conflicts, e' = v^0 with F^dj = -e reaches e = 0 within the finite time of
// the proof (Case 2 then Case 1), and not much sooner: the bound is the exact integral.
TEST(FiniteTimeControl, ErrorReachesZeroWithinTheTheoremsFiniteTime) {
  const FiniteTimeGains g = paperGains();
  for (double e0 : {0.05, 0.5, 1.0, 2.0, 5.0, 20.0}) {
    const double bound = settlingTime(e0, g);
    Vec2 e(e0 * 0.6, -e0 * 0.8);
    const double dt = 1e-5;
    double t = 0.0;
    while (e.norm() > 1e-6 && t < 2.0 * bound + 1.0) {
      e += dt * finiteTimeVelocity(e, -e, g);
      t += dt;
    }
    EXPECT_LE(t, bound * 1.001 + 1e-3) << "e0 = " << e0;
    EXPECT_GE(t, bound * 0.99 - 1e-3) << "e0 = " << e0;
    if (e0 > g.e_t) {
      // The paper's bound of Case 2 with the factor 1/k_d0 restored is never below the real time.
      const double paper_case2 = e0 / (g.k_d0 * std::tanh(e0)) * std::log(e0 * e0 / (g.e_t * g.e_t));
      EXPECT_GE(paper_case2 + 1e-9, std::log(std::sinh(e0) / std::sinh(g.e_t)) / g.k_d0);
    }
  }
}

}  // namespace
}  // namespace herding::core
