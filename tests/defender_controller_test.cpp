#include "common/herding/defender_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "common/herding/arc_formation.h"
#include "common/io/scenario_loader.h"
#include "common/math/angles.h"
#include "common/sim/embedded_simulator.h"
#include "common/sim/team_assignment.h"
#include "common/sim/world.h"
#include "test_support.h"

namespace herding::core {
namespace {

DefenderObservation observe(const Vec2& r_a, const Vec2& v_a, std::vector<Vec2> defenders, double time = 0.0) {
  DefenderObservation o;
  o.time = time;
  o.attacker_positions = {r_a};
  o.attacker_velocities = {v_a};
  o.attacker_alive = {true};
  o.defender_positions = std::move(defenders);
  o.defender_alive.assign(o.defender_positions.size(), true);
  return o;
}

// One defender with its own team coordinator, as a defender process runs it (one attacker).
class Defender {
 public:
  Defender(const HerdingModel& model, int index) : model_(&model), controller_(model, index) {}
  DefenderCommand command(const DefenderObservation& o) {
    const int n = static_cast<int>(o.defender_positions.size());
    if (!coordinator_) coordinator_.emplace(*model_, 1, n, n);
    return controller_.command(o, coordinator_->update(o));
  }

 private:
  const HerdingModel* model_;
  DefenderController controller_;
  std::optional<TeamCoordinator> coordinator_;
};

// Eq. (formationHeadAngle2) with docs/paper.md E6.
TEST(DefenderController, TrapRotationRampsToNinetyDegreesMinusEps) {
  EXPECT_EQ(trapRotation(10.0, std::nullopt, 3.0, 0.01), 0.0);
  EXPECT_EQ(trapRotation(9.0, 10.0, 3.0, 0.01), 0.0);
  EXPECT_NEAR(trapRotation(11.5, 10.0, 3.0, 0.01), 0.5 * (0.5 * kPi - 0.01), 1e-15);
  EXPECT_NEAR(trapRotation(13.0, 10.0, 3.0, 0.01), 0.5 * kPi - 0.01, 1e-15);
  EXPECT_NEAR(trapRotation(100.0, 10.0, 3.0, 0.01), 0.5 * kPi - 0.01, 1e-15);
}

TEST(DefenderController, HoldsUntilTheAttackerIsSensedThenLatches) {
  const HerdingModel& m = testing::paperModel();
  Defender d(m, 0);
  const std::vector<Vec2> team = {Vec2(-10, 16), Vec2(6, 2), Vec2(-5, -1)};
  const DefenderCommand far = d.command(observe(Vec2(0, 80), Vec2::Zero(), team));  // 80 > 70
  EXPECT_EQ(far.mode, DefenderMode::kHold);
  EXPECT_EQ(far.velocity, Vec2::Zero());
  EXPECT_NE(d.command(observe(Vec2(0, 60), Vec2::Zero(), team)).mode, DefenderMode::kHold);
  // Latched (docs/paper.md G2): it keeps tracking after the attacker leaves the sensing zone.
  EXPECT_NE(d.command(observe(Vec2(0, 80), Vec2::Zero(), team)).mode, DefenderMode::kHold);
}

TEST(DefenderController, GoalsLieOnTheArcAtTheirOffsets) {
  const HerdingModel& m = testing::paperModel();
  const Vec2 r_a(30, 30);
  const std::vector<Vec2> team = {Vec2(20, 20), Vec2(25, 18), Vec2(28, 15)};
  std::vector<DefenderCommand> out;
  for (int j = 0; j < 3; ++j) {
    Defender d(m, j);
    out.push_back(d.command(observe(r_a, Vec2(-0.6, -0.8), team)));
    EXPECT_NEAR((out[j].goal - r_a).norm(), m.defender.formation_radius, 1e-12);
    const Vec2 bearing = out[j].goal - r_a;
    EXPECT_NEAR(wrapPi(std::atan2(bearing.y(), bearing.x()) -
                       arcAngle(out[j].psi_prime, arcOffset(j + 1, 3, m.defender.spread))),
                0.0, 1e-12);
  }
  EXPECT_EQ(out[0].psi_prime, out[2].psi_prime);  // every defender computes the same formation
}

// Without obstacles nearby F^f points at r_s, and psi' = psi.
TEST(DefenderController, HeadingFollowsTheFormationField) {
  const HerdingModel& m = testing::paperModel();
  const Vec2 r_a(30, 30);
  const Vec2 to_safe = m.safe_area.center - r_a;
  EXPECT_NEAR(formationHeading(m, r_a, 0.0, std::nullopt), std::atan2(to_safe.y(), to_safe.x()), 1e-12);
  EXPECT_NEAR(formationPsiPrime(m, r_a, 0.0, std::nullopt, 3), std::atan2(to_safe.y(), to_safe.x()), 1e-12);
}

// The psi' rate is the derivative of psi' along the attacker's motion (docs/paper.md E2).
TEST(DefenderController, PsiPrimeRateMatchesTheMotionOfTheAttacker) {
  const HerdingModel& m = testing::paperModel();
  const Vec2 r_a(15, 38.6);  // in the blending zone of the obstacle at (15, 43)
  const Vec2 v_a(-0.8, 0.6);
  const std::vector<Vec2> team = {Vec2(10, 30), Vec2(12, 30), Vec2(14, 30)};
  Defender d(m, 1);
  const DefenderCommand c = d.command(observe(r_a, v_a, team));
  const double h = 1e-4;
  const double numeric = wrapPi(formationPsiPrime(m, r_a + h * v_a, 0.0, std::nullopt, 3) -
                                formationPsiPrime(m, r_a - h * v_a, 0.0, std::nullopt, 3)) /
                         (2 * h);
  EXPECT_NEAR(c.psi_prime_rate, numeric, 0.01 * std::abs(numeric));  // O(h^2) of h = 1e-3 s
  EXPECT_GT(std::abs(c.psi_prime_rate), 1e-3);                       // the obstacle really turns the formation here
}

// Eq. (defendCont1): far from conflicts the command is r_g_dot + v^0; in a conflict v^0 alone.
TEST(DefenderController, FeedForwardOnlyWithoutConflicts) {
  const HerdingModel& m = testing::paperModel();
  const Vec2 r_a(30, 30);
  const Vec2 v_a(-0.6, 0.8);
  Defender free_defender(m, 0);
  const std::vector<Vec2> spread_team = {Vec2(20, 20), Vec2(25, 18), Vec2(28, 15)};
  const DefenderCommand c = free_defender.command(observe(r_a, v_a, spread_team));
  EXPECT_EQ(c.mode, DefenderMode::kTrack);
  const Vec2 goal_velocity = goalVelocity(v_a, m.defender.formation_radius,
                                          arcAngle(c.psi_prime, arcOffset(1, 3, m.defender.spread)), c.psi_prime_rate);
  const Vec2 v0 = finiteTimeVelocity(spread_team[0] - c.goal, c.goal - spread_team[0], m.defender.gains);
  EXPECT_NEAR((c.velocity - (goal_velocity + v0)).norm(), 0.0, 1e-12);

  Defender crowded(m, 0);
  const std::vector<Vec2> close_team = {Vec2(20, 20), Vec2(20.25, 20), Vec2(28, 15)};  // 0.25 < R^{d,u}
  const DefenderCommand k = crowded.command(observe(r_a, v_a, close_team));
  EXPECT_EQ(k.mode, DefenderMode::kAvoid);
  EXPECT_LE(k.velocity.norm(), m.defender.gains.k_d0 + 1e-12);
  EXPECT_LT(k.velocity.x(), 0.0) << "pushed away from d2 on its right";
}

// d1 is lost: d2 and d3 move up from ranks 2 and 3 of three (offsets 0, +Delta/2) to ranks 1 and 2
// of two (-Delta/2, +Delta/2), with psi' of an arc of two. Losing the middle one would leave the
// others' offsets as they were, so it is the first that goes.
TEST(DefenderController, TheArcReformsAmongTheLiveDefenders) {
  const HerdingModel& m = testing::paperModel();
  const Vec2 r_a(30, 30);
  const double spread = m.defender.spread;
  const auto bearingOf = [&](const DefenderCommand& c) {
    const Vec2 b = c.goal - r_a;
    return std::atan2(b.y(), b.x());
  };
  // An observation made by hand, and one of observeForDefender.
  DefenderObservation counted = observe(r_a, Vec2::Zero(), {Vec2(20, 20), Vec2(25, 18), Vec2(28, 15)});
  counted.defender_alive[0] = false;
  WorldState state;
  state.attackers = {AgentState{r_a, Vec2::Zero(), true}};
  for (const Vec2& p : counted.defender_positions) state.defenders.push_back({p, Vec2::Zero(), true});
  state.defenders[0].alive = false;
  DefenderObservation ranked;
  observeForDefender(state, ranked);
  for (const DefenderObservation& o : {counted, ranked}) {
    Defender second(m, 1), third(m, 2);
    const DefenderCommand c2 = second.command(o);
    const DefenderCommand c3 = third.command(o);
    EXPECT_NEAR(wrapPi(bearingOf(c2) - arcAngle(c2.psi_prime, -0.5 * spread)), 0.0, 1e-12) << "d2 leads";
    EXPECT_NEAR(wrapPi(bearingOf(c3) - arcAngle(c3.psi_prime, 0.5 * spread)), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(wrapPi(bearingOf(c3) - bearingOf(c2))), spread, 1e-12) << "Delta apart";
    EXPECT_EQ(c2.psi_prime, formationPsiPrime(m, r_a, 0.0, std::nullopt, 2)) << "psi' of an arc of two";
  }
}

// The team's heading computed once and shared (TeamHeadings, as AgentTeam steps a team) gives
// every defender the command it computes on its own, to the bit, with several teams in play.
TEST(DefenderController, SharedTeamHeadingsGiveEachDefenderItsOwnCommand) {
  const Scenario s = loadScenarioFile(testing::sourcePath("scenarios/three_attackers.yaml"));
  const HerdingModel m = buildHerdingModel(s);
  EmbeddedSimulator sim(s);
  TeamCoordinator coordinator(m, s);
  std::vector<DefenderController> shared, own;
  for (int j = 0; j < s.defenderCount(); ++j) {
    shared.emplace_back(m, j);
    own.emplace_back(m, j);
  }
  int compared = 0;
  DefenderObservation o;
  for (int round = 0; round < 60; ++round) {
    sim.run(250);
    observeForDefender(sim.state(), o);
    const TeamPlan& plan = coordinator.update(o);
    TeamHeadings headings;
    headings.reset(plan.team_size.size());
    for (std::size_t j = 0; j < shared.size(); ++j) {
      const DefenderCommand a = shared[j].command(o, plan, nullptr, &headings);
      const DefenderCommand b = own[j].command(o, plan);
      EXPECT_EQ(a.velocity.x(), b.velocity.x());
      EXPECT_EQ(a.velocity.y(), b.velocity.y());
      EXPECT_EQ(a.psi_prime, b.psi_prime);
      EXPECT_EQ(a.psi_prime_rate, b.psi_prime_rate);
      const int team = plan.attacker_of[j];
      if (team < 0) continue;
      const std::size_t t = static_cast<std::size_t>(team);
      EXPECT_EQ(a.psi_prime, targetPsiPrime(m, plan.target[t], o.time, plan.team_size[t], 0.0, nullptr));
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);  // defenders in teams, not only holding
}

}  // namespace
}  // namespace herding::core
