// An agent's protocol, one event at a time: what it sends, computes and says for each.
#include "common/protocol/agent_protocol.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "common/io/scenario_loader.h"
#include "test_support.h"

namespace herding::core {
namespace {

constexpr std::uint64_t kRun = 42;
constexpr std::uint64_t kMe = 7;
constexpr double kStep = 1.0 / 32.0;  // ticks in these tests: every time is exact in binary

class AgentProtocolTest : public ::testing::Test {
 protected:
  void make(const std::string& id, bool wait_for_world = false) {
    AgentProtocolConfig config;
    config.id = id;
    config.owner = kMe;
    config.join_timeout = 4.0;
    config.wait_for_world = wait_for_world;
    config.where = "on domain 9";
    agent_ = std::make_unique<AgentProtocol>(config);
    agent_->start(t_);
    take();
  }
  ScenarioAnnouncement announcement(std::uint64_t run = kRun) const {
    ScenarioAnnouncement a;
    a.run_id = run;
    a.name = testing::paperScenario().name;
    a.yaml = toYaml(testing::paperScenario());
    a.defender_count = 3;
    return a;
  }
  WorldStateMessage state(std::int64_t step, RunPhase phase = RunPhase::kRunning, std::uint64_t d1_owner = kMe,
                          std::uint64_t run = kRun) const {
    WorldState w = initialState(testing::paperScenario());
    w.step = step;
    w.time = stepTime(step, 0.01);
    WorldStateMessage m;
    describeWorldState(testing::paperScenario(), w, run, phase, phase == RunPhase::kFinished ? 0 : -1,
                       {5, d1_owner, 6, 8}, m);
    return m;
  }
  void scenario(const ScenarioAnnouncement& a) {
    agent_->onScenario(a, t_);
    take();
  }
  void receive(const WorldStateMessage& m) {
    agent_->onWorldState(m, t_);
    take();
  }
  void wait(double seconds) {
    for (double left = seconds; left > 0.0; left -= kStep) {
      t_ += std::min(left, kStep);
      agent_->onTick(t_, link_);
      take();
    }
  }
  void take() {
    for (AgentAction& a : agent_->takeActions()) {
      if (auto* c = std::get_if<agent_action::SendCommand>(&a)) sent_.push_back(c->message);
      if (auto* d = std::get_if<agent_action::SendDiagnostics>(&a)) diagnostics_.push_back(d->message);
      if (auto* l = std::get_if<agent_action::Log>(&a)) {
        logs_.push_back(l->text);
        if (l->event) events_.push_back(l->event->kind);
      }
      if (std::get_if<agent_action::Reconnect>(&a)) {
        ++reconnects_;
        link_ = {};  // a fresh participant, with a fresh watch of its handshakes
      }
      if (auto* x = std::get_if<agent_action::Exit>(&a)) exit_ = x->code;
    }
  }
  bool logged(const std::string& text) const {
    for (const std::string& l : logs_) {
      if (l.find(text) != std::string::npos) return true;
    }
    return false;
  }
  // How many times the protocol told event `kind`.
  long happened(const char* kind) const { return std::count(events_.begin(), events_.end(), kind); }
  std::vector<std::string> events_;

  double t_ = 64.0;
  AgentLinkStatus link_;
  std::unique_ptr<AgentProtocol> agent_;
  std::vector<CommandMessage> sent_;
  std::vector<DiagnosticsMessage> diagnostics_;
  std::vector<std::string> logs_;
  int reconnects_ = 0;
  std::optional<int> exit_;
};

TEST_F(AgentProtocolTest, JoinsWithItsNonceAndAsksAgainUntilItHoldsItsId) {
  make("d1");
  scenario(announcement());
  ASSERT_EQ(sent_.size(), 1u);
  EXPECT_EQ(sent_[0].step, kJoinRequestStep);
  EXPECT_EQ(sent_[0].owner, kMe);
  EXPECT_EQ(sent_[0].run_id, kRun);
  EXPECT_EQ(happened(event::kJoining), 1);
  receive(state(0, RunPhase::kJoining, 0));
  wait(0.15625);
  EXPECT_EQ(sent_.size(), 2u) << "the join request again after a heartbeat period";
  EXPECT_EQ(sent_.back().step, kJoinRequestStep);
  receive(state(0, RunPhase::kRunning, 0));
  EXPECT_EQ(sent_.size(), 2u) << "not ours yet: no answer";
  EXPECT_FALSE(agent_->holdsId());
}

TEST_F(AgentProtocolTest, ComputesEachStepOnceAndAnswersARepeatedStateWithTheSameCommand) {
  make("d1");
  scenario(announcement());
  receive(state(0));
  EXPECT_TRUE(agent_->holdsId());
  ASSERT_EQ(sent_.size(), 2u);
  EXPECT_EQ(sent_[1].step, 0);
  EXPECT_EQ(agent_->computedSteps(), 1);
  EXPECT_EQ(diagnostics_.size(), 1u);
  receive(state(0));  // the world said it again (a lost answer)
  EXPECT_EQ(agent_->computedSteps(), 1) << "the brains have memory: never computed twice";
  ASSERT_EQ(sent_.size(), 3u);
  EXPECT_EQ(sent_[2].velocity, sent_[1].velocity);
  receive(state(1));
  EXPECT_EQ(agent_->computedSteps(), 2);
  receive(state(0));  // overtaken
  EXPECT_EQ(agent_->computedSteps(), 2);
  EXPECT_EQ(sent_.back().step, 1);
  wait(0.15625);
  EXPECT_EQ(sent_.back().step, 1) << "the heartbeat repeats the last answer";
}

TEST_F(AgentProtocolTest, IgnoresStatesOfAnotherRunAndRejectsMalformedOnes) {
  make("d1");
  scenario(announcement());
  receive(state(0, RunPhase::kRunning, kMe, kRun + 1));
  EXPECT_EQ(agent_->computedSteps(), 0);
  WorldStateMessage bad = state(0);
  bad.agents.pop_back();
  for (int k = 0; k < 8; ++k) receive(bad);
  EXPECT_EQ(agent_->computedSteps(), 0);
  int told = 0;
  for (const std::string& l : logs_) told += l.find("rejected a malformed world state: world state with 3 agents") == 0;
  EXPECT_EQ(told, 5) << "said five times at most";
  receive(state(0, RunPhase::kFinished, kMe, kRun + 1));
  EXPECT_FALSE(exit_) << "another run's end is not ours";
}

TEST_F(AgentProtocolTest, AnIdHeldByAnotherLiveProcessIsRefusedAfterTheGrace) {
  make("d1");
  scenario(announcement());
  for (double held = 0.0; held < kClaimGrace; held += kStep) {
    receive(state(0, RunPhase::kRunning, 99));
    wait(kStep);
  }
  EXPECT_FALSE(exit_) << "its predecessor may not be declared lost yet";
  receive(state(0, RunPhase::kRunning, 99));
  EXPECT_EQ(exit_, kAgentExitBadInput);
  EXPECT_EQ(happened(event::kIdRefused), 1);
  EXPECT_TRUE(logged("agent id 'd1' is already held by another process; refused"));
}

TEST_F(AgentProtocolTest, AnIdHeldByALostProcessIsAskedForUntilTheWorldFreesIt) {
  make("d1");
  scenario(announcement());
  WorldStateMessage dead = state(0, RunPhase::kRunning, 99);
  dead.agents[1].alive = false;
  for (int k = 0; k < 100; ++k) {
    receive(dead);
    wait(kStep);
  }
  EXPECT_FALSE(exit_);
  EXPECT_EQ(sent_.back().step, kJoinRequestStep);
  receive(state(0));
  EXPECT_TRUE(agent_->holdsId());
  EXPECT_EQ(agent_->computedSteps(), 1);
}

TEST_F(AgentProtocolTest, AnUnknownIdOrABadScenarioExits2) {
  make("d9");
  scenario(announcement());
  EXPECT_EQ(exit_, kAgentExitBadInput);
  EXPECT_TRUE(logged("unknown agent id 'd9': scenario 'paper-acc2019' has the attacker and d1..d3"));
  make("d1");
  exit_.reset();
  ScenarioAnnouncement broken = announcement();
  broken.yaml = "name: x\ndt: -1\n";
  scenario(broken);
  EXPECT_EQ(exit_, kAgentExitBadInput);
}

TEST_F(AgentProtocolTest, EndsWith0AtTheEndOfTheRun) {
  make("attacker");
  scenario(announcement());
  WorldStateMessage end = state(10, RunPhase::kFinished);
  end.agents[0].owner = kMe;
  receive(end);
  EXPECT_EQ(exit_, kAgentExitDone);
  EXPECT_EQ(happened(event::kRunEnded), 1);
  EXPECT_TRUE(logged("the run ended (world exit code 0)"));
}

TEST_F(AgentProtocolTest, NoWorldWithinTheJoinTimeoutExits3) {
  make("d1");
  wait(3.96875);
  EXPECT_FALSE(exit_);
  wait(kStep);
  EXPECT_EQ(exit_, kAgentExitNoWorld);
  EXPECT_TRUE(logged("no world appeared on domain 9 within 4 s"));
}

TEST_F(AgentProtocolTest, AVanishedWorldIsNoticedAfterTheSilenceLimitAndTheWorldTimeout) {
  make("d1");
  scenario(announcement());
  receive(state(0));
  wait(kSilenceLimit);
  EXPECT_TRUE(logged("the world is gone (silent for 0.75 s); waiting 0.5 s for it"));
  EXPECT_FALSE(exit_);
  const std::size_t before = sent_.size();
  wait(0.46875);
  EXPECT_GT(sent_.size(), before) << "heartbeats go on whatever the world's silence";
  EXPECT_FALSE(exit_);
  wait(kStep);
  EXPECT_EQ(exit_, kAgentExitNoWorld);
  EXPECT_GE(happened(event::kWorldGone), 1);
  EXPECT_TRUE(logged("the world vanished at step 0 and did not come back within 0.5 s"));
}

TEST_F(AgentProtocolTest, WithWaitForWorldAFreshParticipantJoinsTheNextWorldOnly) {
  make("d1", true);
  scenario(announcement());
  receive(state(0));
  wait(kSilenceLimit + 0.5);
  EXPECT_FALSE(exit_);
  EXPECT_EQ(reconnects_, 1);
  EXPECT_TRUE(logged("waiting for a new world (--wait-for-world)"));
  const std::size_t before = sent_.size();
  scenario(announcement(kRun));  // the lost world's scenario, still around
  EXPECT_EQ(sent_.size(), before);
  scenario(announcement(kRun + 1));
  ASSERT_EQ(sent_.size(), before + 1);
  EXPECT_EQ(sent_.back().run_id, kRun + 1);
  receive(state(0, RunPhase::kRunning, kMe, kRun + 1));
  EXPECT_EQ(sent_.back().step, 0);
}

// Secured (renew_after), a world that publishes but never gives us our slot has not heard us: its
// side of the handshake may be stuck (Fast DDS 2.9; a CI run's world timed out waiting for d2).
// A fresh participant, twice at most; never once the world holds our id.
TEST_F(AgentProtocolTest, RenewsItsParticipantWhenTheWorldItHearsDoesNotHearItsJoin) {
  AgentProtocolConfig config;
  config.id = "d1";
  config.owner = kMe;
  config.join_timeout = 60.0;
  config.renew_after = 10.0;
  agent_ = std::make_unique<AgentProtocol>(config);
  agent_->start(t_);
  take();
  scenario(announcement());
  const auto joining = [&](double seconds, std::uint64_t owner) {
    for (double left = seconds; left > 0.0; left -= 0.25) {
      receive(state(0, RunPhase::kJoining, owner));
      wait(0.25);
    }
  };
  joining(9.75, 0);
  EXPECT_EQ(reconnects_, 0) << "not before renew_after";
  joining(0.5, 0);
  EXPECT_EQ(reconnects_, 1);
  EXPECT_EQ(happened(event::kParticipantRenewed), 1);
  EXPECT_TRUE(logged("the world has not heard our join after 10 s; renewing our participant"));
  joining(30.0, 0);
  EXPECT_EQ(reconnects_, 2) << "twice at most";
  EXPECT_FALSE(exit_.has_value());

  // Heard: no renewal, however long the run takes to start.
  make("d1");
  reconnects_ = 0;
  scenario(announcement());
  joining(3.0, kMe);
  EXPECT_EQ(reconnects_, 0) << "without renew_after (unsecured) never";
  AgentProtocolConfig heard = config;
  agent_ = std::make_unique<AgentProtocol>(heard);
  agent_->start(t_);
  take();
  scenario(announcement());
  joining(25.0, kMe);
  EXPECT_EQ(reconnects_, 0) << "the world holds our id";
}

// Secured, a world discovered and not authenticated for world_handshake_stuck_after: Fast DDS
// 2.9.1's race leaves such a pair stuck for good (docs/security.md). A fresh participant, not
// before, never once authenticated, at most max_join_renewals times; none with kNoAllowances.
TEST_F(AgentProtocolTest, RenewsItsParticipantWhenTheWorldItDiscoveredStaysUnauthenticated) {
  const auto secured = [&](const MiddlewareAllowances& allowances, bool renew = true) {
    AgentProtocolConfig config;
    config.id = "d1";
    config.owner = kMe;
    config.join_timeout = 60.0;
    if (renew) config.renew_after = 10.0;
    config.allowances = allowances;
    agent_ = std::make_unique<AgentProtocol>(config);
    agent_->start(t_);
    take();
    reconnects_ = 0;
    logs_.clear();
    link_ = {};
  };
  // The world discovered, its handshake pending for `seconds` more (unless a renewal cuts it).
  const auto pending = [&](double seconds) {
    for (double left = seconds; left > 0.0; left -= kStep) {
      link_.world_unauthenticated_for += kStep;
      wait(kStep);
    }
  };
  ASSERT_EQ(kFastDds29Allowances.world_handshake_stuck_after, 3.0);
  secured(kFastDds29Allowances);
  pending(3.0 - kStep);
  EXPECT_EQ(reconnects_, 0) << "not before world_handshake_stuck_after";
  pending(kStep);
  EXPECT_EQ(reconnects_, 1);
  EXPECT_TRUE(logged("no handshake with the world in 3 s")) << (logs_.empty() ? "" : logs_.back());
  EXPECT_TRUE(logged("renewing our participant"));
  pending(3.0);
  EXPECT_EQ(reconnects_, 2) << "the new participant's handshake stuck too";
  pending(6.0);
  EXPECT_EQ(reconnects_, 2) << "max_join_renewals at most";
  pending(4.0);
  EXPECT_EQ(reconnects_, 3) << "then the renewal for no world, 10 s after the last participant";
  EXPECT_TRUE(logged("no world after 10 s; renewing our participant"));

  // Authenticated within the allowance: no renewal, however long the scenario takes.
  secured(kFastDds29Allowances);
  pending(2.5);
  link_ = {};
  wait(7.0);  // within the 10 s that renew for no world at all
  EXPECT_EQ(reconnects_, 0) << "authenticated";

  // Neither on a middleware that never leaves a handshake stuck, nor unsecured.
  secured(kNoAllowances);
  pending(9.0);
  EXPECT_EQ(reconnects_, 0) << "kNoAllowances";
  secured(kFastDds29Allowances, false);
  pending(9.0);
  EXPECT_EQ(reconnects_, 0) << "unsecured";
}

TEST_F(AgentProtocolTest, ItsOwnStallIsNotTheWorldsSilence) {
  make("d1");
  scenario(announcement());
  receive(state(0));
  t_ += 3.0;  // this process did not run for 3 s (stopped, descheduled)
  agent_->onTick(t_, link_);
  take();
  EXPECT_FALSE(exit_);
  wait(1.25);
  EXPECT_EQ(exit_, kAgentExitNoWorld) << "then the world's real silence counts";
}

}  // namespace
}  // namespace herding::core
