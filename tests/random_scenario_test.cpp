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

}  // namespace
}  // namespace herding::core
