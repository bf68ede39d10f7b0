#include "common/sim/safety_metrics.h"

#include <gtest/gtest.h>

#include <limits>

#include "common/sim/embedded_simulator.h"
#include "test_support.h"

namespace herding::core {
namespace {

TEST(SafetyMetrics, RatiosAreOneExactlyAtTheMinimumDistances) {
  const Scenario& s = testing::paperScenario();
  const HerdingModel& m = testing::paperModel();
  WorldState state = initialState(s);
  state.attackers[0].position = Vec2(30, 30);
  state.defenders[0].position = Vec2(30.3, 30);    // R_d^{a,m} = 0.3 from the attacker
  state.defenders[1].position = Vec2(30.3, 30.2);  // R_d^{d,m} = 0.2 from d1
  state.defenders[2].position = Vec2(-20, -20);
  const SafetyRatios r = safetyRatios(m, state);
  EXPECT_NEAR(r.r_ad, 1.0, 1e-12);
  EXPECT_NEAR(r.r_dd, 1.0, 1e-9);
  // On the inflated corner of an obstacle E = xi^m, so E_rel^ao = 1 there.
  const ObstacleModel& o = m.obstacles[3];
  state.attackers[0].position = o.rect.center + Vec2(0.5 * o.rect.width + 0.85, 0.5 * o.rect.height + 0.85);
  EXPECT_NEAR(safetyRatios(m, state).e_ao, 1.0, 1e-9);
  // Inside the rectangle the ratio is huge but finite.
  state.attackers[0].position = o.rect.center;
  EXPECT_GT(safetyRatios(m, state).e_ao, 1e6);
  EXPECT_TRUE(std::isfinite(safetyRatios(m, state).e_ao));
}

// Skipping far obstacles never changes a running maximum.
TEST(SafetyMetrics, SkippingFarObstaclesKeepsTheMaximaExact) {
  const Scenario& s = testing::paperScenario();
  const HerdingModel& m = testing::paperModel();
  EmbeddedSimulator sim(s);
  SafetyRatios exact, fast;
  sim.run(s.stepCount(), [&](const WorldState& state) {
    const SafetyRatios a = safetyRatios(m, state);
    const SafetyRatios b = safetyRatios(m, state, fast);
    exact.e_ao = std::max(exact.e_ao, a.e_ao);
    exact.e_do = std::max(exact.e_do, a.e_do);
    fast.e_ao = std::max(fast.e_ao, b.e_ao);
    fast.e_do = std::max(fast.e_do, b.e_do);
  });
  EXPECT_EQ(exact.e_ao, fast.e_ao);
  EXPECT_EQ(exact.e_do, fast.e_do);
  EXPECT_EQ(sim.summary().max_ratio.e_ao, exact.e_ao);
}

TEST(SafetyMetrics, SuccessNeedsEveryCondition) {
  const Scenario& s = testing::paperScenario();
  const HerdingModel& m = testing::paperModel();
  RunMonitor monitor(s, m);
  WorldState state = initialState(s);
  monitor.observeState(state);
  EXPECT_FALSE(monitor.summary().herded);
  state.attackers[0].position = s.safe_area.center;
  state.time = 1.0;
  monitor.observeState(state);
  EXPECT_FALSE(monitor.summary().completed);
  EXPECT_FALSE(monitor.summary().success) << "a run that did not reach its duration is never a success";
  state.step = s.stepCount();
  state.time = s.duration;
  monitor.observeState(state);
  EXPECT_TRUE(monitor.summary().completed);
  EXPECT_TRUE(monitor.summary().success);
  EXPECT_EQ(monitor.summary().t_safe, 1.0);
  StepCommands c;
  c.defenders = {Vec2(3.5, 0), Vec2::Zero(), Vec2::Zero()};  // faster than v_max_d = 3
  monitor.observeCommands(state, c);
  EXPECT_FALSE(monitor.summary().success);
}

TEST(SafetyMetrics, CommandsCountOnlyForLiveAgents) {
  const Scenario& s = testing::paperScenario();
  RunMonitor monitor(s, testing::paperModel());
  WorldState state = initialState(s);
  state.defenders[2].alive = false;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  StepCommands c;
  c.attackers = {Vec2(nan, 0)};
  c.defenders = {Vec2(1.5, 0), Vec2(0, nan), Vec2(nan, 2.9)};  // d3 is dead: not counted
  monitor.observeCommands(state, c);
  EXPECT_EQ(monitor.summary().rejected_commands, 2);
  EXPECT_DOUBLE_EQ(monitor.summary().max_defender_speed_ratio, 0.5);
}

TEST(SafetyMetrics, LeavingTheSafeAreaAfterEntryIsNotHerded) {
  const Scenario& s = testing::paperScenario();
  RunMonitor monitor(s, testing::paperModel());
  WorldState state = initialState(s);
  state.attackers[0].position = s.safe_area.center;
  monitor.observeState(state);
  state.attackers[0].position = s.safe_area.center + Vec2(10, 0);
  monitor.observeState(state);
  EXPECT_TRUE(monitor.summary().t_first_entry.has_value());
  EXPECT_FALSE(monitor.summary().t_safe.has_value());  // T_s is the start of a stay to the end
  EXPECT_FALSE(monitor.summary().herded);
  // Brought back and kept there: herded from the last entry on.
  state.time = 5.0;
  state.attackers[0].position = s.safe_area.center;
  monitor.observeState(state);
  EXPECT_TRUE(monitor.summary().herded);
  EXPECT_EQ(monitor.summary().t_safe, 5.0);
}

TEST(SafetyMetrics, EnteringTheProtectedAreaIsABreach) {
  const Scenario& s = testing::paperScenario();
  RunMonitor monitor(s, testing::paperModel());
  WorldState state = initialState(s);
  state.attackers[0].position = Vec2(0.5, 0.5);
  state.time = 12.0;
  monitor.observeState(state);
  EXPECT_TRUE(monitor.summary().breached);
  EXPECT_EQ(monitor.summary().t_breach, 12.0);
}

}  // namespace
}  // namespace herding::core
