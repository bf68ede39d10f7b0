#include "common/io/random_scenario.h"

#include <gtest/gtest.h>

#include "common/herding/scenario_checks.h"
#include "common/io/scenario_loader.h"

namespace herding::core {
namespace {

TEST(RandomScenario, EveryGeneratedScenarioPassesValidation) {
  for (int i = 0; i < 60; ++i) {
    const Scenario s = randomScenario(7, i);
    EXPECT_TRUE(validateScenario(s).empty()) << s.name;
    EXPECT_GE(s.defenderCount(), 3);
    EXPECT_LE(s.defenderCount(), 5);
    EXPECT_GE(s.obstacles.size(), 1u) << s.name;
    const double gap = (s.safe_area.center - s.protected_area.center).norm();
    EXPECT_GE(gap, 45.0);
    EXPECT_LE(gap, 70.0);
  }
}

TEST(RandomScenario, IsAFunctionOfSeedAndIndexOnly) {
  EXPECT_EQ(toYaml(randomScenario(3, 17)), toYaml(randomScenario(3, 17)));
  EXPECT_NE(toYaml(randomScenario(3, 17)), toYaml(randomScenario(3, 18)));
  EXPECT_NE(toYaml(randomScenario(3, 17)), toYaml(randomScenario(4, 17)));
}

// The several-attacker mix: every attacker 45-60 m from P; in about one layout in three a2 starts
// 3-10 m from a1 ("together"), otherwise every two are more than 10 m apart.
TEST(RandomScenario, AThirdOfSeveralAttackerLayoutsStartTwoTogether) {
  int together = 0;
  const int layouts = 300;
  for (int i = 0; i < layouts; ++i) {
    const Scenario s = randomScenario(1, i, 3);
    ASSERT_EQ(s.attackers.size(), 3u);
    for (const AttackerSpec& a : s.attackers) {
      EXPECT_GE(a.position.norm(), 45.0) << s.name;
      EXPECT_LE(a.position.norm(), 60.0) << s.name;
    }
    const double first_gap = (s.attackers[0].position - s.attackers[1].position).norm();
    if (first_gap <= 10.0) {
      ++together;
      EXPECT_GE(first_gap, 3.0) << s.name;
    }
    for (std::size_t a = 0; a < 3; ++a) {
      for (std::size_t b = a + 1; b < 3; ++b) {
        if (a == 0 && b == 1) continue;
        EXPECT_GT((s.attackers[a].position - s.attackers[b].position).norm(), 10.0) << s.name;
      }
    }
  }
  EXPECT_NEAR(together, layouts / 3, 25);
}

}  // namespace
}  // namespace herding::core
