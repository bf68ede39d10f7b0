#pragma once
// The vocabulary of the world's side of the run protocol (docs/architecture.md, "Protocol"): its
// configuration, the events' arguments and the actions it gives its node. common/protocol/world_protocol.h
// is the state machine over them.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "common/protocol/middleware_allowances.h"
#include "common/protocol/outbox.h"
#include "common/protocol/protocol_messages.h"
#include "common/protocol/run_events.h"
#include "common/protocol/run_protocol.h"
#include "common/sim/safety_metrics.h"

namespace herding::core {

struct WorldProtocolConfig {
  ClockMode mode = ClockMode::kLockstep;
  double rate_hz = 0.0;                    // real time: steps per wall-clock second; 0 means 1/dt
  double join_timeout = 30.0;              // s to wait for every agent to join
  double command_timeout = 10.0;           // lockstep: s a live agent may leave a step unanswered
  double agent_timeout = kSilenceLimit;    // s of silence (not even a heartbeat) before an agent is lost
  int wait_readers = 0;                    // start only once this many readers matched the world state
  std::string where;                       // where the scenario is published, for messages ("on domain 4")
  bool standby = false;                    // follow a primary world's run; take it over if it goes silent
  double takeover_after = kTakeoverAfter;  // s of the primary's silence (standby)
  MiddlewareAllowances allowances = kFastDds29Allowances;
};

// Where a command came from, as the middleware knows it (discovery of the writer's partitions).
enum class CommandOrigin {
  kOwnPartition,    // a writer in the partition named after the agent it commands
  kOtherPartition,  // a writer that may not command that agent (refused and counted)
  kUnknownWriter,   // a writer whose discovery has not been heard of yet (skipped: agents repeat)
};

// What the middleware says on each tick.
struct WorldLinkStatus {
  int state_readers = 0;          // readers matched with the world-state writer (agents, recorders)
  int command_writers = 0;        // command writers matched with the world's reader
  bool end_acknowledged = false;  // every reliable reader acknowledged the last state written
  // A standby's node reads the primary's states only once it hears every agent (a stuck secured
  // handshake can take it a renewal or the join timeout): until then the primary's states cannot
  // reach it, and their absence is no silence.
  bool reading_states = true;
};

namespace world_action {
struct PublishScenario {
  ScenarioAnnouncement message;
};
// A takeover's states (the history it re-publishes, and the steps it replays from answers already
// in) are kEvery: a reader that lacks them (a recorder) needs each one. Every other state is
// kNewestOnly: the next state, or the same state again, says all it said.
struct PublishState {
  WorldStateMessage message;
  Delivery delivery = Delivery::kNewestOnly;
};
// Something to tell the user, and what it means for machines if it is an event.
struct Log {
  std::string text;
  std::optional<RunEvent> event;
};
// The join timeout: `missing` never joined. The adapter adds what the middleware knows of them.
struct JoinTimedOut {
  std::string text;
  std::vector<std::string> missing;
};
// A live agent left a lockstep step unanswered for --command-timeout.
struct CommandsTimedOut {
  std::string text;
};
// The run is over: write summary.json, close the trajectory, print `line`.
struct RunEnded {
  RunSummary summary;
  std::string line;
};
// A standby saw the primary end the run: it writes no files of its own.
struct FollowedToTheEnd {
  int outcome;
};
struct Exit {
  int code;
};
}  // namespace world_action

using WorldAction = std::variant<world_action::PublishScenario, world_action::PublishState, world_action::Log,
                                 world_action::JoinTimedOut, world_action::CommandsTimedOut, world_action::RunEnded,
                                 world_action::FollowedToTheEnd, world_action::Exit>;

enum class WorldRole {
  kPrimary,  // writes the scenario and the states
  kStandby,  // writes nothing: follows the primary's run (its states, or the agents' answers)
};

enum class WorldPhase {
  kCreated,  // before start()
  kJoining,  // publishing the scenario and the start positions; taking join requests
  kRunning,  // stepping
  kEnding,   // FINISHED published; waiting (at most kEndWaitLimit) for the agents to see it
  kDone,     // Exit given
};

}  // namespace herding::core
