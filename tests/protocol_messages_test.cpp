#include "common/protocol/protocol_messages.h"

#include <gtest/gtest.h>

#include <limits>

#include "test_support.h"

namespace herding::core {
namespace {

Scenario withDefenders(int n, int attackers = 1) {
  Scenario s = testing::paperScenario();
  s.defenders.positions.assign(static_cast<std::size_t>(n), Vec2::Zero());
  if (attackers > 1) {
    s.attackers.assign(static_cast<std::size_t>(attackers), s.attackers[0]);
    for (int i = 0; i < attackers; ++i) s.attackers[static_cast<std::size_t>(i)].id = listedAttackerId(i);
  }
  return s;
}

TEST(ProtocolMessages, SlotsAreTheAttackerThenTheDefendersInOrder) {
  const Scenario three = withDefenders(3);
  EXPECT_EQ(agentSlot("attacker", three), 0u);
  EXPECT_EQ(agentSlot("d1", three), 1u);
  EXPECT_EQ(agentSlot("d3", three), 3u);
  EXPECT_EQ(agentSlot("d100", withDefenders(100)), 100u);
  for (const char* bad : {"d0", "d4", "d01", "D1", "d", "", "x1", "d1 ", "d-1", "d99999999999", "a1"}) {
    EXPECT_FALSE(agentSlot(bad, three).has_value()) << "'" << bad << "'";
  }
  const Scenario twelve = withDefenders(12);
  for (std::size_t slot = 0; slot <= 12; ++slot) EXPECT_EQ(agentSlot(slotId(slot, twelve), twelve), slot);
}

// Several attackers: a1..aM first, then d1..dN; "attacker" is no longer an id.
TEST(ProtocolMessages, SeveralAttackersComeFirstInListOrder) {
  const Scenario s = withDefenders(6, 3);
  EXPECT_EQ(agentSlot("a1", s), 0u);
  EXPECT_EQ(agentSlot("a3", s), 2u);
  EXPECT_EQ(agentSlot("d1", s), 3u);
  EXPECT_EQ(agentSlot("d6", s), 8u);
  EXPECT_FALSE(agentSlot("attacker", s).has_value());
  EXPECT_FALSE(agentSlot("a4", s).has_value());
  for (std::size_t slot = 0; slot < s.agentCount(); ++slot) EXPECT_EQ(agentSlot(slotId(slot, s), s), slot);
}

TEST(ProtocolMessages, AStateReadsBackExactlyAsDescribed) {
  const Scenario& s = testing::paperScenario();
  WorldState state = initialState(s);
  state.step = 1234;
  state.time = 12.34;
  state.defenders[1].alive = false;
  state.attackers[0].velocity = Vec2(0.1, -0.7);
  WorldStateMessage message;
  describeWorldState(s, state, 77, RunPhase::kRunning, -1, {5, 6, 7, 8}, message);
  EXPECT_EQ(message.run_id, 77u);
  ASSERT_EQ(message.agents.size(), 4u);
  EXPECT_EQ(message.agents[2].id, "d2");
  EXPECT_EQ(message.agents[0].role, AgentRole::kAttacker);
  EXPECT_EQ(message.agents[3].owner, 8u);
  WorldState back;
  std::string why;
  ASSERT_TRUE(readWorldState(message, s, back, why)) << why;
  EXPECT_EQ(back.step, state.step);
  EXPECT_EQ(back.time, state.time);
  EXPECT_EQ(back.attackers[0].velocity, state.attackers[0].velocity);
  EXPECT_FALSE(back.defenders[1].alive);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_EQ(back.defenders[j].position, state.defenders[j].position);
}

TEST(ProtocolMessages, AStateThatDoesNotFitTheScenarioIsRefusedWithTheReason) {
  const Scenario& s = testing::paperScenario();
  WorldStateMessage good;
  describeWorldState(s, initialState(s), 1, RunPhase::kRunning, -1, {}, good);
  WorldState out;
  std::string why;

  WorldStateMessage m = good;
  m.agents.pop_back();
  EXPECT_FALSE(readWorldState(m, s, out, why));
  EXPECT_EQ(why, "world state with 3 agents, expected 4");

  m = good;
  m.agents[1].id = "d7";
  EXPECT_FALSE(readWorldState(m, s, out, why));
  EXPECT_EQ(why, "world state agent 1 is 'd7', expected d1");

  m = good;
  m.agents[3].velocity.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(readWorldState(m, s, out, why));
  EXPECT_EQ(why, "world state with non-finite numbers for d3");

  m = good;
  m.agents[1].role = AgentRole::kAttacker;
  EXPECT_FALSE(readWorldState(m, s, out, why));
  EXPECT_EQ(why, "world state agent d1 has the wrong role");

  m = good;
  m.step = -5;
  EXPECT_FALSE(readWorldState(m, s, out, why));
  EXPECT_EQ(why, "world state with a bad step or time");
}

}  // namespace
}  // namespace herding::core
