#pragma once
// The world's side of the run protocol (docs/architecture.md, "Protocol") as a state machine with
// no middleware, threads or clock: events in (a command arrived, a timer fired, a stop was asked),
// actions out (publish this, log that, write the run's files, exit with this code). herd_world
// turns DDS samples into these events and the actions into writes; the protocol simulator of the
// tests drives the same class over a simulated network.
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "common/herding_model.h"
#include "common/middleware_allowances.h"
#include "common/outbox.h"
#include "common/protocol_messages.h"
#include "common/run_protocol.h"
#include "common/safety_metrics.h"
#include "common/scenario.h"
#include "common/world.h"

namespace herding::core {

struct WorldProtocolConfig {
  ClockMode mode = ClockMode::kLockstep;
  double rate_hz = 0.0;                 // real time: steps per wall-clock second; 0 means 1/dt
  double join_timeout = 30.0;           // s to wait for every agent to join
  double command_timeout = 10.0;        // lockstep: s a live agent may leave a step unanswered
  double agent_timeout = kSilenceLimit; // s of silence (not even a heartbeat) before an agent is lost
  int wait_readers = 0;                 // start only once this many readers matched the world state
  std::string where;                    // where the scenario is published, for messages ("on domain 4")
  bool standby = false;                 // follow a primary world's run; take it over if it goes silent
  double takeover_after = kTakeoverAfter;  // s of the primary's silence (standby)
  MiddlewareAllowances allowances = kFastDds29Allowances;
};

// Where a command came from, as the middleware knows it (discovery of the writer's partitions).
enum class CommandOrigin {
  kOwnPartition,      // a writer in the partition named after the agent it commands
  kOtherPartition,    // a writer that may not command that agent (refused and counted)
  kUnknownWriter,     // a writer whose discovery has not been heard of yet (skipped: agents repeat)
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
struct Log {
  std::string text;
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
                                 world_action::JoinTimedOut, world_action::CommandsTimedOut,
                                 world_action::RunEnded, world_action::FollowedToTheEnd, world_action::Exit>;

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

class WorldProtocol {
 public:
  // `on_state` sees every state of the run, from the initial one on (the trajectory); it is called
  // from within the event that made the state.
  WorldProtocol(const Scenario& scenario, const WorldProtocolConfig& config, std::uint64_t run_id,
                std::function<void(const WorldState&)> on_state = {});

  // Events; `now` is a monotonic time in seconds.
  void start(double now);
  void onCommand(const CommandMessage& command, CommandOrigin origin, double now);
  void onTick(double now, const WorldLinkStatus& link);
  void onStop(double now);
  // A scenario or a state on the topic from another world (the adapter drops its own).
  // `outranks_us`: the other writer wins a tie (the adapter compares the writers' ids).
  void onScenario(const ScenarioAnnouncement& announcement, double now);
  void onWorldState(const WorldStateMessage& message, bool outranks_us, double now);

  // The actions since the last call, in order.
  std::vector<WorldAction> takeActions();
  // When onTick is due at the latest.
  double nextTick() const;

  WorldPhase phase() const { return phase_; }
  WorldRole role() const { return role_; }
  std::optional<int> exitCode() const { return exit_code_; }
  const WorldState& state() const { return state_; }
  RunSummary summary() const { return monitor_.summary(); }
  std::uint64_t runId() const { return run_id_; }
  // The owner nonce of each slot (0: not joined).
  std::uint64_t ownerOf(std::size_t slot) const { return agents_[slot].owner; }

 private:
  struct Answer {
    std::int64_t step;
    Vec2 velocity;
    std::uint64_t owner;
  };
  struct Agent {
    std::string id;
    std::uint64_t owner = 0;
    std::optional<std::int64_t> answered;  // the newest step this owner answered since it (re)joined
    Vec2 command{0.0, 0.0};
    double last_heard = 0.0;
    std::deque<Answer> recent;  // the latest answers by step (kRecentAnswers), from any nonce
  };
  static constexpr std::size_t kRecentAnswers = 64;

  bool alive(std::size_t slot) const;
  void setAlive(std::size_t slot, bool value);
  std::size_t joinedCount() const;
  bool allAnswered() const;
  void log(std::string text);
  void logOnce(const std::string& key, std::string text);
  void publish(RunPhase phase, double now, std::int32_t outcome = -1);

  void tickJoining(double now, const WorldLinkStatus& link);
  void tickRunning(double now);
  void tickStandby(double now, const WorldLinkStatus& link);
  void recordAnswer(std::size_t slot, const CommandMessage& command, double now);
  const Answer* answerFor(std::size_t slot, std::int64_t step) const;
  // Standby: follow the run up to `step`, from the primary's states where they came, otherwise from
  // the answers (lockstep; `force`: without waiting for a missing one).
  void followTo(std::int64_t step, double now, bool force = false);
  bool followStep(double now, bool force);
  bool skipToPrimaryState(double now, bool force);
  void keepForTakeover(WorldStateMessage message);
  void noteIntake(double now);
  double heardAt(double now) const;
  void adoptStep(const WorldStateMessage& next);
  void adoptPrimaryState(const WorldStateMessage& message, double now);
  void reconcileAgents(const WorldStateMessage& message);
  void startFollowing(const WorldStateMessage& first, double now);
  void takeOver(double now);
  void stepDown(const std::string& why, double now);
  void tickEnding(double now, const WorldLinkStatus& link);
  void startRun(double now);
  void creditStalls(double now);
  void declareSilentAgentsLost(double now);
  void advance(double now);       // applies the commands to the current state and goes on
  void realtimeStep(double now);  // one real-time period: counts late and missing, then advance
  void finish(int code, double now);
  void exitWith(int code);
  std::string runLine(const RunSummary& summary, double now) const;

  Scenario scenario_;
  WorldProtocolConfig config_;
  std::uint64_t run_id_;
  std::function<void(const WorldState&)> on_state_;
  HerdingModel model_;
  WorldState state_;
  RunMonitor monitor_;
  StepCommands commands_;
  std::vector<Agent> agents_;
  std::vector<std::uint64_t> owners_;  // agents_[i].owner, in the layout the state message needs
  WorldStateMessage message_;          // reused from step to step
  std::vector<WorldAction> actions_;
  std::set<std::string> logged_once_;

  WorldPhase phase_ = WorldPhase::kCreated;
  WorldRole role_ = WorldRole::kPrimary;
  // Standby: whose run it follows, and when the run last showed it goes on.
  bool following_ = false;
  std::string own_yaml_;
  double primary_heard_ = 0.0;      // the primary's newest state (or scenario) arrived
  double progress_at_ = 0.0;        // a new primary state, or an answer to a newer step, arrived
  std::int64_t newest_answer_ = -1;  // the newest step two agents answered (one alone may lie)
  std::vector<std::int64_t> newest_by_slot_;  // each slot's newest answered step
  std::int64_t primary_step_ = -1;  // the newest step of the primary's states
  std::map<std::int64_t, WorldStateMessage> primary_states_;  // received, ahead of this copy
  std::optional<std::pair<std::int64_t, double>> waiting_;   // for a missing answer to this step, since
  double agent_heard_ = 0.0;  // the newest command of this run from any agent arrived
  std::optional<std::pair<std::int64_t, double>> took_over_;  // at this step, then
  bool catching_up_ = false;  // within takeOver(): its states are Delivery::kEvery
  double intake_resumed_ = -1.0;  // a standby heard something again after hearing nothing for long
  double stalled_since_ = 0.0;    // the last sample before that
  std::deque<WorldStateMessage> recent_states_;  // this copy's last states (kRecentAnswers), for a takeover
  // Before the primary's scenario tells the run id: what came, replayed once it is known (the
  // topics are independent: states and answers can come before the scenario).
  std::vector<std::pair<WorldStateMessage, double>> early_states_;
  std::vector<std::pair<CommandMessage, double>> early_commands_;
  static constexpr std::size_t kEarlySamples = 256;
  std::optional<int> exit_code_;
  int outcome_ = kExitSuccess;
  double period_ = 0.01;        // real time: s per step
  double started_ = 0.0;        // start(): the join timeout counts from here
  bool all_joined_ = false;
  double run_started_ = 0.0;
  double step_started_ = 0.0;   // lockstep: when the current state was first published
  double next_deadline_ = 0.0;  // real time: when the current state's period ends
  double last_publish_ = 0.0;
  double last_tick_ = 0.0;
  double end_started_ = 0.0;
  double last_sample_ = 0.0;          // when the newest sample of a live agent's holder arrived
  double intake_stall_credit_ = 0.0;  // credited since then (at most allowances.intake_stall)
  std::vector<double> step_seconds_;  // lockstep: each step's wall time; real time: period error
};

}  // namespace herding::core
