#pragma once
// One world's copy of a run: the state, its monitor and metrics, the agents' slots and owners, the
// answers and states it keeps for a takeover, and how it steps. Both roles work on it: a primary
// steps it from the agents' commands, a standby follows the primary's run with it; a takeover hands
// the same copy to a primary, stepping down hands it back (common/protocol/world_protocol.h).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/herding/herding_model.h"
#include "common/protocol/world_protocol_types.h"
#include "common/scenario/scenario.h"
#include "common/sim/world.h"

namespace herding::core {

struct RunCopy {
  struct Answer {
    std::int64_t step;
    Vec2 velocity;
    std::uint64_t owner;
  };
  struct Slot {
    std::string id;
    std::uint64_t owner = 0;
    std::optional<std::int64_t> answered;  // the newest step this owner answered since it (re)joined
    Vec2 command{0.0, 0.0};
    double last_heard = 0.0;
    std::deque<Answer> recent;  // the latest answers by step (kRecentAnswers), from any nonce
  };
  // When this world heard the run's participants; a primary keeps what it heard as a standby, and
  // the other way round, for the silence rules of the role it may take next.
  struct Hearing {
    double agent_heard = 0.0;      // the newest command of this run from any agent arrived
    double primary_heard = 0.0;    // the primary's newest state (or scenario) arrived
    double intake_resumed = -1.0;  // heard something again after hearing nothing for long
    double stalled_since = 0.0;    // the last sample before that
  };
  static constexpr std::size_t kRecentAnswers = 64;

  RunCopy(const Scenario& scenario, const WorldProtocolConfig& config, std::uint64_t run_id,
          std::function<void(const WorldState&)> on_state);

  // What the node is to do, in order.
  void log(std::string text);
  void log(RunEvent event, std::string text);
  void logOnce(const std::string& key, std::string text);
  void exitWith(int code);

  bool alive(std::size_t slot) const { return state.agent(slot).alive; }
  void setAlive(std::size_t slot, bool value) { state.agent(slot).alive = value; }
  std::size_t joinedCount() const;
  // Every live agent answered the current step (lockstep: the world goes on).
  bool allAnswered() const;
  // The agent in `slot` was heard from by its owner now: it is alive, and so is this world's intake.
  void heardFrom(std::size_t slot, double now);

  // Keeps an answer; true when the run is now shown to have gone further (newest_answer).
  bool recordAnswer(std::size_t slot, const CommandMessage& command);
  // The answer to `step` of the slot's owner, or else of another nonce (or none).
  const Answer* answerFor(std::size_t slot, std::int64_t step) const;
  // The answer to `step` of the slot's owner only.
  const Answer* ownAnswer(std::size_t slot, std::int64_t step) const;

  // The current state as the message of `phase`.
  void describe(RunPhase phase, std::int32_t outcome, WorldStateMessage& out);
  // The run's first state of this copy, to the monitor and the trajectory.
  void observeStart();
  // One step with `commands`; the new state to the trajectory.
  void step();
  // Owners and liveness as the primary's state says (a standby's copy).
  void reconcileAgents(const WorldStateMessage& message);
  void keepForTakeover(WorldStateMessage message);

  // Silence is a sign of death only while the world could listen: credits the agents with time
  // this node did not run or heard no one at all (allowances.intake_stall).
  void creditStalls(double now);
  // A sample after hearing nothing at all for over two heartbeats: the intake resumes.
  void noteIntake(double now);
  // When a sample arriving now was sent, as far as the silence rules go.
  double heardAt(double now) const;

  Scenario scenario;
  WorldProtocolConfig config;
  std::uint64_t run_id;
  std::function<void(const WorldState&)> on_state;
  std::string yaml;  // the scenario as published (a standby compares the primary's to it)
  HerdingModel model;
  WorldState state;
  RunMonitor monitor;
  StepCommands commands;
  std::vector<Slot> slots;
  std::vector<std::uint64_t> owners;  // slots[i].owner, in the layout the state message needs
  std::vector<WorldAction> actions;
  std::set<std::string> logged_once;

  WorldPhase phase = WorldPhase::kCreated;
  std::optional<int> exit_code;
  double period = 0.01;  // real time: s per step
  double started = 0.0;  // start(): the join timeout counts from here
  double run_started = 0.0;
  double step_started = 0.0;  // lockstep: when the current state was first published (or followed)
  double last_tick = 0.0;
  double last_sample = 0.0;          // when the newest sample of a live agent's holder arrived
  double intake_stall_credit = 0.0;  // credited since then (at most allowances.intake_stall)
  Hearing hearing;
  std::int64_t newest_answer = -1;              // the newest step two agents answered (one alone may lie)
  std::vector<std::int64_t> newest_by_slot;     // each slot's newest answered step
  std::deque<WorldStateMessage> recent_states;  // this copy's last states (kRecentAnswers), for a takeover
  std::vector<double> step_seconds;             // lockstep: each step's wall time; real time: period error
};

std::string milliseconds(double seconds);

}  // namespace herding::core
