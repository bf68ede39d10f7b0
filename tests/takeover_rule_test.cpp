// The standby's takeover rule (common/protocol/takeover_rule.h), case by case.
#include "common/protocol/takeover_rule.h"

#include <gtest/gtest.h>

#include "common/protocol/run_protocol.h"

namespace herding::core {
namespace {

// A standby that heard the primary and an agent at t = 10 and nothing since, 4 agents matched.
StandbyView silentSince10(double now) {
  StandbyView v;
  v.now = now;
  v.primary_heard = v.progress_at = 10.0;
  v.agent_heard = now - 0.05;  // the agents go on repeating themselves
  v.command_writers = 4;
  return v;
}

TEST(TakeoverRule, FollowsUntilThePrimaryIsSilentForTheTakeoverTime) {
  EXPECT_EQ(decideStandby(silentSince10(10.0 + kTakeoverAfter - 0.01), kTakeoverAfter, kFastDds29Allowances),
            StandbyDecision::kFollow);
  EXPECT_EQ(decideStandby(silentSince10(10.0 + kTakeoverAfter), kTakeoverAfter, kFastDds29Allowances),
            StandbyDecision::kTakeOver);
}

TEST(TakeoverRule, ProgressShownByTheAgentsIsNoSilence) {
  StandbyView v = silentSince10(11.0);
  v.progress_at = 10.9;  // two agents answered a newer step: the primary published it
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kFastDds29Allowances), StandbyDecision::kFollow);
}

TEST(TakeoverRule, WhileJoiningThePrimaryGetsTheJoiningAllowance) {
  StandbyView v = silentSince10(10.0 + kTakeoverAfter + 1.0);
  v.joining = true;
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kFastDds29Allowances), StandbyDecision::kFollow);
  v.now = 10.0 + kFastDds29Allowances.joining_takeover_after;
  v.agent_heard = v.now - 0.05;
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kFastDds29Allowances), StandbyDecision::kTakeOver);
  v.now = 10.0 + kTakeoverAfter + 1.0;
  v.agent_heard = v.now - 0.05;
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kNoAllowances), StandbyDecision::kTakeOver)
      << "no allowance: no extra wait";
}

TEST(TakeoverRule, LeavesWhenEveryAgentIsGoneToo) {
  StandbyView v = silentSince10(12.0);
  v.command_writers = 0;
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kFastDds29Allowances), StandbyDecision::kLeave);
  v = silentSince10(14.0);
  v.agent_heard = 14.0 - kFastDds29Allowances.intake_stall;  // matched for their lease, but silent
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kFastDds29Allowances), StandbyDecision::kLeave);
}

TEST(TakeoverRule, HearingNoAgentEitherIsFirstTakenForItsOwnIntakeStall) {
  StandbyView v = silentSince10(11.0);
  v.agent_heard = 10.0;  // 1 s: longer than two heartbeats, shorter than the intake allowance
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kFastDds29Allowances), StandbyDecision::kAwaitIntake);
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kNoAllowances), StandbyDecision::kLeave)
      << "with no intake-stall allowance, the silence limit alone";
}

TEST(TakeoverRule, WaitsForTheBurstAfterAnIntakeStall) {
  StandbyView v = silentSince10(11.0);
  v.intake_resumed = 11.0 - kFastDds29Allowances.burst_settle / 2.0;
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kFastDds29Allowances), StandbyDecision::kAwaitBurst);
  v.intake_resumed = 11.0 - kFastDds29Allowances.burst_settle;
  EXPECT_EQ(decideStandby(v, kTakeoverAfter, kFastDds29Allowances), StandbyDecision::kTakeOver);
}

TEST(TakeoverRule, ACopyBehindTheAgentsAnswersCannotGoOn) {
  EXPECT_TRUE(copyCanGoOn(300, 300)) << "every answer to its step is in";
  EXPECT_TRUE(copyCanGoOn(300, 301)) << "the agents answered the primary's next step, whose answers it lacks";
  EXPECT_TRUE(copyCanGoOn(300, -1)) << "nobody answered yet";
  EXPECT_FALSE(copyCanGoOn(0, 300)) << "a copy that never had the run";
  EXPECT_FALSE(copyCanGoOn(298, 300));
}

}  // namespace
}  // namespace herding::core
