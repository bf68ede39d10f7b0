#include "common/world.h"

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
  c.attacker = Vec2(10, 0);  // 10 m/s asked, 1 m/s allowed
  c.defenders = {Vec2(0, 1), Vec2(0, 0), Vec2(-100, 0)};
  EXPECT_EQ(advanceWorld(state, c, s), 0);
  EXPECT_EQ(state.step, 1);
  EXPECT_DOUBLE_EQ(state.time, 0.01);
  EXPECT_NEAR((state.attacker.position - Vec2(20.01, 48)).norm(), 0.0, 1e-12);
  EXPECT_EQ(state.attacker.velocity, Vec2(1, 0));
  EXPECT_NEAR((state.defenders[2].velocity - Vec2(-3, 0)).norm(), 0.0, 1e-12);
}

TEST(World, RejectsNonFiniteCommandsAndHoldsTheAgentStill) {
  const Scenario& s = testing::paperScenario();
  WorldState state = initialState(s);
  StepCommands c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.attacker = Vec2(nan, 0);
  c.defenders = {Vec2(std::numeric_limits<double>::infinity(), 0), Vec2(1, 0), Vec2(0, 0)};
  EXPECT_EQ(advanceWorld(state, c, s), 2);
  EXPECT_EQ(state.attacker.position, s.attacker.position);
  EXPECT_EQ(state.attacker.velocity, Vec2::Zero());
  EXPECT_EQ(state.defenders[0].position, s.defenders.positions[0]);
  EXPECT_NE(state.defenders[1].position, s.defenders.positions[1]);
}

TEST(World, DeadAgentsHoldStillAndLeaveTheArc) {
  const Scenario& s = testing::paperScenario();
  WorldState state = initialState(s);
  state.defenders[1].alive = false;
  StepCommands c;
  c.defenders = {Vec2(1, 0), Vec2(1, 0), Vec2(1, 0)};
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
  for (int k = 0; k < 7000; ++k) advanceWorld(state, c, s);
  EXPECT_EQ(state.time, 7000 * 0.01);
}

}  // namespace
}  // namespace herding::core
