#include "common/protocol/state_read_gate.h"

#include <gtest/gtest.h>

namespace herding::core {
namespace {

using Action = StateReadGate::Action;
using Clock = StateReadGate::Clock;
using std::chrono::seconds;

StateReadGate::Seen seen(std::optional<int> agents, int writers, std::vector<std::string> stuck = {}) {
  return {agents, writers, std::move(stuck)};
}

// Every agent's command writer matched: the states are read at once, and only once.
TEST(StateReadGate, ReadsTheStatesOnceEveryCommandWriterIsMatched) {
  StateReadGate gate;
  const Clock::time_point t0{};
  EXPECT_EQ(gate.next(seen(std::nullopt, 0), t0), Action::kWait);  // no scenario yet
  EXPECT_EQ(gate.next(seen(4, 3), t0 + seconds(1)), Action::kWait);
  EXPECT_EQ(gate.next(seen(4, 4), t0 + seconds(2)), Action::kReadStates);
  EXPECT_TRUE(gate.shortfall().empty());
  EXPECT_EQ(gate.next(seen(4, 4), t0 + seconds(3)), Action::kWait);
}

// An agent that never comes (dead, not started) holds the reader back writer_wait after the
// scenario, then the states are read and the shortfall says how many writers there were.
TEST(StateReadGate, GoesOnWithoutAMissingAgentAfterTheWait) {
  StateReadGate gate;
  const Clock::time_point t0 = Clock::time_point{} + seconds(100);
  EXPECT_EQ(gate.next(seen(std::nullopt, 0), t0), Action::kWait);
  EXPECT_EQ(gate.next(seen(std::nullopt, 2), t0 + seconds(30)), Action::kWait);  // the window starts with the scenario
  EXPECT_EQ(gate.next(seen(4, 3), t0 + seconds(31)), Action::kWait);
  EXPECT_EQ(gate.next(seen(4, 3), t0 + seconds(40)), Action::kWait);
  EXPECT_EQ(gate.next(seen(4, 3), t0 + seconds(41)), Action::kReadStates);
  EXPECT_EQ(gate.shortfall(), "3 of 4 command writers matched after 10 s");
  EXPECT_EQ(gate.renewals(), 0);
}

// A stuck handshake: renew (before the scenario too: the stuck peer may be the world), and the
// new participant gets a whole wait of its own.
TEST(StateReadGate, RenewsOnAStuckHandshakeBeforeTheRun) {
  StateReadGate gate;
  const Clock::time_point t0{};
  EXPECT_EQ(gate.next(seen(std::nullopt, 0, {"world"}), t0 + seconds(5)), Action::kRenew);
  EXPECT_EQ(gate.next(seen(4, 2), t0 + seconds(7)), Action::kWait);
  EXPECT_EQ(gate.next(seen(4, 3, {"d2"}), t0 + seconds(12)), Action::kRenew);
  EXPECT_EQ(gate.next(seen(4, 3), t0 + seconds(21)), Action::kWait);  // 9 s after the renewal
  EXPECT_EQ(gate.next(seen(4, 4), t0 + seconds(22)), Action::kReadStates);
  EXPECT_EQ(gate.renewals(), 2);
}

// A peer that never authenticates stops the renewals after kMaxRenewals, and the recording
// goes on, saying which handshake it never got.
TEST(StateReadGate, StopsRenewingAfterTheLimitAndSaysWhy) {
  StateReadGate gate;
  Clock::time_point t{};
  for (int i = 0; i < StateReadGate::Config{}.max_renewals; ++i) {
    t += seconds(6);
    EXPECT_EQ(gate.next(seen(4, 3, {"d3"}), t), Action::kRenew) << i;
  }
  EXPECT_EQ(gate.next(seen(4, 3, {"d3"}), t + seconds(1)), Action::kWait);
  EXPECT_EQ(gate.next(seen(4, 3, {"d3"}), t + seconds(10)), Action::kReadStates);
  EXPECT_EQ(gate.shortfall(), "3 of 4 command writers matched after 10 s; no handshake with d3 after 5 renewals");
}

// Once the states are read it never renews: that would drop every agent's commands for a while.
TEST(StateReadGate, NeverRenewsOnceTheStatesAreRead) {
  StateReadGate gate;
  EXPECT_EQ(gate.next(seen(4, 4), Clock::time_point{}), Action::kReadStates);
  EXPECT_EQ(gate.next(seen(4, 3, {"d2"}), Clock::time_point{} + seconds(20)), Action::kWait);
}

}  // namespace
}  // namespace herding::core
