#include "common/herding/attacker_groups.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "common/herding/arc_formation.h"
#include "common/io/scenario_loader.h"
#include "common/sim/team_assignment.h"
#include "test_support.h"

namespace herding::core {
namespace {

std::vector<bool> inPlay(std::size_t n) { return std::vector<bool>(n, true); }

// DBSCAN with minPts = 1 is single linkage: a chain of links closer than join_distance is one
// group even where its ends are farther apart, and its lead is its lowest index.
TEST(AttackerGroups, AChainOfCloseAttackersIsOneGroupLedByItsLowestIndex) {
  AttackerGrouping rule;  // join 3 m, split 4 m
  const std::vector<Vec2> p{{0, 0}, {20, 0}, {2.5, 0}, {5, 0}, {40, 0}};
  const std::vector<int> groups = groupAttackers(p, inPlay(p.size()), {}, rule);
  EXPECT_EQ(groups, (std::vector<int>{0, 1, 0, 0, 4}));
}

// The partition does not depend on the attackers' order: relabelled inputs give the same groups.
TEST(AttackerGroups, ThePartitionIsTheSameInAnyOrder) {
  AttackerGrouping rule;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vec2> p(6);
    for (Vec2& q : p) q = {u(rng), u(rng)};
    std::vector<int> order{0, 1, 2, 3, 4, 5};
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<Vec2> shuffled(6);
    for (std::size_t k = 0; k < 6; ++k) shuffled[k] = p[static_cast<std::size_t>(order[k])];
    const std::vector<int> a = groupAttackers(p, inPlay(6), {}, rule);
    const std::vector<int> b = groupAttackers(shuffled, inPlay(6), {}, rule);
    for (std::size_t i = 0; i < 6; ++i) {
      for (std::size_t j = 0; j < 6; ++j) {
        const bool together = a[static_cast<std::size_t>(order[i])] == a[static_cast<std::size_t>(order[j])];
        EXPECT_EQ(together, b[i] == b[j]) << "trial " << trial;
      }
    }
  }
}

// Hysteresis: 3.5 m apart two attackers do not join, but a group stays one up to 4 m; an attacker
// out of play is in no group and links nobody.
TEST(AttackerGroups, GroupsJoinAtThreeMetresAndSplitPastFour) {
  AttackerGrouping rule;
  const std::vector<Vec2> apart{{0, 0}, {3.5, 0}};
  EXPECT_EQ(groupAttackers(apart, inPlay(2), {}, rule), (std::vector<int>{0, 1}));
  EXPECT_EQ(groupAttackers(apart, inPlay(2), {0, 0}, rule), (std::vector<int>{0, 0}));
  const std::vector<Vec2> parted{{0, 0}, {4.5, 0}};
  EXPECT_EQ(groupAttackers(parted, inPlay(2), {0, 0}, rule), (std::vector<int>{0, 1}));
  const std::vector<Vec2> bridge{{0, 0}, {2, 0}, {4, 0}};
  EXPECT_EQ(groupAttackers(bridge, {true, false, true}, {}, rule), (std::vector<int>{0, -1, 2}));
}

// For one attacker the group's arc is the paper's (Eq. desiredDefPos), to the polyline's sagitta.
TEST(AttackerGroups, TheArcOfOneMemberIsThePapersArc) {
  const double r_ad = 0.55;
  const Vec2 r_a{3, -2};
  for (double psi_prime : {0.0, 1.0, -2.5}) {
    for (double spread_deg : {100.0, 150.0, 240.0}) {
      const double spread = spread_deg * kPi / 180.0;
      for (int rank = 1; rank <= 5; ++rank) {
        const Vec2 paper = goalPosition(r_a, r_ad, arcAngle(psi_prime, arcOffset(rank, 5, spread)));
        EXPECT_NEAR((groupArcGoal({r_a}, r_ad, psi_prime, spread, rank, 5) - paper).norm(), 0.0, 2e-3)
            << "psi' " << psi_prime << " spread " << spread_deg << " rank " << rank;
      }
    }
  }
}

// The arc is the hull's offset curve: no slot comes within R_ad of a member (less the sagitta),
// each member that faces the arc (the rear of the group) has a slot at R_ad, and the slots are
// equally spaced along the curve (neighbours no farther apart than length / (N - 1)).
TEST(AttackerGroups, AGroupsArcKeepsRadAFromItsMembersWithEqualSpacing) {
  const double r_ad = 0.55;
  const double spread = 240.0 * kPi / 180.0;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<Vec2> members(2 + trial % 3);
    for (Vec2& m : members) m = {u(rng), u(rng)};
    const double psi_prime = 0.1 * trial;
    const int count = 8;
    const double length = groupArcLength(members, r_ad, psi_prime, spread);
    std::vector<Vec2> slots;
    for (int rank = 1; rank <= count; ++rank)
      slots.push_back(groupArcGoal(members, r_ad, psi_prime, spread, rank, count));
    for (const Vec2& g : slots) {
      for (const Vec2& m : members) EXPECT_GE((g - m).norm(), r_ad - 2e-3) << "trial " << trial;
    }
    for (int k = 1; k < count; ++k) {
      EXPECT_LE((slots[static_cast<std::size_t>(k)] - slots[static_cast<std::size_t>(k - 1)]).norm(),
                length / (count - 1) + 1e-9);
    }
    // The member farthest behind (along -psi') is the one the middle of the arc pushes.
    const Vec2 back = unitFromAngle(psi_prime + kPi);
    const Vec2& rear = *std::max_element(members.begin(), members.end(),
                                         [&](const Vec2& a, const Vec2& b) { return a.dot(back) < b.dot(back); });
    double nearest = 1e9;
    for (const Vec2& g : slots) nearest = std::min(nearest, (g - rear).norm());
    EXPECT_LE(nearest, std::hypot(r_ad, 0.5 * length / (count - 1)) + 1e-9) << "trial " << trial;
  }
}

// Slots on a group's arc: kept while the chord lies in [R_d^{d,u}, chord_max], else recounted to
// chord_target, never more than the team.
TEST(AttackerGroups, TheArcTakesAsManySlotsAsItsChordAllows) {
  DefenderModel d;
  d.defender_triplet = {0.2, 0.3, 0.4};
  EXPECT_EQ(groupFront(d, 3.0, 10, 6), 6);   // chord 0.6: kept
  EXPECT_EQ(groupFront(d, 3.0, 10, 10), 6);  // chord 0.33 < 0.4: 1 + floor(3 / 0.55)
  EXPECT_EQ(groupFront(d, 9.0, 6, 6), 6);    // chord 1.8 > 1: as many as there are
  EXPECT_EQ(groupFront(d, 1.0, 10, 0), 2);   // a short arc still takes two
  EXPECT_LE(groupFront(d, 30.0, 7, 3), 7);
}

// Two attackers 1 m apart are one group with one team of every defender (the lead's); 20 m apart
// each has its own team, as before groups.
TEST(AttackerGroups, CloseAttackersShareOneTeam) {
  Scenario s = loadScenarioFile(testing::sourcePath("scenarios/two_attackers.yaml"));
  const HerdingModel model = buildHerdingModel(s);
  for (const double gap : {1.0, 20.0}) {
    TeamCoordinator teams(model, s);
    DefenderObservation obs;
    obs.attacker_positions = {{30, 10}, {30 + gap, 10}};
    obs.attacker_velocities = {{-1, 0}, {-1, 0}};
    obs.attacker_alive = {true, true};
    obs.defender_positions = {{-4, 3}, {3, 4}, {0, -4}, {4, -2}, {-3, -3}, {1, 5}};
    obs.defender_alive.assign(6, true);
    const TeamPlan& plan = teams.update(obs);
    if (gap < 3.0) {
      EXPECT_EQ(plan.group_of, (std::vector<int>{0, 0}));
      EXPECT_EQ(plan.team_size, (std::vector<int>{6, 0}));
      EXPECT_EQ(std::count(plan.attacker_of.begin(), plan.attacker_of.end(), 0), 6);
      EXPECT_EQ(plan.target[0].members, 2);
      EXPECT_EQ(plan.target[0].position, Vec2(30 + 0.5 * gap, 10));
    } else {
      EXPECT_EQ(plan.group_of, (std::vector<int>{0, 1}));
      EXPECT_EQ(plan.team_size, (std::vector<int>{3, 3}));
    }
  }
}

}  // namespace
}  // namespace herding::core
