#include "common/sim/agent_dynamics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/math/angles.h"
#include "common/sim/world.h"
#include "test_support.h"

namespace herding::core {
namespace {

DynamicsSpec unicycle(double turn_rate = 2.0, double offset = 0.05) {
  DynamicsSpec d;
  d.model = DynamicsModel::kUnicycle;
  d.max_turn_rate = turn_rate;
  d.offset = offset;
  return d;
}

DynamicsSpec doubleIntegrator(double acceleration = 2.0) {
  DynamicsSpec d;
  d.model = DynamicsModel::kDoubleIntegrator;
  d.max_acceleration = acceleration;
  return d;
}

// The defining property of point-offset feedback linearisation: unsaturated, the point l ahead of
// the axle moves at the desired velocity, whatever the heading.
TEST(UnicycleTracking, MovesTheOffsetPointAtTheDesiredVelocity) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi), speed(0.0, 0.1);
  const DynamicsSpec spec = unicycle(100.0, 0.1);
  for (int k = 0; k < 200; ++k) {
    const double heading = angle(rng);
    const Vec2 desired = speed(rng) * unitFromAngle(angle(rng));
    DynamicsClamps clamps;
    const UnicycleInput in = unicycleTracking(heading, desired, 3.0, spec, &clamps);
    const Vec2 along = unitFromAngle(heading), left = unitFromAngle(heading + 0.5 * kPi);
    const Vec2 point_velocity = in.speed * along + spec.offset * in.turn_rate * left;
    EXPECT_NEAR((point_velocity - desired).norm(), 0.0, 1e-12);
    EXPECT_EQ(clamps.turn_rate + clamps.speed, 0);
  }
}

TEST(UnicycleTracking, BoundsAndCountsTurnRateAndSpeed) {
  DynamicsClamps clamps;
  // Desired straight to the left of a robot facing east: all turn, no speed.
  const UnicycleInput turn = unicycleTracking(0.0, {0.0, 3.0}, 3.0, unicycle(2.0), &clamps);
  EXPECT_EQ(turn.turn_rate, 2.0);
  EXPECT_NEAR(turn.speed, 0.0, 1e-15);
  EXPECT_EQ(clamps.turn_rate, 1);
  // Faster than max_speed straight ahead, and backwards.
  EXPECT_EQ(unicycleTracking(0.0, {5.0, 0.0}, 3.0, unicycle(), &clamps).speed, 3.0);
  EXPECT_EQ(unicycleTracking(0.0, {-5.0, 0.0}, 3.0, unicycle(), &clamps).speed, -3.0);
  EXPECT_EQ(clamps.speed, 2);
}

// Exact over a step: the same as a fine Euler integration of x' = v cos, y' = v sin, theta' = w.
TEST(UnicycleIntegration, IsExactOverAStep) {
  for (const double w : {0.0, 1e-9, 0.5, -2.0, 40.0}) {
    double heading = 0.3;
    const UnicycleInput input{2.5, w};
    const Vec2 moved = integrateUnicycle(heading, input, 0.01);
    Vec2 fine(0.0, 0.0);
    double theta = 0.3;
    const int substeps = 200000;
    const double h = 0.01 / substeps;
    for (int k = 0; k < substeps; ++k) {
      // Midpoint rule: second order, error ~ h^2.
      fine += input.speed * h * unitFromAngle(theta + 0.5 * w * h);
      theta += w * h;
    }
    EXPECT_NEAR((moved - fine).norm(), 0.0, 1e-12) << "omega " << w;
    EXPECT_NEAR(heading, wrapPi(0.3 + w * 0.01), 1e-15);
  }
}

TEST(DoubleIntegratorTracking, ReachesTheDesiredVelocityInOneStepWhenTheBoundAllows) {
  DynamicsClamps clamps;
  const Vec2 a = doubleIntegratorTracking({1.0, 0.0}, {1.01, 0.0}, 3.0, doubleIntegrator(2.0), 0.01, &clamps);
  EXPECT_NEAR(a.x(), 1.0, 1e-9);
  EXPECT_EQ(clamps.acceleration, 0);
}

// Never above max_speed (the new velocity lies between the old and the bounded desired one), never
// above max_acceleration.
TEST(DoubleIntegratorTracking, KeepsSpeedAndAccelerationInBounds) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-kPi, kPi), speed(0.0, 10.0);
  DynamicsClamps clamps;
  Vec2 v(0.0, 0.0);
  for (int k = 0; k < 5000; ++k) {
    const Vec2 desired = speed(rng) * unitFromAngle(angle(rng));
    const Vec2 a = doubleIntegratorTracking(v, desired, 3.0, doubleIntegrator(2.0), 0.01, &clamps);
    EXPECT_LE(a.norm(), 2.0 + 1e-12);
    v += a * 0.01;
    EXPECT_LE(v.norm(), 3.0 + 1e-12);
  }
  EXPECT_GT(clamps.acceleration, 4000);
  EXPECT_GT(clamps.speed, 3000);
}

Scenario withDynamics(const DynamicsSpec& d) {
  Scenario s = testing::paperScenario();
  s.defender_dynamics = d;
  return s;
}

// The world integrates the model: a double integrator moves by v dt + a dt^2 / 2 and keeps its
// velocity as its state; a unicycle turns at most max_turn_rate dt a step.
TEST(AdvanceWorld, IntegratesEachModel) {
  const Scenario di = withDynamics(doubleIntegrator(2.0));
  WorldState state = initialState(di);
  StepCommands commands;
  commands.attackers = {Vec2::Zero()};
  commands.defenders.assign(3, Vec2(3.0, 0.0));
  DynamicsClamps clamps;
  for (int k = 0; k < 100; ++k) advanceWorld(state, commands, di, &clamps);
  // 1 s at 2 m/s^2 from rest: 2 m/s, 1 m.
  EXPECT_NEAR(state.defenders[0].velocity.x(), 2.0, 1e-9);
  EXPECT_NEAR(state.defenders[0].position.x() - di.defenders.positions[0].x(), 1.0, 1e-9);
  EXPECT_EQ(clamps.acceleration, 300);

  const Scenario uni = withDynamics(unicycle(2.0));
  state = initialState(uni);
  commands.defenders.assign(3, Vec2(0.0, 3.0));  // north, while facing east
  clamps = {};
  for (int k = 0; k < 10; ++k) {
    const double before = state.defenders[1].heading;
    advanceWorld(state, commands, uni, &clamps);
    EXPECT_NEAR(wrapPi(state.defenders[1].heading - before), 0.02, 1e-12);
  }
  EXPECT_EQ(clamps.turn_rate, 30);
}

TEST(AdvanceWorld, ADoubleIntegratorBrakesOnARejectedCommand) {
  const Scenario di = withDynamics(doubleIntegrator(2.0));
  WorldState state = initialState(di);
  state.defenders[0].velocity = {1.0, 0.0};
  StepCommands commands;
  commands.attackers = {Vec2::Zero()};
  commands.defenders = {Vec2(std::nan(""), 0.0), Vec2::Zero(), Vec2::Zero()};
  EXPECT_TRUE(rejectedCommand(state, commands, 1));
  advanceWorld(state, commands, di);
  EXPECT_NEAR(state.defenders[0].velocity.x(), 0.98, 1e-12);
}

}  // namespace
}  // namespace herding::core
