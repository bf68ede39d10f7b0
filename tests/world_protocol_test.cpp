// The world's protocol, one event at a time: what it publishes, decides and says for each.
#include "common/protocol/world_protocol.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "test_support.h"

namespace herding::core {
namespace {

constexpr std::uint64_t kRun = 42;

// A world over the paper scenario (the attacker and d1..d3), with helpers to feed it.
class WorldProtocolTest : public ::testing::Test {
 protected:
  void make(const WorldProtocolConfig& config = {}, double duration = 1.0) {
    Scenario s = testing::paperScenario();
    s.duration = duration;
    states_.clear();
    world_ = std::make_unique<WorldProtocol>(s, config, kRun, [this](const WorldState& w) { states_.push_back(w); });
    world_->start(t_);
    take();
  }

  CommandMessage command(const std::string& id, std::int64_t step, const Vec2& v = Vec2(0.1, 0.0)) const {
    CommandMessage c;
    c.agent_id = id;
    c.run_id = kRun;
    c.owner = owners_.at(id);
    c.step = step;
    c.velocity = v;
    return c;
  }
  void send(const CommandMessage& c, CommandOrigin origin = CommandOrigin::kOwnPartition) {
    world_->onCommand(c, origin, t_);
    take();
  }
  void joinAll() {
    for (const auto& [id, owner] : owners_) send(command(id, kJoinRequestStep));
  }
  void answerAll(std::int64_t step) {
    for (const auto& [id, owner] : owners_) send(command(id, step));
  }
  void tick(double dt, WorldLinkStatus link = {}) {
    t_ += dt;
    world_->onTick(t_, link);
    take();
  }
  // Time passing as the adapter lets it, a tick at least every kPollPeriod: here every 1/32 s, so
  // that every time in these tests is exact in binary.
  void wait(double seconds, WorldLinkStatus link = {}) {
    for (double left = seconds; left > 0.0; left -= kStep) tick(std::min(left, kStep), link);
  }
  static constexpr double kStep = 1.0 / 32.0;
  // The same, with `ids` repeating their last answer every 1/8 s (their heartbeat).
  void waitHearing(double seconds, const std::vector<std::string>& ids, std::int64_t step) {
    for (double left = seconds; left > 0.0; left -= kStep) {
      tick(std::min(left, kStep));
      if (std::fmod(t_, 0.125) == 0.0) {
        for (const std::string& id : ids) send(command(id, step));
      }
    }
  }
  void take() {
    for (WorldAction& a : world_->takeActions()) {
      if (auto* s = std::get_if<world_action::PublishState>(&a)) published_.push_back(s->message);
      if (auto* l = std::get_if<world_action::Log>(&a)) {
        logs_.push_back(l->text);
        if (l->event) events_.push_back(*l->event);
      }
      if (auto* j = std::get_if<world_action::JoinTimedOut>(&a)) logs_.push_back(j->text);
      if (auto* c = std::get_if<world_action::CommandsTimedOut>(&a)) logs_.push_back(c->text);
      if (auto* r = std::get_if<world_action::RunEnded>(&a)) ended_ = *r;
      if (std::get_if<world_action::PublishScenario>(&a)) ++scenarios_;
      if (auto* x = std::get_if<world_action::Exit>(&a)) exit_ = x->code;
    }
  }
  bool logged(const std::string& text) const {
    for (const std::string& l : logs_) {
      if (l.find(text) != std::string::npos) return true;
    }
    return false;
  }
  // The protocol told event `kind` (of `agent`, at `step`; "" and -1: any).
  bool happened(const char* kind, const std::string& agent = "", std::int64_t step = -1) const {
    return std::any_of(events_.begin(), events_.end(), [&](const RunEvent& e) {
      return e.kind == kind && (agent.empty() || e.agent == agent) && (step < 0 || e.step == step);
    });
  }
  const WorldStateMessage& last() const { return published_.back(); }

  double t_ = 64.0;
  std::map<std::string, std::uint64_t> owners_{{"attacker", 11}, {"d1", 12}, {"d2", 13}, {"d3", 14}};
  std::unique_ptr<WorldProtocol> world_;
  std::vector<WorldState> states_;
  std::vector<WorldStateMessage> published_;
  std::vector<std::string> logs_;
  std::vector<RunEvent> events_;
  std::optional<world_action::RunEnded> ended_;
  std::optional<int> exit_;
  int scenarios_ = 0;
};

TEST_F(WorldProtocolTest, PublishesTheScenarioAndTheStartPositionsThenTakesJoins) {
  make();
  EXPECT_EQ(scenarios_, 1);
  EXPECT_EQ(last().phase, RunPhase::kJoining);
  EXPECT_EQ(last().agents[2].owner, 0u);
  send(command("d2", kJoinRequestStep));
  EXPECT_EQ(last().agents[2].owner, 13u) << "the owner is published at once";
  EXPECT_TRUE(happened(event::kAgentJoined, "d2"));
  EXPECT_FALSE(happened(event::kAgentJoined, "d3"));
  EXPECT_EQ(world_->phase(), WorldPhase::kJoining);
}

TEST_F(WorldProtocolTest, StartsOnceEveryAgentJoinedAndTheReadersAreThere) {
  WorldProtocolConfig config;
  config.wait_readers = 5;
  make(config);
  joinAll();
  EXPECT_TRUE(happened(event::kAllJoined, "", 0));
  EXPECT_EQ(world_->phase(), WorldPhase::kJoining);
  WorldLinkStatus link;
  link.state_readers = 4;
  tick(0.01, link);
  EXPECT_EQ(world_->phase(), WorldPhase::kJoining) << "a recorder is still missing";
  link.state_readers = 5;
  tick(0.01, link);
  EXPECT_EQ(world_->phase(), WorldPhase::kRunning);
  EXPECT_EQ(last().phase, RunPhase::kRunning);
  EXPECT_EQ(last().step, 0);
  ASSERT_EQ(states_.size(), 1u);
}

TEST_F(WorldProtocolTest, AJoinTimeoutNamesTheMissingAgentsAndExits2) {
  WorldProtocolConfig config;
  config.join_timeout = 2.0;
  make(config);
  send(command("d1", kJoinRequestStep));
  send(command("attacker", kJoinRequestStep));
  tick(1.0);
  EXPECT_FALSE(exit_);
  tick(1.0);
  EXPECT_TRUE(logged("join timeout after 2 s: no agent joined as d2, d3"));
  EXPECT_EQ(last().phase, RunPhase::kFinished);
  EXPECT_EQ(last().outcome, kExitBadInput);
  EXPECT_FALSE(ended_) << "no run, no files";
  WorldLinkStatus gone;
  gone.end_acknowledged = true;
  tick(0.01, gone);
  EXPECT_EQ(exit_, kExitBadInput);
}

TEST_F(WorldProtocolTest, LockstepWaitsForEveryLiveAgentAndRepublishesMeanwhile) {
  make();
  joinAll();
  for (const std::string id : {"attacker", "d1", "d2"}) send(command(id, 0));
  EXPECT_EQ(world_->state().step, 0) << "d3 has not answered";
  const std::size_t before = published_.size();
  tick(kHeartbeatPeriod);
  EXPECT_EQ(published_.size(), before + 1) << "the same state again after a heartbeat period";
  EXPECT_EQ(last().step, 0);
  send(command("d3", 0));
  EXPECT_EQ(world_->state().step, 1);
  EXPECT_EQ(last().step, 1);
  ASSERT_EQ(states_.size(), 2u);
  EXPECT_EQ(states_[1].attackers[0].velocity, Vec2(0.1, 0.0));
  answerAll(0);  // late duplicates of step 0 change nothing
  EXPECT_EQ(world_->state().step, 1);
}

TEST_F(WorldProtocolTest, ASilentAgentIsLostAfterTheTimeoutAndTheRunGoesOn) {
  make();
  joinAll();
  answerAll(0);
  const std::vector<std::string> others{"attacker", "d1", "d3"};
  for (const std::string& id : others) send(command(id, 1));
  waitHearing(0.71875, others, 1);
  EXPECT_EQ(world_->state().step, 1);
  EXPECT_TRUE(world_->state().defenders[1].alive) << "silent for 0.71875 s";
  waitHearing(kStep, others, 1);  // d2 silent for 0.75 s
  EXPECT_TRUE(happened(event::kAgentLost, "d2", 1));
  EXPECT_TRUE(logged("d2 lost (silent for 750 ms) at step 1"));
  EXPECT_FALSE(world_->state().defenders[1].alive);
  EXPECT_EQ(world_->state().step, 2) << "lockstep goes on without it";
  EXPECT_EQ(last().agents[2].alive, false);
  ASSERT_EQ(world_->summary().lost_agents.size(), 1u);
  EXPECT_EQ(world_->summary().lost_agents[0].id, "d2");
  EXPECT_EQ(world_->summary().lost_agents[0].time, 0.01);
}

TEST_F(WorldProtocolTest, ARestartedProcessTakesADeadSlotButASecondClaimantOfALiveOneIsRefused) {
  make();
  joinAll();
  answerAll(0);
  CommandMessage claim = command("d1", kJoinRequestStep);
  claim.owner = 99;
  send(claim);
  EXPECT_TRUE(logged("refused a second process claiming agent id 'd1' (the first one holds it)"));
  EXPECT_EQ(last().agents[1].owner, 12u);
  // d2 dies (silent), and a new d2 process asks to join.
  for (int k = 0; k < 24; ++k) {
    tick(kStep);
    for (const std::string id : {"attacker", "d1", "d3"}) send(command(id, 1));
  }
  ASSERT_FALSE(world_->state().defenders[1].alive);
  CommandMessage restart = command("d2", kJoinRequestStep);
  restart.owner = 77;
  send(restart);
  EXPECT_TRUE(happened(event::kAgentRejoined, "d2"));
  EXPECT_TRUE(world_->state().defenders[1].alive);
  EXPECT_EQ(last().agents[2].owner, 77u) << "the state goes out at once with its new owner";
  ASSERT_EQ(world_->summary().rejoined_agents.size(), 1u);
}

TEST_F(WorldProtocolTest, RefusesWhatDoesNotBelongToTheRunAndCountsWhatIsMalformed) {
  make();
  joinAll();
  CommandMessage other_run = command("d1", 0, Vec2(3, 3));
  other_run.run_id = kRun + 1;
  send(other_run);
  send(command("d1", 0), CommandOrigin::kUnknownWriter);
  CommandMessage unknown = command("d1", 0);
  unknown.agent_id = "d9";
  send(unknown);
  send(unknown);
  send(command("d2", 0), CommandOrigin::kOtherPartition);
  send(command("d3", 5));  // a step ahead: another world's (a standby that took over), kept for later
  EXPECT_EQ(world_->summary().rejected_commands, 3) << "two unknown ids, one foreign partition";
  send(command("d3", 1000));  // further ahead than any world can be: malformed
  EXPECT_EQ(world_->summary().rejected_commands, 4) << "two unknown ids, one foreign partition, one future step";
  EXPECT_TRUE(logged("refused commands from unknown agent id 'd9'"));
  EXPECT_TRUE(logged("refused commands written outside the partition of the agent they name"));
  EXPECT_EQ(world_->state().step, 0) << "none of them is an answer";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  send(command("attacker", 0));
  send(command("d1", 0, Vec2(nan, 0)));
  send(command("d2", 0));
  send(command("d3", 0));
  EXPECT_EQ(world_->state().step, 1);
  EXPECT_EQ(world_->summary().rejected_commands, 5);
  EXPECT_EQ(world_->state().defenders[0].velocity, Vec2::Zero()) << "a NaN command holds the agent still";
}

TEST_F(WorldProtocolTest, ALiveAgentThatNeverAnswersStopsTheRunWith3) {
  WorldProtocolConfig config;
  config.command_timeout = 2.0;
  make(config);
  joinAll();
  for (int k = 0; k < 64; ++k) {
    for (const std::string id : {"attacker", "d1", "d2"}) send(command(id, 0));
    send(command("d3", kJoinRequestStep));  // alive, never answering
    EXPECT_FALSE(ended_) << "at " << k * kStep << " s";
    tick(kStep);
  }
  EXPECT_TRUE(logged("no command for step 0 within 2 s from d3; stopping"));
  ASSERT_TRUE(ended_);
  EXPECT_FALSE(ended_->summary.completed);
  EXPECT_EQ(last().outcome, kExitAgentsSilent);
}

TEST_F(WorldProtocolTest, AnInterruptedRunIsNeverASuccessAndEndsWith130) {
  make({}, 0.02);
  joinAll();
  answerAll(0);
  world_->onStop(t_);
  take();
  ASSERT_TRUE(ended_);
  EXPECT_FALSE(ended_->summary.completed);
  EXPECT_FALSE(ended_->summary.success);
  EXPECT_NE(ended_->line.find("INTERRUPTED"), std::string::npos) << ended_->line;
  EXPECT_EQ(last().phase, RunPhase::kFinished);
  EXPECT_EQ(last().outcome, kExitInterrupted);
  WorldLinkStatus left;
  left.end_acknowledged = true;
  tick(0.01, left);
  EXPECT_EQ(exit_, kExitInterrupted);
}

TEST_F(WorldProtocolTest, TheEndIsRepeatedWhileAgentsRemainForTwoSecondsAtMost) {
  make({}, 0.02);
  joinAll();
  answerAll(0);
  answerAll(1);
  ASSERT_TRUE(ended_);
  EXPECT_TRUE(ended_->summary.completed);
  EXPECT_EQ(ended_->summary.steps, 2);
  WorldLinkStatus stays;
  stays.command_writers = 1;
  const std::size_t before = published_.size();
  for (int k = 0; k < 15; ++k) tick(0.125, stays);
  EXPECT_FALSE(exit_);
  EXPECT_EQ(published_.size(), before + 15) << "FINISHED again every 100 ms or more";
  EXPECT_EQ(last().phase, RunPhase::kFinished);
  tick(0.125, stays);
  EXPECT_EQ(exit_, kExitNotSuccess) << "2 s at most; 0.02 s of the paper run is not a success";
}

TEST_F(WorldProtocolTest, ItsOwnStallIsNotTheAgentsSilence) {
  make();
  joinAll();
  answerAll(0);
  tick(0.0625);
  tick(1.5);  // the world itself did not run for 1.5 s: its peers' samples wait in the middleware
  EXPECT_TRUE(world_->state().attackers[0].alive);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_TRUE(world_->state().defenders[j].alive);
  const std::vector<std::string> others{"d1", "d2", "d3"};
  waitHearing(0.625, others, 1);
  EXPECT_TRUE(world_->state().attackers[0].alive) << "0.7 s of its silence counted";
  waitHearing(0.125, others, 1);  // then real silence counts again
  EXPECT_FALSE(world_->state().attackers[0].alive);
}

TEST_F(WorldProtocolTest, HearingNobodyIsTakenForItsOwnStallForTwoSecondsAtMost) {
  make();
  joinAll();
  answerAll(0);
  // Nothing from anyone: a killed process holding the lock of the world's port, or all dead.
  const double limit = kSilenceLimit + kFastDds29Allowances.intake_stall;
  wait(limit - 0.0625);
  EXPECT_TRUE(world_->state().attackers[0].alive) << "lost only the intake stall allowance later than one alone";
  wait(0.125);
  EXPECT_FALSE(world_->state().attackers[0].alive);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_FALSE(world_->state().defenders[j].alive);
  ASSERT_TRUE(ended_) << "with nobody left the lockstep runs to the end";
  EXPECT_TRUE(ended_->summary.completed);
  EXPECT_EQ(ended_->summary.lost_agents.size(), 4u);
}

TEST_F(WorldProtocolTest, AfterAnIntakeStallEveryoneIsHeardAgainAndNobodyLost) {
  make();
  joinAll();
  answerAll(0);
  wait(1.5);  // nothing arrives, then it all does
  answerAll(1);
  EXPECT_EQ(world_->state().step, 2);
  EXPECT_TRUE(world_->summary().lost_agents.empty());
  // The next episode has its full credit again: an agent that is silent while the others talk
  // is lost after --agent-timeout.
  waitHearing(0.75, {"attacker", "d1", "d2"}, 2);
  EXPECT_FALSE(world_->state().defenders[2].alive);
  EXPECT_TRUE(world_->state().defenders[1].alive);
}

TEST_F(WorldProtocolTest, RealTimePublishesOneStatePerPeriodAndCountsLateAndMissing) {
  WorldProtocolConfig config;
  config.mode = ClockMode::kRealtime;
  config.rate_hz = 10;
  make(config);
  joinAll();
  EXPECT_EQ(last().step, 0);
  answerAll(0);
  EXPECT_EQ(world_->state().step, 0) << "real time waits for the period, not the answers";
  tick(0.1);
  EXPECT_EQ(world_->state().step, 1);
  for (const std::string id : {"attacker", "d1"}) send(command(id, 1));
  tick(0.1);
  EXPECT_EQ(world_->state().step, 2);
  EXPECT_EQ(world_->summary().late_commands, 2) << "d2 and d3 applied their step-0 commands";
  EXPECT_EQ(world_->summary().missing_commands, 0);
}

// ---- a primary and its standby, wired by hand ----

class StandbyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Scenario s = testing::paperScenario();
    s.duration = 1.0;
    WorldProtocolConfig primary_config;
    WorldProtocolConfig standby_config;
    standby_config.standby = true;
    primary_ = std::make_unique<WorldProtocol>(s, primary_config, kRun,
                                               [this](const WorldState& w) { primary_states_.push_back(w); });
    standby_ = std::make_unique<WorldProtocol>(s, standby_config, 7,
                                               [this](const WorldState& w) { standby_states_.push_back(w); });
    standby_->start(t_);
    primary_->start(t_);
    relay();
  }

  // Every action of both; what the primary publishes reaches the standby, unless `cut`.
  void relay(bool cut = false) {
    for (WorldAction& a : primary_->takeActions()) {
      if (auto* s = std::get_if<world_action::PublishState>(&a)) {
        primary_published_.push_back(s->message);
        if (!cut) standby_->onWorldState(s->message, false, t_);
      }
      if (auto* s = std::get_if<world_action::PublishScenario>(&a); s && !cut) standby_->onScenario(s->message, t_);
      if (auto* l = std::get_if<world_action::Log>(&a)) {
        logs_.push_back("primary: " + l->text);
        if (l->event) primary_events_.push_back(l->event->kind);
      }
    }
    for (WorldAction& a : standby_->takeActions()) {
      if (auto* s = std::get_if<world_action::PublishState>(&a)) {
        standby_published_.push_back(s->message);
        standby_outbox_.post(s->message, s->delivery);  // a writer that stalls: nothing taken
      }
      if (std::get_if<world_action::PublishScenario>(&a)) ++standby_scenarios_;
      if (auto* l = std::get_if<world_action::Log>(&a)) {
        logs_.push_back("standby: " + l->text);
        if (l->event) standby_events_.push_back(l->event->kind);
      }
      if (auto* x = std::get_if<world_action::Exit>(&a)) standby_exit_ = x->code;
      if (std::get_if<world_action::FollowedToTheEnd>(&a)) followed_to_end_ = true;
    }
  }
  CommandMessage command(const std::string& id, std::int64_t step) const {
    CommandMessage c;
    c.agent_id = id;
    c.run_id = kRun;
    c.owner = owners_.at(id);
    c.step = step;
    c.velocity = Vec2(0.1 * static_cast<double>(step + 1), 0.05);
    return c;
  }
  // An agent's command reaches both worlds (`to_primary` false: only the standby).
  void send(const CommandMessage& c, bool to_primary = true) {
    if (to_primary) primary_->onCommand(c, CommandOrigin::kOwnPartition, t_);
    standby_->onCommand(c, CommandOrigin::kOwnPartition, t_);
    relay();
  }
  void answerAll(std::int64_t step, bool to_primary = true) {
    for (const auto& [id, owner] : owners_) send(command(id, step), to_primary);
  }
  void tick(double dt, bool primary_alive = true, bool cut = false) {
    t_ += dt;
    WorldLinkStatus link;
    link.command_writers = 4;  // the agents are there
    if (primary_alive) primary_->onTick(t_, link);
    standby_->onTick(t_, link);
    relay(cut);
  }
  bool logged(const std::string& text) const {
    return std::any_of(logs_.begin(), logs_.end(),
                       [&](const std::string& l) { return l.find(text) != std::string::npos; });
  }
  static bool told(const std::vector<std::string>& kinds, const char* kind) {
    return std::find(kinds.begin(), kinds.end(), kind) != kinds.end();
  }
  std::vector<std::string> primary_events_, standby_events_;
  // Steps 0..5 answered; the answers to 5 reach both worlds, the primary's state 6 reaches nobody:
  // it dies at once.
  void runToStep5ThenThePrimaryDies() {
    answerAll(-1);
    for (std::int64_t k = 0; k < 5; ++k) answerAll(k);
    for (const auto& [id, owner] : owners_) {
      primary_->onCommand(command(id, 5), CommandOrigin::kOwnPartition, t_);
      standby_->onCommand(command(id, 5), CommandOrigin::kOwnPartition, t_);
    }
    relay(true);
  }

  static constexpr double kStep = 1.0 / 32.0;
  double t_ = 64.0;
  std::map<std::string, std::uint64_t> owners_{{"attacker", 11}, {"d1", 12}, {"d2", 13}, {"d3", 14}};
  std::unique_ptr<WorldProtocol> primary_, standby_;
  std::vector<WorldState> primary_states_, standby_states_;
  std::vector<WorldStateMessage> primary_published_, standby_published_;
  Outbox<WorldStateMessage> standby_outbox_;  // what the standby's writer would send after a stall
  std::vector<std::string> logs_;
  int standby_scenarios_ = 0;
  std::optional<int> standby_exit_;
  bool followed_to_end_ = false;
};

TEST_F(StandbyTest, FollowsThePrimaryStepForStepAndWritesNothing) {
  EXPECT_TRUE(logged("standby: following the primary world's run"));
  for (std::int64_t k = 0; k < 10; ++k) {
    if (k == 0) answerAll(-1);  // join requests
    answerAll(k);
  }
  EXPECT_EQ(primary_->state().step, 10);
  EXPECT_TRUE(standby_published_.empty()) << "a standby writes nothing";
  ASSERT_EQ(standby_states_.size(), primary_states_.size());
  for (std::size_t i = 0; i < primary_states_.size(); ++i) {
    EXPECT_EQ(standby_states_[i].attackers[0].position, primary_states_[i].attackers[0].position) << i;
    EXPECT_EQ(standby_states_[i].defenders[2].position, primary_states_[i].defenders[2].position) << i;
  }
  EXPECT_EQ(standby_->role(), WorldRole::kStandby);
}

TEST_F(StandbyTest, TakesTheRunOverWhenThePrimaryFallsSilent) {
  runToStep5ThenThePrimaryDies();
  for (int k = 0; k < 12; ++k) {  // 0.375 s
    tick(kStep, false);
    // The agents wait for state 6, saying so every heartbeat: they are there to take over for.
    if (k % 5 == 4) {
      for (const auto& [id, owner] : owners_) standby_->onCommand(command(id, 5), CommandOrigin::kOwnPartition, t_);
    }
  }
  EXPECT_EQ(standby_->role(), WorldRole::kStandby) << "not before --takeover-after";
  tick(kStep, false);
  EXPECT_EQ(standby_->role(), WorldRole::kPrimary);
  EXPECT_EQ(standby_scenarios_, 1) << "it announces the run again, for late agents";
  ASSERT_FALSE(standby_published_.empty());
  EXPECT_EQ(standby_published_.back().run_id, kRun) << "under the same run id";
  EXPECT_EQ(standby_published_.back().step, 6) << "it goes on from 6";
  EXPECT_EQ(standby_->state().attackers[0].position, primary_->state().attackers[0].position);
  ASSERT_EQ(standby_->summary().world_takeovers.size(), 1u);
  EXPECT_EQ(standby_->summary().world_takeovers[0].step, 6) << "every agent had answered 5: the primary had gone to 6";
  EXPECT_TRUE(told(standby_events_, event::kPrimarySilent));
}

// A takeover re-publishes the history a recorder may lack (the primary died before it got it):
// through the node's outbox every one of those states reaches the wire, in order, even when the
// writer is blocked for the whole batch; steady-state heartbeats after it replace each other.
TEST_F(StandbyTest, ATakeoversStatesAllReachTheWireThroughAStalledWriter) {
  runToStep5ThenThePrimaryDies();
  while (standby_->role() == WorldRole::kStandby) {
    tick(kStep, false);
    for (const auto& [id, owner] : owners_) standby_->onCommand(command(id, 5), CommandOrigin::kOwnPartition, t_);
  }
  for (int k = 0; k < 20; ++k) tick(kStep, false);  // heartbeats of step 6: nobody answers it
  std::vector<std::int64_t> wire;
  while (auto sample = standby_outbox_.take()) wire.push_back(sample->step);
  const std::int64_t first = wire.front();
  EXPECT_LE(first, 1) << "the history kept goes back to the first steps of this short run";
  std::vector<std::int64_t> expected;
  for (std::int64_t k = first; k <= 6; ++k) expected.push_back(k);
  expected.push_back(6);  // the newest heartbeat, the only steady-state sample left
  EXPECT_EQ(wire, expected);
  EXPECT_GE(standby_outbox_.replaced(), 3u) << "the heartbeats (every 0.15 s for 0.625 s) replaced each other";
}

TEST_F(StandbyTest, FollowsFromTheAnswersWhenThePrimarysStatesDoNotReachIt) {
  answerAll(-1);
  answerAll(0);
  // A partition between the two worlds: the agents reach both and go on with the primary.
  for (std::int64_t k = 1; k < 20; ++k) {
    for (const auto& [id, owner] : owners_) {
      primary_->onCommand(command(id, k), CommandOrigin::kOwnPartition, t_);
      standby_->onCommand(command(id, k), CommandOrigin::kOwnPartition, t_);
    }
    t_ += kStep;
    WorldLinkStatus link;
    primary_->onTick(t_, link);
    standby_->onTick(t_, link);
    relay(true);
  }
  EXPECT_EQ(standby_->role(), WorldRole::kStandby) << "the run goes on: no takeover";
  EXPECT_TRUE(standby_published_.empty());
  EXPECT_EQ(standby_->state().step, primary_->state().step) << "with every answer to a step, the primary went on";
  EXPECT_EQ(standby_states_[15].attackers[0].position, primary_states_[15].attackers[0].position);
}

TEST_F(StandbyTest, InfersALossFromTheAnswersAsThePrimaryDecidedIt) {
  answerAll(-1);
  answerAll(0);
  // d2 dies after step 0; the primary declares it lost at step 1 and goes on; its states do not
  // reach the standby, the others' answers to step 2 do.
  for (const std::string id : {"attacker", "d1", "d3"}) send(command(id, 1));
  for (int k = 0; k < 26; ++k) {
    t_ += kStep;
    WorldLinkStatus link;
    primary_->onTick(t_, link);
    relay(true);
    for (const std::string id : {"attacker", "d1", "d3"}) {
      primary_->onCommand(command(id, 1), CommandOrigin::kOwnPartition, t_);
    }
    relay(true);
  }
  ASSERT_EQ(primary_->state().step, 2);
  ASSERT_FALSE(primary_->state().defenders[1].alive);
  for (const std::string id : {"attacker", "d1", "d3"}) send(command(id, 2), true);
  relay(true);
  EXPECT_EQ(standby_->state().step, 1) << "waits kAnswerGrace for d2's answer to step 1";
  for (double waited = 0.0; waited <= kAnswerGrace; waited += kStep) {
    t_ += kStep;
    standby_->onTick(t_, {});
    relay(true);
  }
  // Then the primary's state 3 (after the answers to 2) is taken as it comes.
  EXPECT_EQ(standby_->state().step, primary_->state().step);
  EXPECT_FALSE(standby_->state().defenders[1].alive);
  ASSERT_EQ(standby_->summary().lost_agents.size(), 1u);
  EXPECT_EQ(standby_->summary().lost_agents[0].time, primary_->summary().lost_agents[0].time);
  EXPECT_EQ(standby_->state().attackers[0].position, primary_->state().attackers[0].position);
}

TEST_F(StandbyTest, APrimaryStepsDownForAWorldAheadOfIt) {
  answerAll(-1);
  answerAll(0);
  WorldStateMessage ahead = primary_published_.back();
  ahead.step += 3;
  ahead.time = stepTime(ahead.step, 0.01);
  primary_->onWorldState(ahead, false, t_);
  relay();
  EXPECT_EQ(primary_->role(), WorldRole::kStandby);
  EXPECT_TRUE(told(primary_events_, event::kSteppingDown));
  EXPECT_TRUE(logged("primary: stepping down: another world writes this run, at step 4"));
  const std::size_t published = primary_published_.size();
  tick(0.5);
  EXPECT_EQ(primary_published_.size(), published) << "a world that stepped down writes nothing";
}

TEST_F(StandbyTest, LeavesWhenThePrimaryEndsTheRun) {
  answerAll(-1);
  for (std::int64_t k = 0; k < 100; ++k) answerAll(k);
  ASSERT_EQ(primary_published_.back().phase, RunPhase::kFinished);
  EXPECT_TRUE(followed_to_end_);
  EXPECT_EQ(standby_exit_, kExitNotSuccess) << "the primary's outcome";
  EXPECT_EQ(standby_states_.size(), primary_states_.size());
}

TEST_F(StandbyTest, DoesNotFollowAnotherScenario) {
  Scenario other = testing::paperScenario();
  other.name = "another";
  WorldProtocolConfig config;
  config.standby = true;
  WorldProtocol standby(other, config, 9);
  standby.start(t_);
  ScenarioAnnouncement a;
  a.run_id = kRun;
  a.name = testing::paperScenario().name;
  a.yaml = toYaml(testing::paperScenario());
  standby.onScenario(a, t_);
  bool refused = false;
  for (WorldAction& action : standby.takeActions()) {
    if (auto* l = std::get_if<world_action::Log>(&action))
      refused |= l->text.find("not following it") != std::string::npos;
  }
  EXPECT_TRUE(refused);
  EXPECT_EQ(standby.runId(), 9u);
}

TEST_F(StandbyTest, KeepsWhatCameBeforeTheScenarioAndFollowsFromIt) {
  // A second standby whose scenario sample comes last: the states and answers before it are kept.
  Scenario sc = testing::paperScenario();
  sc.duration = 1.0;
  WorldProtocolConfig config;
  config.standby = true;
  std::vector<WorldState> late_states;
  WorldProtocol late(sc, config, 8, [&](const WorldState& w) { late_states.push_back(w); });
  late.start(t_);
  answerAll(-1);
  for (std::int64_t k = 0; k < 5; ++k) answerAll(k);
  for (const WorldStateMessage& m : primary_published_) late.onWorldState(m, false, t_);
  ScenarioAnnouncement a;
  a.run_id = kRun;
  a.name = sc.name;
  a.yaml = toYaml(sc);
  late.onScenario(a, t_);
  EXPECT_EQ(late.state().step, 5);
  ASSERT_EQ(late_states.size(), primary_states_.size()) << "its copy starts at step 0";
  EXPECT_EQ(late_states.back().attackers[0].position, primary_states_.back().attackers[0].position);
}

TEST_F(StandbyTest, LeavesWithoutWritingWhenNoAgentIsHeardEither) {
  answerAll(-1);
  for (std::int64_t k = 0; k < 5; ++k) answerAll(k);
  // The primary and every agent fall silent (the run ended unseen, or everyone died); a killed
  // agent's writer stays matched for its lease, so the link still says 4.
  for (int k = 0; k < 70 && !standby_exit_; ++k) tick(kStep, false);
  EXPECT_EQ(standby_->role(), WorldRole::kStandby) << "nothing to take over";
  EXPECT_TRUE(standby_published_.empty());
  EXPECT_EQ(standby_exit_, kExitSuccess);
  EXPECT_TRUE(followed_to_end_);
  EXPECT_GE(t_ - 64.0, kFastDds29Allowances.intake_stall) << "not before hearing nobody for the intake limit";
}

// A standby's node reads the primary's states only once it hears every agent; the primary waits for
// that reader (--wait-readers). A stuck secured handshake once kept a standby from d2 for its join
// timeout, and it took the silence of the states it did not read for the primary's death: it took
// over at step 0 and ended the run with 2. Silence counts only once it reads.
TEST_F(StandbyTest, APrimaryIsNotSilentWhileItsStandbyDoesNotReadItsStatesYet) {
  WorldLinkStatus primary_link;
  primary_link.command_writers = 4;
  WorldLinkStatus standby_link;
  standby_link.command_writers = 3;
  standby_link.reading_states = false;
  const auto wait = [&](double seconds) {
    for (double left = seconds; left > 0.0 && !standby_exit_; left -= kStep) {
      t_ += kStep;
      if (std::fmod(t_, 0.125) == 0.0) {  // the agents' join heartbeats; d2's never reach the standby
        for (const std::string id : {"attacker", "d1", "d3"}) send(command(id, kJoinRequestStep));
        primary_->onCommand(command("d2", kJoinRequestStep), CommandOrigin::kOwnPartition, t_);
      }
      primary_->onTick(t_, primary_link);
      standby_->onTick(t_, standby_link);
      relay(true);  // the primary's joining states do not reach the standby: it has no reader
    }
  };
  wait(2.0 * kFastDds29Allowances.joining_takeover_after);
  EXPECT_EQ(standby_->role(), WorldRole::kStandby) << "no reader yet: no silence";
  EXPECT_FALSE(told(standby_events_, event::kPrimarySilent));
  // It reads from now on; the states still do not come: now that is silence.
  standby_link.reading_states = true;
  wait(kFastDds29Allowances.joining_takeover_after - 0.25);
  EXPECT_EQ(standby_->role(), WorldRole::kStandby);
  wait(0.5);
  EXPECT_EQ(standby_->role(), WorldRole::kPrimary);
}

TEST_F(StandbyTest, WaitsOutItsOwnIntakeStallThenTakesOverLosingNobody) {
  answerAll(-1);
  for (std::int64_t k = 0; k < 5; ++k) answerAll(k);
  relay(true);
  // The primary dies holding the standby's port: it hears nothing for 1 s.
  for (int k = 0; k < 32; ++k) tick(kStep, false);
  EXPECT_EQ(standby_->role(), WorldRole::kStandby) << "hearing nobody at all is its own stall";
  // Then the agents' heartbeats come in a burst: it lets the burst in, then takes over.
  for (const auto& [id, owner] : owners_) standby_->onCommand(command(id, 5), CommandOrigin::kOwnPartition, t_);
  relay(true);
  for (int k = 0; k < 4; ++k) tick(kStep, false);
  EXPECT_EQ(standby_->role(), WorldRole::kPrimary);
  EXPECT_TRUE(standby_->summary().lost_agents.empty()) << "its own stall is nobody's silence";
  ASSERT_FALSE(standby_published_.empty());
  EXPECT_EQ(standby_published_.back().step, 6);
}

TEST_F(StandbyTest, APrimaryStepsDownForAgentsAnsweringAnotherWorldAhead) {
  answerAll(-1);
  answerAll(0);
  // Another world (cut off from this primary) went on to step 4: two agents answer it.
  primary_->onCommand(command("d1", 4), CommandOrigin::kOwnPartition, t_);
  EXPECT_EQ(primary_->role(), WorldRole::kPrimary) << "one agent alone proves nothing";
  primary_->onCommand(command("d2", 4), CommandOrigin::kOwnPartition, t_);
  relay(true);
  EXPECT_EQ(primary_->role(), WorldRole::kStandby);
  EXPECT_TRUE(told(primary_events_, event::kSteppingDown));
  EXPECT_TRUE(logged("primary: stepping down: the agents answer step 4 of another world"));
  EXPECT_EQ(primary_->summary().rejected_commands, 0) << "answers to another world's steps are not malformed";
}

}  // namespace
}  // namespace herding::core
