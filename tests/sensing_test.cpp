#include "common/sim/sensing.h"

#include <gtest/gtest.h>

#include <cmath>

namespace herding::core {
namespace {

constexpr double kDt = 0.01;

// Two agents: slot 0 (an attacker) moves as `path` says, slot 1 (a defender) is the observer.
WorldState stateAt(std::int64_t step, const Vec2& position, const Vec2& velocity) {
  WorldState s;
  s.step = step;
  s.time = static_cast<double>(step) * kDt;
  s.attackers.resize(1);
  s.defenders.resize(1);
  s.attackers[0].position = position;
  s.attackers[0].velocity = velocity;
  s.defenders[0].position = {static_cast<double>(step), -1.0};  // the observer's own, changing
  return s;
}

// A path at constant velocity (1, 0.5) m/s, then (-1, 0) from `turn` on.
WorldState pathState(std::int64_t step, std::int64_t turn = 1000000) {
  const Vec2 v1(1.0, 0.5), v2(-1.0, 0.0);
  const double before = static_cast<double>(std::min(step, turn)) * kDt;
  const double after = static_cast<double>(std::max<std::int64_t>(0, step - turn)) * kDt;
  const Vec2 position = before * v1 + after * v2;
  const Vec2 velocity = step == 0 ? Vec2::Zero() : (step <= turn ? v1 : v2);
  return stateAt(step, position, velocity);
}

TEST(SensedWorld, AnAgentKnowsItselfExactly) {
  SensingSpec spec;
  spec.position_sigma = 0.5;
  spec.delay_steps = 7;
  spec.state_loss = 0.3;
  SensedWorld sensed(spec, 1, kDt);
  for (std::int64_t k = 0; k < 300; ++k) {
    const WorldState truth = pathState(k);
    const WorldState& view = sensed.view(truth);
    EXPECT_EQ(view.defenders[0].position, truth.defenders[0].position);
    EXPECT_EQ(view.step, truth.step);
    EXPECT_EQ(view.time, truth.time);
  }
}

// A late state is carried forward by its velocity: at constant velocity the view is the truth,
// and a turn shows up delay_steps late.
TEST(SensedWorld, CarriesLateStatesForwardByTheirVelocity) {
  SensingSpec spec;
  spec.delay_steps = 5;
  SensedWorld sensed(spec, 1, kDt);
  const std::int64_t turn = 200;
  for (std::int64_t k = 0; k < 400; ++k) {
    const WorldState truth = pathState(k, turn);
    const double error = (sensed.view(truth).attackers[0].position - truth.attackers[0].position).norm();
    if (k > spec.delay_steps && (k <= turn || k > turn + spec.delay_steps)) {
      EXPECT_NEAR(error, 0.0, 1e-9) << "step " << k;
    } else if (k > turn + 1 && k <= turn + spec.delay_steps) {
      // The turn not yet heard: the old velocity carried on for (k - turn) steps.
      EXPECT_NEAR(error, 2.0 * kDt * static_cast<double>(k - turn) * std::hypot(1.0, 0.25), 1e-9) << "step " << k;
    }
  }
}

TEST(SensedWorld, TheSameSeedAgentAndStepGiveTheSameView) {
  SensingSpec spec;
  spec.position_sigma = 0.1;
  spec.state_loss = 0.2;
  SensedWorld a(spec, 1, kDt), b(spec, 1, kDt), other_agent(spec, 2, kDt);
  SensingSpec reseeded = spec;
  reseeded.seed = 2;
  SensedWorld other_seed(reseeded, 1, kDt);
  int differ_agent = 0, differ_seed = 0;
  for (std::int64_t k = 0; k < 100; ++k) {
    WorldState truth = pathState(k);
    truth.defenders.resize(2);  // slot 2 observes too
    const Vec2 seen = a.view(truth).attackers[0].position;
    EXPECT_EQ(seen, b.view(truth).attackers[0].position);
    differ_agent += seen != other_agent.view(truth).attackers[0].position;
    differ_seed += seen != other_seed.view(truth).attackers[0].position;
  }
  EXPECT_GT(differ_agent, 90);
  EXPECT_GT(differ_seed, 90);
}

// The estimate of a still agent: unbiased, its noise sigma sqrt(g / (2 - g)) per axis.
TEST(SensedWorld, FiltersPositionNoiseToItsStatedLevel) {
  SensingSpec spec;
  spec.position_sigma = 0.1;
  SensedWorld sensed(spec, 1, kDt);
  const Vec2 still(3.0, 4.0);
  double sum_sq = 0.0;
  Vec2 sum(0.0, 0.0);
  int n = 0;
  for (std::int64_t k = 0; k < 200000; ++k) {
    const Vec2 error = sensed.view(stateAt(k, still, Vec2::Zero())).attackers[0].position - still;
    if (k < 20000) continue;
    sum += error;
    sum_sq += error.squaredNorm();
    ++n;
  }
  const double g = SensedWorld::kNoiseGain;
  const double expected = spec.position_sigma * std::sqrt(g / (2.0 - g));
  const double per_axis = std::sqrt(sum_sq / (2.0 * n));
  EXPECT_NEAR(per_axis, expected, 0.25 * expected);
  EXPECT_LT((sum / n).norm(), expected);
  // Unfiltered, the first state is as noisy as the sensor.
  SensedWorld first(spec, 1, kDt);
  EXPECT_GT((first.view(stateAt(0, still, Vec2::Zero())).attackers[0].position - still).norm(), 1e-3);
}

TEST(SensedWorld, LosesStatesAtTheirRateButNeverTheFirst) {
  SensingSpec spec;
  spec.state_loss = 0.25;
  int lost = 0;
  for (std::int64_t k = 1; k <= 100000; ++k) lost += SensedWorld::lost(spec, 3, k);
  EXPECT_NEAR(lost / 100000.0, 0.25, 0.01);
  EXPECT_FALSE(SensedWorld::lost(spec, 3, 0));
  spec.state_loss = 0.0;
  EXPECT_FALSE(SensedWorld::lost(spec, 3, 17));
}

// A lost state leaves the estimate carried forward: at constant velocity nothing is missed.
TEST(SensedWorld, CarriesTheEstimateOverLostStates) {
  SensingSpec spec;
  spec.state_loss = 0.5;
  SensedWorld sensed(spec, 1, kDt);
  for (std::int64_t k = 0; k < 500; ++k) {
    const WorldState truth = pathState(k);
    const WorldState& view = sensed.view(truth);
    if (k > 1) {
      EXPECT_NEAR((view.attackers[0].position - truth.attackers[0].position).norm(), 0.0, 1e-9);
    }
  }
}

}  // namespace
}  // namespace herding::core
