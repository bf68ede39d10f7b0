// The world's protocol, one event at a time: what it publishes, decides and says for each.
#include "common/world_protocol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_support.h"

namespace herding::core {
namespace {

constexpr std::uint64_t kRun = 42;

// A world over the paper scenario (the attacker and d1..d3), with helpers to feed it.
class WorldProtocolTest : public ::testing::Test {
 protected:
  void make(WorldProtocolConfig config = {}, double duration = 1.0) {
    Scenario s = testing::paperScenario();
    s.duration = duration;
    states_.clear();
    world_ = std::make_unique<WorldProtocol>(s, config, kRun, [this](const WorldState& w) { states_.push_back(w); });
    world_->start(t_);
    take();
  }

  CommandMessage command(const std::string& id, std::int64_t step, Vec2 v = Vec2(0.1, 0.0)) const {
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
      if (auto* l = std::get_if<world_action::Log>(&a)) logs_.push_back(l->text);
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
  const WorldStateMessage& last() const { return published_.back(); }

  double t_ = 64.0;
  std::map<std::string, std::uint64_t> owners_{{"attacker", 11}, {"d1", 12}, {"d2", 13}, {"d3", 14}};
  std::unique_ptr<WorldProtocol> world_;
  std::vector<WorldState> states_;
  std::vector<WorldStateMessage> published_;
  std::vector<std::string> logs_;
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
  EXPECT_TRUE(logged("d2 joined"));
  EXPECT_EQ(world_->phase(), WorldPhase::kJoining);
}

TEST_F(WorldProtocolTest, StartsOnceEveryAgentJoinedAndTheReadersAreThere) {
  WorldProtocolConfig config;
  config.wait_readers = 5;
  make(config);
  joinAll();
  EXPECT_TRUE(logged("all 4 agents joined"));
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
  EXPECT_EQ(states_[1].attacker.velocity, Vec2(0.1, 0.0));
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
  EXPECT_TRUE(logged("d2 rejoined at step"));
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
  send(command("d3", 5));  // a step never published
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
  EXPECT_TRUE(world_->state().attacker.alive);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_TRUE(world_->state().defenders[j].alive);
  const std::vector<std::string> others{"d1", "d2", "d3"};
  waitHearing(0.625, others, 1);
  EXPECT_TRUE(world_->state().attacker.alive) << "0.7 s of its silence counted";
  waitHearing(0.125, others, 1);  // then real silence counts again
  EXPECT_FALSE(world_->state().attacker.alive);
}

TEST_F(WorldProtocolTest, HearingNobodyIsTakenForItsOwnStallForTwoSecondsAtMost) {
  make();
  joinAll();
  answerAll(0);
  // Nothing from anyone: a killed process holding the lock of the world's port, or all dead.
  const double limit = kSilenceLimit + kIntakeStallLimit;
  wait(limit - 0.0625);
  EXPECT_TRUE(world_->state().attacker.alive) << "lost only kIntakeStallLimit later than one alone";
  wait(0.125);
  EXPECT_FALSE(world_->state().attacker.alive);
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

}  // namespace
}  // namespace herding::core
