#include "common/protocol_messages.h"

#include <gtest/gtest.h>

#include <limits>

#include "test_support.h"

namespace herding::core {
namespace {

TEST(ProtocolMessages, SlotsAreTheAttackerThenTheDefendersInOrder) {
  EXPECT_EQ(agentSlot("attacker", 3), 0u);
  EXPECT_EQ(agentSlot("d1", 3), 1u);
  EXPECT_EQ(agentSlot("d3", 3), 3u);
  EXPECT_EQ(agentSlot("d100", 100), 100u);
  for (const char* bad : {"d0", "d4", "d01", "D1", "d", "", "x1", "d1 ", "d-1", "d99999999999"}) {
    EXPECT_FALSE(agentSlot(bad, 3).has_value()) << "'" << bad << "'";
  }
  for (std::size_t slot = 0; slot <= 12; ++slot) EXPECT_EQ(agentSlot(slotId(slot), 12), slot);
}

TEST(ProtocolMessages, AStateReadsBackExactlyAsDescribed) {
  const Scenario& s = testing::paperScenario();
  WorldState state = initialState(s);
  state.step = 1234;
  state.time = 12.34;
  state.defenders[1].alive = false;
  state.attacker.velocity = Vec2(0.1, -0.7);
  WorldStateMessage message;
  describeWorldState(state, 77, RunPhase::kRunning, -1, {5, 6, 7, 8}, message);
  EXPECT_EQ(message.run_id, 77u);
  ASSERT_EQ(message.agents.size(), 4u);
  EXPECT_EQ(message.agents[2].id, "d2");
  EXPECT_EQ(message.agents[0].role, AgentRole::kAttacker);
  EXPECT_EQ(message.agents[3].owner, 8u);
  WorldState back;
  std::string why;
  ASSERT_TRUE(readWorldState(message, s.defenderCount(), back, why)) << why;
  EXPECT_EQ(back.step, state.step);
  EXPECT_EQ(back.time, state.time);
  EXPECT_EQ(back.attacker.velocity, state.attacker.velocity);
  EXPECT_FALSE(back.defenders[1].alive);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_EQ(back.defenders[j].position, state.defenders[j].position);
}

TEST(ProtocolMessages, AStateThatDoesNotFitTheScenarioIsRefusedWithTheReason) {
  const Scenario& s = testing::paperScenario();
  WorldStateMessage good;
  describeWorldState(initialState(s), 1, RunPhase::kRunning, -1, {}, good);
  WorldState out;
  std::string why;

  WorldStateMessage m = good;
  m.agents.pop_back();
  EXPECT_FALSE(readWorldState(m, 3, out, why));
  EXPECT_EQ(why, "world state with 3 agents, expected 4");

  m = good;
  m.agents[1].id = "d7";
  EXPECT_FALSE(readWorldState(m, 3, out, why));
  EXPECT_EQ(why, "world state agent 1 is 'd7', expected d1");

  m = good;
  m.agents[3].velocity.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(readWorldState(m, 3, out, why));
  EXPECT_EQ(why, "world state with non-finite numbers for d3");

  m = good;
  m.step = -5;
  EXPECT_FALSE(readWorldState(m, 3, out, why));
  EXPECT_EQ(why, "world state with a bad step or time");
}

}  // namespace
}  // namespace herding::core
