#pragma once
// When a late reader of the run, a recorder or a standby world, starts reading the world state,
// and when it renews its DDS participant first. Pure: the node feeds it what it sees and does what
// it says.
//
// A world started with --wait-readers begins once that reader reads its state, and a command
// writer is volatile: what an agent wrote before it matched the reader, step 0's answer among it,
// never reaches it. So the reader reads the state once every agent's command writer is matched, or
// once `writer_wait` has passed without it (an agent that is dead or not started: the run goes on
// without it). In a secured run a peer can also be discovered and never authenticated (Fast DDS
// 2.9 leaves a handshake stuck now and then, docs/security.md); waiting does not help then, a
// fresh participant does, so the reader renews its own before the run begins. Once it reads the
// state it never renews: a renewal would drop every agent's volatile commands while the new
// handshakes run.
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "common/protocol/middleware_allowances.h"
#include "common/protocol/participant_renewal.h"

namespace herding::core {

class StateReadGate {
 public:
  using Clock = std::chrono::steady_clock;

  struct Config {
    // A peer unauthenticated this long is stuck (MiddlewareAllowances::handshake_stuck_after).
    Clock::duration stuck_after = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(kFastDds29Allowances.handshake_stuck_after));
    // How long to wait for command writers once the scenario (or a renewed participant) is there.
    Clock::duration writer_wait = std::chrono::seconds(10);
    // Renewals before the run at most; then the reader goes on with what it has, and says so.
    int max_renewals = 5;
  };

  enum class Action { kWait, kReadStates, kRenew };

  struct Seen {
    std::optional<int> agents;             // from the scenario; none before it came
    int command_writers = 0;               // matched
    std::vector<std::string> stuck_peers;  // roster ids discovered stuck_after ago, unauthenticated
  };

  StateReadGate() : StateReadGate(Config{}) {}
  explicit StateReadGate(Config config)
      : config_(config), renewal_({std::chrono::duration<double>(config.stuck_after).count(), config.max_renewals}) {}

  const Config& config() const { return config_; }

  // What to do now. kReadStates is said once; kRenew is said once per renewal, and the node renews
  // before it asks again.
  Action next(const Seen& seen, Clock::time_point now);

  // Why the states were read without every command writer (empty if they all matched).
  const std::string& shortfall() const { return shortfall_; }
  int renewals() const { return renewal_.renewals(); }
  // Why the last kRenew (for the node's log).
  const std::string& renewalReason() const { return renewal_reason_; }

 private:
  Config config_;
  std::optional<Clock::time_point> scenario_at_;  // its arrival, or the last renewal after it
  bool states_read_ = false;
  ParticipantRenewal renewal_;
  std::string renewal_reason_;
  std::string shortfall_;
};

}  // namespace herding::core
