#pragma once
// When a recorder starts reading the world state, and when it renews its participant. Pure: the
// recorder (herd_logger record) feeds it what it sees and does what it says.
//
// A world started with --wait-readers begins once the recorder reads its state, and a command
// writer is volatile: what an agent wrote before it matched the recorder, step 0's answer among
// it, is not in the recording. So the recorder reads the state once every agent's command writer
// is matched, or once kWriterWait has passed without it (an agent that is dead or not started:
// the run goes on without it, and so does the recording). In a secured run a peer can also be
// discovered and never authenticated (Fast DDS 2.9 leaves a handshake stuck now and then,
// docs/security.md); waiting does not help then, a fresh participant does, so the recorder
// renews its own before the run begins. Once it reads the state it never renews: a renewal would
// drop the volatile commands of every agent for as long as the new handshakes take.
#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace herding::logger {

class RecordGate {
 public:
  using Clock = std::chrono::steady_clock;
  // A secured join takes 0.4-3.1 s here: a peer unauthenticated this long is stuck.
  static constexpr Clock::duration kStuckAfter = std::chrono::seconds(5);
  // How long to wait for command writers once the scenario (or a renewed participant) is there.
  static constexpr Clock::duration kWriterWait = std::chrono::seconds(10);
  // Renewals before the run at most; then the recorder goes on with what it has, and says so.
  static constexpr int kMaxRenewals = 5;

  enum class Action { kWait, kReadStates, kRenew };

  struct Seen {
    std::optional<int> agents;             // from the scenario recorded; none before it came
    int command_writers = 0;               // matched
    std::vector<std::string> stuck_peers;  // roster ids discovered kStuckAfter ago, unauthenticated
  };

  // What to do now. kReadStates is said once; kRenew is said once per renewal, and the recorder
  // renews before it asks again.
  Action next(const Seen& seen, Clock::time_point now);

  // Why the states were read without every command writer (empty if they all matched).
  const std::string& shortfall() const { return shortfall_; }
  int renewals() const { return renewals_; }

 private:
  std::optional<Clock::time_point> scenario_at_;  // its arrival, or the last renewal after it
  bool states_read_ = false;
  int renewals_ = 0;
  std::string shortfall_;
};

}  // namespace herding::logger
