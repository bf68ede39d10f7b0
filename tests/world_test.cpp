#include "common/sim/world.h"

#include <gtest/gtest.h>

#include <limits>

#include "test_support.h"

namespace herding::core {
namespace {

TEST(World, ClampsSpeedsToTheAgentsMaximum) {
  EXPECT_EQ(clampSpeed(Vec2(0.3, 0.4), 1.0), Vec2(0.3, 0.4));
  EXPECT_NEAR(clampSpeed(Vec2(30, 40), 3.0).norm(), 3.0, 1e-12);
  EXPECT_NEAR(clampSpeed(Vec2(30, 40), 3.0).normalized().dot(Vec2(0.6, 0.8)), 1.0, 1e-12);
}

TEST(World, IntegratesClampedCommandsWithEulerSteps) {
  const Scenario& s = testing::paperScenario();
  WorldState state = initialState(s);
  StepCommands c;
  c.attackers = {Vec2(10, 0)};  // 10 m/s asked, 1 m/s allowed
  c.defenders = {Vec2(0, 1), Vec2(0, 0), Vec2(-100, 0)};
  advanceWorld(state, c, s);
  EXPECT_EQ(state.step, 1);
  EXPECT_DOUBLE_EQ(state.time, 0.01);
  EXPECT_NEAR((state.attackers[0].position - Vec2(20.01, 48)).norm(), 0.0, 1e-12);
  EXPECT_EQ(state.attackers[0].velocity, Vec2(1, 0));
  EXPECT_NEAR((state.defenders[2].velocity - Vec2(-3, 0)).norm(), 0.0, 1e-12);
}

TEST(World, RejectsNonFiniteCommandsAndHoldsTheAgentStill) {
  const Scenario& s = testing::paperScenario();
  WorldState state = initialState(s);
  StepCommands c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.attackers = {Vec2(nan, 0)};
  c.defenders = {Vec2(std::numeric_limits<double>::infinity(), 0), Vec2(1, 0), Vec2(0, 0)};
  EXPECT_TRUE(rejectedCommand(state, c, 0));
  EXPECT_TRUE(rejectedCommand(state, c, 1));
  EXPECT_FALSE(rejectedCommand(state, c, 2));
  EXPECT_FALSE(rejectedCommand(state, c, 3));
  advanceWorld(state, c, s);
  EXPECT_EQ(state.attackers[0].position, s.attackers[0].position);
  EXPECT_EQ(state.attackers[0].velocity, Vec2::Zero());
  EXPECT_EQ(state.defenders[0].position, s.defenders.positions[0]);
  EXPECT_NE(state.defenders[1].position, s.defenders.positions[1]);
}

TEST(World, DeadAgentsHoldStillAndLeaveTheArc) {
  const Scenario& s = testing::paperScenario();
  WorldState state = initialState(s);
  state.defenders[1].alive = false;
  StepCommands c;
  c.defenders = {Vec2(1, 0), Vec2(std::numeric_limits<double>::quiet_NaN(), 0), Vec2(1, 0)};
  EXPECT_FALSE(rejectedCommand(state, c, 2));  // a dead agent's command is neither applied nor counted
  advanceWorld(state, c, s);
  EXPECT_EQ(state.defenders[1].position, s.defenders.positions[1]);
  std::vector<Vec2> live;
  defenderPositions(state, live);
  EXPECT_EQ(live.size(), 2u);
}

TEST(World, TimeComesFromTheStepCount) {
  const Scenario& s = testing::paperScenario();
  WorldState state = initialState(s);
  StepCommands c;
  c.defenders.resize(3, Vec2::Zero());
  for (int k = 0; k < 16270; ++k) advanceWorld(state, c, s);
  EXPECT_EQ(state.time, 162.7);  // not 16270 * 0.01 = 162.70000000000002
}

TEST(World, StepTimeIsTheDecimalProductWithoutDrift) {
  EXPECT_EQ(stepTime(16270, 0.01), 162.7);
  EXPECT_EQ(stepTime(3, 0.1), 0.3);  // 3 * 0.1 is 0.30000000000000004
  EXPECT_EQ(stepTime(7, 0.025), 0.175);
  EXPECT_EQ(stepTime(0, 0.01), 0.0);
  EXPECT_EQ(stepTime(123456789, 0.001), 123456.789);
  // A dt that is no short decimal: the plain product.
  const double third = 1.0 / 3.0;
  EXPECT_EQ(stepTime(3, third), 3 * third);
  // Every step of a long run reads back as its decimal text would.
  for (std::int64_t k = 0; k < 200000; k += 7) {
    EXPECT_EQ(stepTime(k, 0.01),
              std::stod(std::to_string(k / 100) + "." + (k % 100 < 10 ? "0" : "") + std::to_string(k % 100)));
  }
}

}  // namespace
}  // namespace herding::core
