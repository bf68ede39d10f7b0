// The two roles of a world on a run copy, each alone: when a primary steps down, what a takeover
// publishes, what a standby keeps before its primary is known, how it follows and when it takes over.
#include <gtest/gtest.h>

#include "common/protocol/world_primary.h"
#include "common/protocol/world_standby.h"
#include "test_support.h"

namespace herding::core {
namespace {

constexpr std::uint64_t kRun = 7;

// A copy of the paper run (attacker, d1..d3) in `phase`, every slot owned (owner = 100 + slot).
RunCopy ownedCopy(WorldPhase phase, std::uint64_t run_id = kRun) {
  WorldProtocolConfig config;
  RunCopy run(testing::paperScenario(), config, run_id, {});
  run.phase = phase;
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) run.slots[slot].owner = 100 + slot;
  return run;
}

CommandMessage answer(const RunCopy& run, std::size_t slot, std::int64_t step) {
  CommandMessage c;
  c.agent_id = run.slots[slot].id;
  c.run_id = kRun;
  c.owner = run.slots[slot].owner;
  c.step = step;
  c.velocity = Vec2(0.1, 0.0);
  return c;
}

WorldStateMessage stateAt(RunCopy& run, std::int64_t step) {
  WorldStateMessage m;
  run.describe(RunPhase::kRunning, -1, m);
  m.step = step;
  return m;
}

TEST(PrimaryRole, StepsDownForTheAgentsAnsweringAWorldAhead) {
  RunCopy run = ownedCopy(WorldPhase::kRunning);
  PrimaryRole primary;
  for (std::size_t slot : {1u, 2u}) run.recordAnswer(slot, answer(run, slot, 5));
  const PrimaryRole::StepDown why = primary.onCommand(run, 1, answer(run, 1, 5), 1.0);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("step 5 of another world"), std::string::npos) << *why;
}

TEST(PrimaryRole, StepsDownForAWriterAheadOrOutrankingItButNotForItsOwnPredecessorsLateState) {
  RunCopy run = ownedCopy(WorldPhase::kRunning);
  run.state.step = 10;
  PrimaryRole primary;
  EXPECT_FALSE(primary.onWorldState(run, stateAt(run, 10), false, 1.0));  // a tie it wins
  EXPECT_TRUE(primary.onWorldState(run, stateAt(run, 10), true, 1.0));    // a tie it loses
  EXPECT_TRUE(primary.onWorldState(run, stateAt(run, 11), false, 1.0));   // a world ahead

  // After a takeover at step 10: the old primary's state of step 10 was sent before it.
  RunCopy taken = ownedCopy(WorldPhase::kRunning);
  taken.state.step = 10;
  PrimaryRole successor;
  successor.takeOver(taken, 5.0);
  const double late_state = taken.config.allowances.late_state;
  EXPECT_FALSE(successor.onWorldState(taken, stateAt(taken, 10), true, 5.0 + 0.5 * late_state));
  EXPECT_TRUE(successor.onWorldState(taken, stateAt(taken, 10), true, 5.0 + 2.0 * late_state));
}

TEST(PrimaryRole, ATakeoverRepublishesTheCopysHistoryEveryStateOfIt) {
  RunCopy run = ownedCopy(WorldPhase::kRunning);
  for (std::int64_t step = 0; step < 3; ++step) run.keepForTakeover(stateAt(run, step));
  run.state.step = 3;
  PrimaryRole primary;
  primary.takeOver(run, 2.0);
  std::vector<std::int64_t> steps;
  bool scenario_first = false;
  for (const WorldAction& action : run.actions) {
    if (std::holds_alternative<world_action::PublishScenario>(action)) scenario_first = steps.empty();
    if (const auto* s = std::get_if<world_action::PublishState>(&action)) {
      EXPECT_EQ(s->delivery, Delivery::kEvery) << "step " << s->message.step;
      steps.push_back(s->message.step);
    }
  }
  EXPECT_TRUE(scenario_first);
  EXPECT_EQ(steps, (std::vector<std::int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(run.monitor.summary().world_takeovers.size(), 1u);
}

TEST(StandbyRole, KeepsWhatCameBeforeItsPrimaryAndFollowsOnlyItsOwnScenario) {
  RunCopy run = ownedCopy(WorldPhase::kJoining, 0);
  StandbyRole standby;
  CommandMessage early = answer(run, 0, kJoinRequestStep);
  EXPECT_TRUE(standby.keepEarly(run, early, 0.5));
  WorldStateMessage early_state = stateAt(run, 0);
  early_state.run_id = kRun;
  EXPECT_TRUE(standby.keepEarly(early_state, 0.6));

  ScenarioAnnouncement other;
  other.run_id = kRun;
  other.yaml = "name: another\n";
  EXPECT_FALSE(standby.onScenario(run, other, 1.0));
  EXPECT_TRUE(standby.awaiting());

  ScenarioAnnouncement own = other;
  own.yaml = run.yaml;
  const std::optional<StandbyRole::EarlySamples> replay = standby.onScenario(run, own, 1.0);
  ASSERT_TRUE(replay);
  EXPECT_EQ(replay->commands.size(), 1u);
  EXPECT_EQ(replay->states.size(), 1u);
  EXPECT_FALSE(standby.awaiting());
  EXPECT_EQ(run.run_id, kRun);
  EXPECT_FALSE(standby.keepEarly(run, early, 1.1));  // following: the caller handles it now
}

TEST(StandbyRole, FollowsTheRunFromTheAgentsAnswersAlone) {
  RunCopy run = ownedCopy(WorldPhase::kJoining);
  StandbyRole standby = StandbyRole::following(run, 0.0);
  // Every agent answering step 0: the primary started the run and, in lockstep, published step 1.
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    const bool progressed = run.recordAnswer(slot, answer(run, slot, 0));
    standby.onCommand(run, slot, answer(run, slot, 0), progressed, 0.1);
  }
  EXPECT_EQ(run.phase, WorldPhase::kRunning);
  EXPECT_EQ(run.state.step, 1);
  ASSERT_EQ(run.recent_states.size(), 1u);  // kept for a takeover: a recorder may lack it
  EXPECT_EQ(run.recent_states.back().step, 1);
}

TEST(StandbyRole, TakesOverOnlyOnceThePrimaryIsSilentForTakeoverAfter) {
  RunCopy run = ownedCopy(WorldPhase::kRunning);
  StandbyRole standby = StandbyRole::following(run, 1.0);
  WorldLinkStatus link;
  link.command_writers = 4;
  const double after = run.config.takeover_after;
  for (double now = 1.0; now < 1.0 + after - 0.06; now += 0.05) {
    run.hearing.agent_heard = now;  // the agents go on: only the primary is silent
    run.last_sample = now;
    ASSERT_EQ(standby.onTick(run, now, link), StandbyRole::Tick::kFollows) << "at " << now;
    run.last_tick = now;
  }
  const double now = 1.0 + after + 0.01;
  run.hearing.agent_heard = run.last_sample = now;
  EXPECT_EQ(standby.onTick(run, now, link), StandbyRole::Tick::kTakesOver);
}

}  // namespace
}  // namespace herding::core
