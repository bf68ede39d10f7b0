#include "common/sim/team_assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "common/io/scenario_loader.h"
#include "common/sim/embedded_simulator.h"
#include "common/sim/world.h"
#include "test_support.h"

namespace herding::core {
namespace {

const Scenario& twoAttackers() {
  static const Scenario s = loadScenarioFile(testing::sourcePath("scenarios/two_attackers.yaml"));
  return s;
}

// Optimality of the slot assignment: for random defenders and two or three teams' slots (up to 7
// defenders), no other one-to-one assignment has a smaller total distance.
TEST(TeamAssignment, SlotsGoToTheDefendersByTheLeastTotalDistance) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 4 + trial % 4;
    std::vector<Vec2> positions;
    positions.reserve(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) positions.emplace_back(u(rng), u(rng));
    std::vector<TeamSlots> teams(2 + trial % 2);
    for (int k = 0; k < n; ++k) {
      teams[static_cast<std::size_t>(k) % teams.size()].goals.emplace_back(u(rng), u(rng));
    }
    for (std::size_t t = 0; t < teams.size(); ++t) teams[t].attacker = static_cast<int>(t);
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    TeamPlan plan;
    plan.attacker_of.assign(n, -1);
    plan.rank.assign(n, 0);
    assignToSlots(positions, all, teams, plan);
    double got = 0.0;
    for (int j = 0; j < n; ++j) {
      ASSERT_GE(plan.attacker_of[j], 0);
      got += (positions[j] - teams[plan.attacker_of[j]].goals[plan.rank[j] - 1]).norm();
    }
    std::vector<Vec2> slots;
    for (const TeamSlots& t : teams) slots.insert(slots.end(), t.goals.begin(), t.goals.end());
    std::vector<int> p = all;
    double best = 1e300;
    do {
      double sum = 0.0;
      for (int j = 0; j < n; ++j) sum += (positions[j] - slots[p[j]]).norm();
      best = std::min(best, sum);
    } while (std::next_permutation(p.begin(), p.end()));
    EXPECT_NEAR(got, best, 1e-9) << "trial " << trial;
  }
}

// Sizes as equal as possible, capped at the validated largest team; teams go first to attackers
// not yet herded, then to the nearest to P; a lone defender still takes one.
TEST(TeamAssignment, TeamSizesAreBalancedCappedAndPrioritised) {
  const HerdingModel model = buildHerdingModel(twoAttackers());
  const std::vector<Vec2> at = {Vec2(30, 0), Vec2(10, 0), Vec2(20, 0)};
  const std::vector<std::optional<double>> none(3);
  EXPECT_EQ(teamSizes(model, at, {0, 1, 2}, none, 9, 3), (std::vector<int>{3, 3, 3}));
  EXPECT_EQ(teamSizes(model, at, {0, 1, 2}, none, 7, 3), (std::vector<int>{2, 3, 2})) << "the nearest gets the extra";
  EXPECT_EQ(teamSizes(model, at, {0, 1, 2}, none, 5, 3), (std::vector<int>{0, 3, 2})) << "two teams of at least two";
  EXPECT_EQ(teamSizes(model, at, {0}, none, 6, 3), (std::vector<int>{3, 0, 0})) << "capped: three spares";
  EXPECT_EQ(teamSizes(model, at, {0, 1, 2}, none, 1, 3), (std::vector<int>{0, 1, 0}));
  const std::vector<std::optional<double>> b_herded = {std::nullopt, 50.0, std::nullopt};
  EXPECT_EQ(teamSizes(model, at, {0, 1, 2}, b_herded, 5, 3), (std::vector<int>{2, 0, 3}))
      << "the herded one gives way first";
}

// The re-assignment on a defender loss: every attacker keeps a team, the teams split the live
// defenders, and the plan stays put between events.
TEST(TeamAssignment, ALostDefenderReassignsTheTeams) {
  const Scenario& s = twoAttackers();
  const HerdingModel model = buildHerdingModel(s);
  TeamCoordinator coordinator(model, s);
  WorldState state = initialState(s);
  DefenderObservation obs;
  observeForDefender(state, obs);
  const TeamPlan first = coordinator.update(obs);
  EXPECT_EQ(first.team_size, (std::vector<int>{3, 3}));
  EXPECT_EQ(coordinator.assignments(), 1);
  state.step = 1;
  state.time = 0.01;
  observeForDefender(state, obs);
  coordinator.update(obs);
  EXPECT_EQ(coordinator.assignments(), 1) << "nothing changed: no re-assignment";

  const int lost = 1;  // d2
  const int its_attacker = first.attacker_of[lost];
  state.defenders[lost].alive = false;
  observeForDefender(state, obs);
  const TeamPlan after = coordinator.update(obs);
  EXPECT_EQ(coordinator.assignments(), 2);
  EXPECT_EQ(after.attacker_of[lost], -1);
  EXPECT_EQ(after.team_size[0] + after.team_size[1], 5);
  EXPECT_GE(std::min(after.team_size[0], after.team_size[1]), 2);
  EXPECT_EQ(after.team_size[static_cast<std::size_t>(its_attacker)] >= 2, true);
  // Ranks 1..N_team, each once per team.
  for (std::size_t a = 0; a < 2; ++a) {
    std::vector<int> ranks;
    for (std::size_t j = 0; j < 6; ++j) {
      if (after.attacker_of[j] == static_cast<int>(a)) ranks.push_back(after.rank[j]);
    }
    std::sort(ranks.begin(), ranks.end());
    std::vector<int> expected(after.team_size[a]);
    std::iota(expected.begin(), expected.end(), 1);
    EXPECT_EQ(ranks, expected);
  }
}

// An attacker beyond rho_d^s is not herded yet; once it is sensed the teams are assigned again.
TEST(TeamAssignment, AnAttackerSensedLaterGetsATeam) {
  const Scenario s = loadScenarioFile(testing::sourcePath("scenarios/late_attacker.yaml"));
  const HerdingModel model = buildHerdingModel(s);
  TeamCoordinator coordinator(model, s);
  WorldState state = initialState(s);
  DefenderObservation obs;
  observeForDefender(state, obs);
  const TeamPlan early = coordinator.update(obs);
  EXPECT_EQ(early.team_size, (std::vector<int>{3, 0})) << "capped at ceil(6 / 2): three spares";
  EXPECT_EQ(std::count(early.attacker_of.begin(), early.attacker_of.end(), -1), 3);
  state.attackers[1].position = Vec2(40, -40);  // now within 70 m of P
  observeForDefender(state, obs);
  const TeamPlan late = coordinator.update(obs);
  EXPECT_EQ(late.team_size, (std::vector<int>{3, 3}));
  EXPECT_EQ(coordinator.assignments(), 2);
}

// Each team's T_s is its own attacker's, and one attacker gives today's plan: every live defender
// in index order.
TEST(TeamAssignment, OneAttackerIsThePapersArc) {
  const Scenario& s = testing::paperScenario();
  TeamCoordinator coordinator(testing::paperModel(), s);
  WorldState state = initialState(s);
  state.attackers[0].position = Vec2(0, 30);
  state.defenders[0].alive = false;
  DefenderObservation obs;
  observeForDefender(state, obs);
  const TeamPlan& plan = coordinator.update(obs);
  EXPECT_EQ(plan.attacker_of, (std::vector<int>{-1, 0, 0}));
  EXPECT_EQ(plan.rank, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(plan.team_size, (std::vector<int>{2}));
}

// Every defender process computes the plan from the states alone: a coordinator fed the run's
// states agrees with the simulator's own at every step (the distributed run relies on it), and the
// teams really do change hands during this run's first 30 s (the attackers are sensed at t = 0).
TEST(TeamAssignment, EveryProcessComputesTheSamePlan) {
  const Scenario& s = twoAttackers();
  EmbeddedSimulator sim(s);
  const HerdingModel model = buildHerdingModel(s);
  TeamCoordinator own(model, s);
  DefenderObservation obs;
  std::optional<TeamPlan> previous;  // own plan of the state before: what sim used for this step
  int compared = 0;
  sim.run(3000, [&](const WorldState& state) {
    if (previous) {
      ASSERT_EQ(sim.plan().attacker_of, previous->attacker_of) << "step " << state.step;
      ASSERT_EQ(sim.plan().rank, previous->rank) << "step " << state.step;
      ++compared;
    }
    observeForDefender(state, obs);
    previous = own.update(obs);
  });
  EXPECT_EQ(compared, 3000);
  EXPECT_EQ(own.assignments(), 1);
  EXPECT_EQ(std::count(previous->attacker_of.begin(), previous->attacker_of.end(), 0), 3);
}

}  // namespace
}  // namespace herding::core
