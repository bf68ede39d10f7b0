// A world's copy of the run, alone: which answers it keeps and believes, how it credits its own
// stalls, how it takes the primary's owners and flags.
#include "common/protocol/world_run_copy.h"

#include <gtest/gtest.h>

#include "test_support.h"

namespace herding::core {
namespace {

constexpr std::uint64_t kRun = 7;

RunCopy paperCopy(const WorldProtocolConfig& config = {}) {
  return RunCopy(testing::paperScenario(), config, kRun, {});
}

CommandMessage answer(std::size_t slot, std::int64_t step, std::uint64_t owner, double vx = 0.1) {
  CommandMessage c;
  c.agent_id = testing::paperScenario().agentId(slot);
  c.run_id = kRun;
  c.owner = owner;
  c.step = step;
  c.velocity = Vec2(vx, 0.0);
  return c;
}

TEST(RunCopy, OneAgentsAnswerFarAheadProvesNothingTwoDo) {
  RunCopy run = paperCopy();
  EXPECT_FALSE(run.recordAnswer(0, answer(0, 50, 11)));  // a hostile agent's claim alone
  EXPECT_EQ(run.newest_answer, -1);
  EXPECT_TRUE(run.recordAnswer(1, answer(1, 12, 12)));
  EXPECT_EQ(run.newest_answer, 12);                      // the second newest of the agents' newest answers
  EXPECT_FALSE(run.recordAnswer(1, answer(1, 12, 12)));  // a repeat changes nothing
  EXPECT_TRUE(run.recordAnswer(2, answer(2, 30, 13)));
  EXPECT_EQ(run.newest_answer, 30);
}

TEST(RunCopy, TheOwnersAnswerIsPreferredToAnotherNoncesAndJoinRequestsAreNotKept) {
  RunCopy run = paperCopy();
  run.slots[1].owner = 5;
  run.recordAnswer(1, answer(1, 3, 9, 0.9));
  run.recordAnswer(1, answer(1, 3, 5, 0.5));
  run.recordAnswer(1, answer(1, kJoinRequestStep, 5));
  ASSERT_NE(run.answerFor(1, 3), nullptr);
  EXPECT_EQ(run.answerFor(1, 3)->owner, 5u);
  EXPECT_EQ(run.ownAnswer(1, 3)->velocity.x(), 0.5);
  EXPECT_EQ(run.answerFor(1, kJoinRequestStep), nullptr);
  run.slots[1].owner = 6;
  EXPECT_EQ(run.ownAnswer(1, 3), nullptr);  // nothing from the new owner
  EXPECT_NE(run.answerFor(1, 3), nullptr);  // but another nonce answered
}

TEST(RunCopy, KeepsTheLastAnswersAndStatesOnly) {
  RunCopy run = paperCopy();
  for (std::int64_t step = 0; step < 100; ++step) run.recordAnswer(0, answer(0, step, 1));
  EXPECT_EQ(run.slots[0].recent.size(), RunCopy::kRecentAnswers);
  EXPECT_EQ(run.answerFor(0, 35), nullptr);
  EXPECT_NE(run.answerFor(0, 36), nullptr);
  for (std::int64_t step = 0; step < 100; ++step) {
    WorldStateMessage m;
    m.step = step;
    run.keepForTakeover(m);
  }
  ASSERT_EQ(run.recent_states.size(), RunCopy::kRecentAnswers);
  EXPECT_EQ(run.recent_states.front().step, 36);
}

TEST(RunCopy, AnIntakeStallIsCreditedOnlyUpToItsAllowance) {
  WorldProtocolConfig config;
  config.allowances.intake_stall = 0.5;
  RunCopy run = paperCopy(config);
  for (RunCopy::Slot& s : run.slots) s.last_heard = 0.0;
  run.last_sample = 0.0;
  // Ticking every 50 ms (no stall of its own) and hearing nobody for 3 s.
  for (double now = 0.05; now < 3.0 + 1e-9; now += 0.05) {
    run.creditStalls(now);
    run.last_tick = now;
  }
  EXPECT_NEAR(run.slots[0].last_heard, 0.5, 1e-9);
  run.heardFrom(0, 3.0);  // the next sample ends the episode: a new one may be credited again
  EXPECT_EQ(run.intake_stall_credit, 0.0);
}

TEST(RunCopy, TimeTheNodeDidNotRunIsNobodysSilence) {
  RunCopy run = paperCopy();
  run.last_tick = 1.0;
  run.last_sample = 1.0;
  for (RunCopy::Slot& s : run.slots) s.last_heard = 1.0;
  run.creditStalls(1.2);  // descheduled for 200 ms, less the own-stall allowance
  EXPECT_NEAR(run.slots[2].last_heard, 1.0 + 0.2 - kOwnStallAllowance, 1e-9);
}

TEST(RunCopy, TakesThePrimarysOwnersAndRecordsItsLossesAtItsOwnStep) {
  RunCopy run = paperCopy();
  run.phase = WorldPhase::kRunning;
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) run.slots[slot].owner = 100 + slot;
  WorldStateMessage theirs;
  run.describe(RunPhase::kRunning, -1, theirs);
  theirs.agents[2].alive = false;
  theirs.agents[3].owner = 999;  // a process that took d3's slot
  run.reconcileAgents(theirs);
  EXPECT_FALSE(run.alive(2));
  EXPECT_EQ(run.slots[3].owner, 999u);
  EXPECT_TRUE(run.alive(3));
  ASSERT_EQ(run.monitor.summary().lost_agents.size(), 1u);
  EXPECT_EQ(run.monitor.summary().lost_agents[0].id, run.slots[2].id);
}

TEST(RunCopy, ABurstAfterAStalledIntakeCountsAsSentWhenTheStallBegan) {
  WorldProtocolConfig config;
  config.allowances.burst_settle = 0.05;
  RunCopy run = paperCopy(config);
  run.hearing.agent_heard = 1.0;
  run.noteIntake(2.0);  // nothing heard for 1 s: the intake resumes now
  EXPECT_EQ(run.heardAt(2.01), 1.0);
  EXPECT_EQ(run.heardAt(2.06), 2.06);  // the burst is over
}

}  // namespace
}  // namespace herding::core
