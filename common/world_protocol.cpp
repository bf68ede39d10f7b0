#include "common/world_protocol.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/run_output.h"
#include "common/scenario_loader.h"
#include "common/takeover_rule.h"

namespace herding::core {

namespace {
std::string milliseconds(double seconds) { return std::to_string(std::llround(seconds * 1000.0)); }
}  // namespace

WorldProtocol::WorldProtocol(const Scenario& scenario, const WorldProtocolConfig& config, std::uint64_t run_id,
                             std::function<void(const WorldState&)> on_state)
    : scenario_(scenario),
      config_(config),
      run_id_(run_id),
      on_state_(std::move(on_state)),
      model_(buildHerdingModel(scenario_)),
      state_(initialState(scenario_)),
      monitor_(scenario_, model_) {
  const std::size_t slots = scenario_.agentCount();
  agents_.resize(slots);
  owners_.assign(slots, 0);
  for (std::size_t slot = 0; slot < slots; ++slot) agents_[slot].id = scenario_.agentId(slot);
  commands_.attackers.assign(scenario_.attackers.size(), Vec2::Zero());
  commands_.defenders.assign(static_cast<std::size_t>(scenario_.defenderCount()), Vec2::Zero());
  newest_by_slot_.assign(slots, -1);
  const double rate = config_.rate_hz > 0.0 ? config_.rate_hz : 1.0 / scenario_.dt;
  period_ = 1.0 / rate;
  if (config_.standby) {
    role_ = WorldRole::kStandby;
    own_yaml_ = toYaml(scenario_);
  }
  step_seconds_.reserve(static_cast<std::size_t>(std::min<std::int64_t>(scenario_.stepCount(), 1 << 20)));
}

std::vector<WorldAction> WorldProtocol::takeActions() {
  std::vector<WorldAction> out;
  out.swap(actions_);
  return out;
}

bool WorldProtocol::alive(std::size_t slot) const {
  return state_.agent(slot).alive;
}

void WorldProtocol::setAlive(std::size_t slot, bool value) {
  state_.agent(slot).alive = value;
}

std::size_t WorldProtocol::joinedCount() const {
  return static_cast<std::size_t>(std::count_if(agents_.begin(), agents_.end(), [](const Agent& a) { return a.owner != 0; }));
}

bool WorldProtocol::allAnswered() const {
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    if (alive(slot) && agents_[slot].answered != state_.step) return false;
  }
  return true;
}

void WorldProtocol::log(std::string text) { actions_.push_back(world_action::Log{std::move(text)}); }

void WorldProtocol::logOnce(const std::string& key, std::string text) {
  if (logged_once_.insert(key).second) log(std::move(text));
}

void WorldProtocol::publish(RunPhase phase, double now, std::int32_t outcome) {
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) owners_[slot] = agents_[slot].owner;
  describeWorldState(scenario_, state_, run_id_, phase, outcome, owners_, message_);
  actions_.push_back(world_action::PublishState{message_, catching_up_ ? Delivery::kEvery : Delivery::kNewestOnly});
  last_publish_ = now;
}

void WorldProtocol::start(double now) {
  if (phase_ != WorldPhase::kCreated) return;
  phase_ = WorldPhase::kJoining;
  started_ = now;
  last_tick_ = now;
  if (role_ == WorldRole::kStandby) {
    primary_heard_ = progress_at_ = now;
    log("standby for scenario '" + scenario_.name + "'" + (config_.where.empty() ? "" : " " + config_.where) +
        ": waiting for its primary world");
    return;
  }
  ScenarioAnnouncement announcement;
  announcement.run_id = run_id_;
  announcement.name = scenario_.name;
  announcement.yaml = toYaml(scenario_);
  announcement.defender_count = static_cast<std::uint32_t>(scenario_.defenderCount());
  actions_.push_back(world_action::PublishScenario{std::move(announcement)});
  log("scenario '" + scenario_.name + "' published" + (config_.where.empty() ? "" : " " + config_.where) +
      ", waiting for " + std::to_string(agents_.size()) + " agents");
  publish(RunPhase::kJoining, now);
}

void WorldProtocol::onCommand(const CommandMessage& command, CommandOrigin origin, double now) {
  if (phase_ != WorldPhase::kJoining && phase_ != WorldPhase::kRunning) return;
  // A writer not yet known is skipped, not counted: agents repeat themselves every heartbeat.
  if (origin == CommandOrigin::kUnknownWriter) return;
  // Agent X's commands count only from a writer in partition X (what access control enforces).
  if (origin == CommandOrigin::kOtherPartition) {
    monitor_.countRejected(1);
    logOnce("#other-partition",
            "refused commands written outside the partition of the agent they name (counted as rejected)");
    return;
  }
  if (role_ == WorldRole::kStandby && !following_ && command.run_id != 0) {
    if (early_commands_.size() < kEarlySamples * agents_.size()) early_commands_.emplace_back(command, now);
    return;
  }
  if (command.run_id != run_id_ || run_id_ == 0) return;  // an agent still answering an earlier world
  const std::optional<std::size_t> found = agentSlot(command.agent_id, scenario_);
  if (!found) {
    monitor_.countRejected(1);
    logOnce("#unknown " + command.agent_id, "refused commands from unknown agent id '" + command.agent_id + "'");
    return;
  }
  const std::size_t slot = *found;
  Agent& agent = agents_[slot];
  noteIntake(now);
  recordAnswer(slot, command, now);
  agent_heard_ = now;
  if (role_ == WorldRole::kStandby) {
    // Owners and liveness come from the primary's states and the agents' answers (followStep).
    if (command.owner == agent.owner) {
      agent.last_heard = last_sample_ = now;
      intake_stall_credit_ = 0.0;
    }
    if (config_.mode != ClockMode::kLockstep || command.step < 0) return;
    // An answer to step 0 says the primary started the run; one to a newer step than ours, that it
    // published that step: follow it there.
    if (phase_ == WorldPhase::kJoining) {
      WorldStateMessage start;
      describeWorldState(scenario_, state_, run_id_, RunPhase::kRunning, -1, owners_, start);
      startFollowing(start, now);
    }
    if (phase_ == WorldPhase::kRunning) followTo(newest_answer_, now);
    return;
  }
  // Two agents answering a step past the next one: another world of this run is ahead (one that
  // took over while this one could not hear it); follow it.
  if (newest_answer_ > state_.step + 1 && phase_ == WorldPhase::kRunning && config_.mode == ClockMode::kLockstep) {
    stepDown("the agents answer step " + std::to_string(newest_answer_) + " of another world (this one at " +
                 std::to_string(state_.step) + ")",
             now);
    followTo(newest_answer_, now);
    return;
  }
  bool publish_now = false;
  if (agent.owner == 0) {
    agent.owner = command.owner;
    log(agent.id + " joined");
    publish_now = true;  // owners are part of the state: the agent learns it holds its id
  } else if (agent.owner != command.owner) {
    if (alive(slot) || command.step != kJoinRequestStep) {
      logOnce("#claim " + agent.id + " " + std::to_string(command.owner),
              "refused a second process claiming agent id '" + agent.id + "' (the first one holds it)");
      return;
    }
    // A lost agent restarted with the same id: the new process takes its slot.
    agent.owner = command.owner;
    agent.answered.reset();
    setAlive(slot, true);
    monitor_.rejoinAgent(agent.id, state_.time);
    log(agent.id + " rejoined at step " + std::to_string(state_.step));
    publish_now = true;
  } else if (!alive(slot)) {
    // Declared lost but still there (it was only silent): it takes its place again.
    agent.answered.reset();
    setAlive(slot, true);
    monitor_.rejoinAgent(agent.id, state_.time);
    log(agent.id + " is back (heard again) at step " + std::to_string(state_.step));
    publish_now = true;
  }
  agent.last_heard = now;
  last_sample_ = now;
  intake_stall_credit_ = 0.0;

  if (phase_ == WorldPhase::kJoining) {
    if (publish_now) publish(RunPhase::kJoining, now);
    if (!all_joined_ && joinedCount() == agents_.size()) {
      all_joined_ = true;
      for (Agent& a : agents_) a.last_heard = now;
      log("all " + std::to_string(agents_.size()) + " agents joined in " +
          formatDouble(std::round((now - started_) * 1000.0) / 1000.0) + " s");
      if (config_.wait_readers <= 0) startRun(now);
    }
    return;
  }
  if (publish_now) publish(RunPhase::kRunning, now);  // a rejoined agent needs the state at once
  if (command.step == kJoinRequestStep) return;      // a join request or an early heartbeat
  // An answer to a step ahead: another world published it (the one this one took over from, or
  // one that took over from this one while they could not reach each other). It counts once this
  // world gets there (advance). Further ahead than the answers kept, or past the run's end, it
  // answers nothing any world can have published: malformed.
  const bool plausible_ahead = command.step <= std::min<std::int64_t>(state_.step + static_cast<std::int64_t>(kRecentAnswers),
                                                                      scenario_.stepCount());
  if (command.step > state_.step && plausible_ahead) return;
  if (command.step > state_.step || command.step < kJoinRequestStep) {
    monitor_.countRejected(1);
    return;
  }
  if (agent.answered && command.step < *agent.answered) return;  // stale
  agent.answered = command.step;
  // A non-finite velocity is kept: the step rejects and counts it, and the agent holds still.
  agent.command = command.velocity;
  if (config_.mode == ClockMode::kLockstep) {
    while (phase_ == WorldPhase::kRunning && allAnswered()) advance(now);
  }
}

void WorldProtocol::onTick(double now, const WorldLinkStatus& link) {
  if (role_ == WorldRole::kStandby && (phase_ == WorldPhase::kJoining || phase_ == WorldPhase::kRunning)) {
    tickStandby(now, link);
    last_tick_ = now;
    return;
  }
  switch (phase_) {
    case WorldPhase::kJoining: tickJoining(now, link); break;
    case WorldPhase::kRunning: tickRunning(now); break;
    case WorldPhase::kEnding: tickEnding(now, link); break;
    case WorldPhase::kCreated:
    case WorldPhase::kDone: break;
  }
  last_tick_ = now;
}

void WorldProtocol::onStop(double now) {
  if (role_ == WorldRole::kStandby && phase_ != WorldPhase::kDone) {
    exitWith(kExitInterrupted);  // it writes nothing: nothing to end
    return;
  }
  switch (phase_) {
    case WorldPhase::kCreated: exitWith(kExitInterrupted); break;
    case WorldPhase::kJoining:
      outcome_ = kExitInterrupted;
      publish(RunPhase::kFinished, now, outcome_);
      phase_ = WorldPhase::kEnding;
      end_started_ = now;
      break;
    case WorldPhase::kRunning: finish(kExitInterrupted, now); break;
    case WorldPhase::kEnding:
    case WorldPhase::kDone: break;
  }
}

void WorldProtocol::tickJoining(double now, const WorldLinkStatus& link) {
  if (all_joined_ && link.state_readers >= config_.wait_readers) {
    startRun(now);
    return;
  }
  if (now - started_ >= config_.join_timeout) {
    std::vector<std::string> missing;
    for (const Agent& a : agents_) {
      if (a.owner == 0) missing.push_back(a.id);
    }
    const std::string names = commaSeparated(missing);
    world_action::JoinTimedOut timed_out;
    timed_out.text = "join timeout after " + formatDouble(config_.join_timeout) + " s: " +
                     (missing.empty() ? "fewer than " + std::to_string(config_.wait_readers) +
                                            " readers of the world state (--wait-readers)"
                                      : "no agent joined as " + names);
    timed_out.missing = std::move(missing);
    actions_.push_back(std::move(timed_out));
    outcome_ = kExitBadInput;
    publish(RunPhase::kFinished, now, outcome_);
    phase_ = WorldPhase::kEnding;
    end_started_ = now;
    return;
  }
  if (now - last_publish_ >= kHeartbeatPeriod) publish(RunPhase::kJoining, now);
}

void WorldProtocol::startRun(double now) {
  phase_ = WorldPhase::kRunning;
  run_started_ = now;
  step_started_ = now;
  next_deadline_ = now + period_;
  for (Agent& a : agents_) a.last_heard = now;  // silence counts from the start of the run
  last_sample_ = now;
  monitor_.observeState(state_);
  if (on_state_) on_state_(state_);
  publish(RunPhase::kRunning, now);
  if (state_.step >= scenario_.stepCount()) finish(kExitSuccess, now);
}

// Silence is a sign of death only while the world could listen.
void WorldProtocol::creditStalls(double now) {
  // Time this node itself was not running is nobody's silence: their samples were waiting for it.
  double credit = std::max(0.0, now - last_tick_ - kOwnStallAllowance);
  // Hearing nobody at all: more likely its own intake is stuck (allowances.intake_stall per
  // episode, which the next sample ends).
  if (now - last_sample_ > 2.0 * kHeartbeatPeriod) {
    const double intake = std::min(now - std::max(last_tick_, last_sample_ + 2.0 * kHeartbeatPeriod),
                                   config_.allowances.intake_stall - intake_stall_credit_);
    if (intake > credit) {
      intake_stall_credit_ += intake - credit;
      credit = intake;
    }
  }
  if (credit <= 0.0) return;
  for (Agent& a : agents_) a.last_heard = std::min(now, a.last_heard + credit);
}

void WorldProtocol::tickRunning(double now) {
  creditStalls(now);
  declareSilentAgentsLost(now);
  if (config_.mode == ClockMode::kLockstep) {
    while (phase_ == WorldPhase::kRunning && allAnswered()) advance(now);
    if (phase_ != WorldPhase::kRunning) return;
    if (now - step_started_ >= config_.command_timeout) {
      std::string silent;
      for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
        if (alive(slot) && agents_[slot].answered != state_.step) silent += (silent.empty() ? "" : ", ") + agents_[slot].id;
      }
      actions_.push_back(world_action::CommandsTimedOut{
          "no command for step " + std::to_string(state_.step) + " within " + formatDouble(config_.command_timeout) +
          " s from " + silent + "; stopping"});
      finish(kExitAgentsSilent, now);
      return;
    }
  } else if (now >= next_deadline_) {
    realtimeStep(now);
    if (phase_ != WorldPhase::kRunning) return;
    next_deadline_ += period_;
    // Fell behind by more than a period (a busy machine): go on from now rather than publishing a
    // burst of steps to catch up; the rate stays at most the nominal one.
    if (now > next_deadline_) next_deadline_ = now + period_;
    return;
  }
  // A lost sample is not waited for: the same state again (agents answer it with the same command).
  if (now - last_publish_ >= kHeartbeatPeriod) publish(RunPhase::kRunning, now);
}

void WorldProtocol::declareSilentAgentsLost(double now) {
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    Agent& a = agents_[slot];
    if (!alive(slot) || now - a.last_heard < config_.agent_timeout) continue;
    setAlive(slot, false);
    a.answered.reset();
    monitor_.loseAgent(a.id, state_.time);
    log(a.id + " lost (silent for " + milliseconds(now - a.last_heard) + " ms) at step " + std::to_string(state_.step) +
        ", t = " + formatDouble(state_.time) + " s; going on without it");
  }
}

void WorldProtocol::advance(double now) {
  if (config_.mode == ClockMode::kLockstep) step_seconds_.push_back(now - step_started_);
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    const Agent& a = agents_[slot];
    const Vec2 v = alive(slot) && a.answered ? a.command : Vec2::Zero();
    commands_.setSlot(slot, v);
  }
  stepWorld(state_, commands_, scenario_, monitor_);
  if (on_state_) on_state_(state_);
  if (state_.step >= scenario_.stepCount()) {
    finish(kExitSuccess, now);
    return;
  }
  // Answers that came ahead of this state (after a takeover: the previous world published it).
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    Agent& a = agents_[slot];
    if (const Answer* early = answerFor(slot, state_.step); early && early->owner == a.owner) {
      a.answered = state_.step;
      a.command = early->velocity;
    }
  }
  if (config_.mode == ClockMode::kRealtime) {
    // How far this period between two published states is from the nominal one.
    step_seconds_.push_back(std::abs(now - step_started_ - period_));
  }
  publish(RunPhase::kRunning, now);
  step_started_ = now;
}

void WorldProtocol::realtimeStep(double now) {
  std::int64_t late = 0, missing = 0;
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    if (!alive(slot) || agents_[slot].answered == state_.step) continue;
    if (agents_[slot].answered) ++late;
    else ++missing;
  }
  monitor_.countLate(late);
  monitor_.countMissing(missing);
  advance(now);
}

void WorldProtocol::finish(int code, double now) {
  const RunSummary summary = monitor_.summary();
  outcome_ = code != kExitSuccess ? code : (summary.success ? kExitSuccess : kExitNotSuccess);
  publish(RunPhase::kFinished, now, outcome_);  // first, so agents leave while the files are written
  actions_.push_back(world_action::RunEnded{summary, runLine(summary, now)});
  phase_ = WorldPhase::kEnding;
  end_started_ = now;
}

void WorldProtocol::tickEnding(double now, const WorldLinkStatus& link) {
  // Reliable readers acknowledge the end; a best-effort one may miss it, so it is said again while
  // agents' command writers are still matched (an agent leaves when it sees the end).
  if ((link.end_acknowledged && link.command_writers == 0) || now - end_started_ >= kEndWaitLimit) {
    exitWith(outcome_);
    return;
  }
  if (link.command_writers > 0 && now - last_publish_ >= kEndRepeatPeriod) {
    publish(RunPhase::kFinished, now, outcome_);
  }
}

void WorldProtocol::exitWith(int code) {
  phase_ = WorldPhase::kDone;
  exit_code_ = code;
  actions_.emplace_back(std::in_place_type<world_action::Exit>, world_action::Exit{code});
}

// ---- the standby ----

void WorldProtocol::recordAnswer(std::size_t slot, const CommandMessage& command, double now) {
  if (command.step < 0) return;
  std::deque<Answer>& recent = agents_[slot].recent;
  for (Answer& a : recent) {
    if (a.step == command.step && a.owner == command.owner) return;  // a repeat: the same answer
  }
  if (recent.size() == kRecentAnswers) recent.pop_front();
  recent.push_back({command.step, command.velocity, command.owner});
  if (command.step <= newest_by_slot_[slot]) return;
  newest_by_slot_[slot] = command.step;
  // The run went at least as far as the second newest of the agents' newest answers: a single
  // agent's claim (a hostile one's answer to a step far ahead) proves nothing.
  std::int64_t first = -1, second = -1;
  for (std::int64_t s : newest_by_slot_) {
    if (s > first) {
      second = first;
      first = s;
    } else if (s > second) {
      second = s;
    }
  }
  if (second > newest_answer_) {
    newest_answer_ = second;
    progress_at_ = std::max(progress_at_, heardAt(now));
  }
}

const WorldProtocol::Answer* WorldProtocol::answerFor(std::size_t slot, std::int64_t step) const {
  const Agent& a = agents_[slot];
  const Answer* other = nullptr;
  for (const Answer& r : a.recent) {
    if (r.step != step) continue;
    if (r.owner == a.owner) return &r;
    if (!other) other = &r;
  }
  return other;
}

void WorldProtocol::onScenario(const ScenarioAnnouncement& announcement, double now) {
  if (role_ != WorldRole::kStandby || following_ || phase_ != WorldPhase::kJoining) return;
  if (announcement.yaml != own_yaml_) {
    logOnce("#other-scenario " + std::to_string(announcement.run_id),
            "a world publishes another scenario ('" + announcement.name + "') than this standby's: not following it");
    return;
  }
  run_id_ = announcement.run_id;
  following_ = true;
  primary_heard_ = progress_at_ = agent_heard_ = now;
  log("following the primary world's run of scenario '" + scenario_.name + "'");
  // What came before, in its order; answers first: a state may need them to be followed past.
  const auto states = std::move(early_states_);
  const auto commands = std::move(early_commands_);
  early_states_.clear();
  early_commands_.clear();
  for (const auto& [command, at] : commands) {
    if (command.run_id == run_id_) onCommand(command, CommandOrigin::kOwnPartition, at);
  }
  for (const auto& [state, at] : states) onWorldState(state, false, at);
}

void WorldProtocol::onWorldState(const WorldStateMessage& message, bool outranks_us, double now) {
  if (role_ == WorldRole::kStandby && !following_) {
    if (message.run_id != 0 && early_states_.size() < kEarlySamples) early_states_.emplace_back(message, now);
    return;
  }
  if (run_id_ == 0 || message.run_id != run_id_) return;
  if (phase_ != WorldPhase::kJoining && phase_ != WorldPhase::kRunning) return;
  if (role_ == WorldRole::kPrimary) {
    // Another world writes this run: the one further ahead goes on (the writers' ids break a tie).
    // The state this world took over at, from the world it took over from, is no tie: it left
    // before the takeover (late, as when a killed primary held this world's port).
    const bool stale = took_over_ && message.step == took_over_->first && now - took_over_->second < config_.allowances.late_state;
    const bool other_ahead = message.step > state_.step || (message.step == state_.step && outranks_us && !stale);
    if (!other_ahead) {
      logOnce("#second-writer", "another world writes this run too (at step " + std::to_string(message.step) +
                                    ", this one at " + std::to_string(state_.step) + "): it is to step down");
      return;
    }
    stepDown("another world writes this run, at step " + std::to_string(message.step) + " (this one at " +
                 std::to_string(state_.step) + ")",
             now);
  }
  adoptPrimaryState(message, now);
}

void WorldProtocol::startFollowing(const WorldStateMessage& first, double now) {
  phase_ = WorldPhase::kRunning;
  run_started_ = step_started_ = now;
  for (Agent& a : agents_) a.last_heard = now;
  last_sample_ = now;
  reconcileAgents(first);
  if (first.step > 0) {
    std::string why;
    if (!readWorldState(first, scenario_, state_, why)) return;
    log("following from step " + std::to_string(first.step) + ": this standby's copy of the run begins there");
  }
  monitor_.observeState(state_);
  if (on_state_) on_state_(state_);
}

void WorldProtocol::adoptPrimaryState(const WorldStateMessage& message, double now) {
  noteIntake(now);
  primary_heard_ = std::max(primary_heard_, heardAt(now));
  if (message.step > primary_step_) {
    primary_step_ = message.step;
    progress_at_ = std::max(progress_at_, heardAt(now));
  }
  if (message.phase == RunPhase::kFinished) {
    // Its last state comes with it: this copy of the trajectory is whole too.
    if (phase_ == WorldPhase::kRunning && message.step > state_.step) {
      primary_states_[message.step] = message;
      followTo(message.step, now);
    }
    log("the primary world ended the run (exit code " + std::to_string(message.outcome) + "); the standby leaves");
    actions_.push_back(world_action::FollowedToTheEnd{message.outcome});
    exitWith(message.outcome);
    return;
  }
  if (message.phase == RunPhase::kJoining) {
    if (phase_ == WorldPhase::kJoining) reconcileAgents(message);
    return;
  }
  if (phase_ == WorldPhase::kJoining) {
    startFollowing(message, now);
    if (message.step <= state_.step) return;
  }
  if (message.step < state_.step) return;  // overtaken
  if (message.step == state_.step) {
    // The same step said again (with a loss or a rejoin maybe), or one this copy inferred first.
    WorldState theirs;
    std::string why;
    if (readWorldState(message, scenario_, theirs, why)) {
      bool same = true;
      for (std::size_t slot = 0; same && slot < theirs.slotCount(); ++slot) {
        same = theirs.agent(slot).position == state_.agent(slot).position;
      }
      if (!same) {
        logOnce("#diverged", "this standby's copy differed from the primary's at step " + std::to_string(message.step) +
                                 ": it takes the primary's");
        state_ = theirs;
      }
    }
    reconcileAgents(message);
    return;
  }
  primary_states_[message.step] = message;
  while (primary_states_.size() > kRecentAnswers) primary_states_.erase(primary_states_.begin());
  followTo(message.step, now);
}

// Owners and liveness as the primary's state says; each change is recorded at this copy's step,
// as the primary recorded it at its own (it publishes a change at once, or with the next step).
void WorldProtocol::reconcileAgents(const WorldStateMessage& message) {
  if (message.agents.size() != agents_.size()) return;
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    const AgentStatus& theirs = message.agents[slot];
    Agent& a = agents_[slot];
    if (theirs.owner != 0 && theirs.owner != a.owner) {
      const bool rejoin = a.owner != 0 && phase_ == WorldPhase::kRunning;
      a.owner = theirs.owner;
      a.answered.reset();
      // The primary heard the new owner just now; this copy heard it under a nonce it did not know.
      a.last_heard = std::max(a.last_heard, primary_heard_);
      if (rejoin && theirs.alive) {
        setAlive(slot, true);
        monitor_.rejoinAgent(a.id, state_.time);
      }
    }
    if (phase_ != WorldPhase::kRunning || theirs.alive == alive(slot)) continue;
    setAlive(slot, theirs.alive);
    if (theirs.alive) monitor_.rejoinAgent(a.id, state_.time);
    else monitor_.loseAgent(a.id, state_.time);
  }
}

// Up to `step` (the run showed it got there), and further while every live agent answered the
// step this copy is at: in lockstep the primary goes on at once then.
void WorldProtocol::followTo(std::int64_t step, double now, bool force) {
  const auto answered = [this] {
    for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
      const Answer* answer = answerFor(slot, state_.step);
      if (alive(slot) && !(answer && answer->owner == agents_[slot].owner)) return false;
    }
    return true;
  };
  while (phase_ == WorldPhase::kRunning && state_.step < scenario_.stepCount() &&
         (state_.step < step || (config_.mode == ClockMode::kLockstep && answered())) && followStep(now, force)) {
  }
}

// The step after this one, with the primary's decisions: its flags (a loss or a rejoin it
// decided at this step), the answers to this step as the commands it applied, its positions.
void WorldProtocol::adoptStep(const WorldStateMessage& next) {
  WorldState theirs;
  std::string why;
  if (!readWorldState(next, scenario_, theirs, why)) {
    logOnce("#bad-primary-state", "refused a state of the primary: " + why);
    return;
  }
  reconcileAgents(next);
  keepForTakeover(next);
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    const Answer* a = answerFor(slot, state_.step);
    const AgentState& applied = theirs.agent(slot);
    const Vec2 v = a && a->owner == agents_[slot].owner ? a->velocity : applied.velocity;
    commands_.setSlot(slot, v);
  }
  const bool next_step = next.step == state_.step + 1;
  if (next_step) monitor_.observeCommands(state_, commands_);
  else logOnce("#gap", "this standby missed the primary's states " + std::to_string(state_.step + 1) + ".." +
                           std::to_string(next.step - 1) + ": its copy lacks them (a primary started with --wait-readers "
                           "counting this standby waits for it)");
  state_ = theirs;
  monitor_.observeState(state_);
  if (on_state_) on_state_(state_);
}

// One step further, if the run shows it went there. From the primary's state when it came;
// otherwise (lockstep) from the answers: the primary published the next step, so every live agent
// had answered this one, those with none it declared lost here, a new nonce's answer is a process
// that took a lost agent's slot, and the answers are the commands it applied. A missing answer is
// waited for kAnswerGrace (it may come after another agent's answer to the next step).
bool WorldProtocol::followStep(double now, bool force) {
  const auto next = primary_states_.find(state_.step + 1);
  if (next == primary_states_.end() && !primary_states_.empty() && primary_states_.begin()->first <= state_.step + 1) {
    primary_states_.erase(primary_states_.begin(), primary_states_.upper_bound(state_.step));
  }
  if (next != primary_states_.end() || (config_.mode != ClockMode::kLockstep && !primary_states_.empty())) {
    const WorldStateMessage message = next != primary_states_.end() ? next->second : primary_states_.begin()->second;
    primary_states_.erase(primary_states_.begin(), primary_states_.upper_bound(message.step));
    adoptStep(message);
    waiting_.reset();
    return true;
  }
  if (config_.mode != ClockMode::kLockstep) return false;
  // A live agent's missing answer: if it answered a later step, it was alive and its command is
  // only late (wait for it, or for the primary's state). If it answered nothing since and this
  // copy has not heard it for about the silence limit either (the primary loses nobody sooner;
  // time this standby's own intake stalled is credited, creditStalls), it is lost (the primary
  // cannot have gone on without it otherwise), once the primary's states are not coming and the
  // grace is over: a late answer is the likelier while they come. Without the silence rule a
  // standby deaf for 0.9 s after the primary's kill -9 lost an agent whose answer the primary had,
  // and published that copy at takeover (docs/reliability.md).
  bool complete = true, lost_only = true;
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    const Answer* answer = answerFor(slot, state_.step);
    if (!alive(slot) || (answer && answer->owner == agents_[slot].owner)) continue;
    complete = false;
    const bool silent = force || now - agents_[slot].last_heard >= config_.agent_timeout - kAnswerGrace;
    lost_only &= newest_by_slot_[slot] < state_.step && silent;
  }
  if (!complete) {
    if (!lost_only) return skipToPrimaryState(now, force);
    if (!force) {
      if (!waiting_ || waiting_->first != state_.step) waiting_ = std::make_pair(state_.step, now);
      if (now - waiting_->second < kAnswerGrace || now - primary_heard_ < kAnswerGrace) return false;
    }
  }
  waiting_.reset();
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    Agent& a = agents_[slot];
    const Answer* answer = answerFor(slot, state_.step);
    Vec2 v = Vec2::Zero();
    if (answer && (answer->owner == a.owner || !alive(slot))) {
      if (!alive(slot)) {
        a.owner = answer->owner;
        setAlive(slot, true);
        monitor_.rejoinAgent(a.id, state_.time);
        log(a.id + " rejoined at step " + std::to_string(state_.step) + " (followed)");
      }
      v = answer->velocity;
    } else if (alive(slot)) {
      setAlive(slot, false);
      monitor_.loseAgent(a.id, state_.time);
      log(a.id + " lost at step " + std::to_string(state_.step) + " (followed)");
    }
    commands_.setSlot(slot, v);
  }
  stepWorld(state_, commands_, scenario_, monitor_);
  if (on_state_) on_state_(state_);
  // Kept for a takeover: the primary published it, but a recorder may not have got it (nor the
  // primary's last states before it died, adopted or not: all of the last 64 are kept).
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) owners_[slot] = agents_[slot].owner;
  WorldStateMessage inferred;
  describeWorldState(scenario_, state_, run_id_, RunPhase::kRunning, -1, owners_, inferred);
  keepForTakeover(std::move(inferred));
  return true;
}

// A sample after hearing nothing at all for over two heartbeats: the intake resumes (the standby's
// own, when a killed primary held its port), and what waited in it comes in a burst.
void WorldProtocol::noteIntake(double now) {
  const double heard = std::max(agent_heard_, primary_heard_);
  if (now - heard > 2.0 * kHeartbeatPeriod) {
    intake_resumed_ = now;
    stalled_since_ = heard;
  }
}

// When a sample arriving now was sent, as far as the silence rules go: a burst's samples waited
// in the intake, and say nothing of the primary after the stall began.
double WorldProtocol::heardAt(double now) const {
  return now - intake_resumed_ < config_.allowances.burst_settle ? std::min(now, stalled_since_) : now;
}

void WorldProtocol::keepForTakeover(WorldStateMessage message) {
  recent_states_.push_back(std::move(message));
  if (recent_states_.size() > kRecentAnswers) recent_states_.pop_front();
}

// The last resort of a copy that cannot go on (an answer it needs never came, nor the primary's
// state for the next step, and a later state did): on from that later state, without the steps
// between (logged; the copy's trajectory lacks them).
bool WorldProtocol::skipToPrimaryState(double now, bool force) {
  if (primary_states_.empty()) return false;
  if (!force) {
    if (!waiting_ || waiting_->first != state_.step) waiting_ = std::make_pair(state_.step, now);
    if (now - waiting_->second < kAnswerGrace) return false;
  }
  const WorldStateMessage message = primary_states_.begin()->second;
  primary_states_.erase(primary_states_.begin());
  adoptStep(message);
  waiting_.reset();
  return true;
}

void WorldProtocol::tickStandby(double now, const WorldLinkStatus& link) {
  // Time this standby itself did not run is not the primary's silence.
  const double stalled = now - last_tick_ - kOwnStallAllowance;
  if (stalled > 0.0) {
    primary_heard_ = std::min(now, primary_heard_ + stalled);
    progress_at_ = std::min(now, progress_at_ + stalled);
    agent_heard_ = std::min(now, agent_heard_ + stalled);
  }
  if (following_ && !link.reading_states) primary_heard_ = progress_at_ = now;  // not listening yet
  if (!following_) {
    if (now - started_ >= config_.join_timeout) {
      log("no primary world of scenario '" + scenario_.name + "' appeared within " +
          formatDouble(config_.join_timeout) + " s");
      exitWith(kExitBadInput);
    }
    return;
  }
  if (phase_ == WorldPhase::kRunning) {
    // The agents' silence as the primary counts it, should this copy take over: time in which this
    // standby heard no agent at all (its own intake stalled) is nobody's silence.
    creditStalls(now);
    followTo(std::max(newest_answer_, primary_step_), now);
  }
  StandbyView view;
  view.now = now;
  view.joining = phase_ == WorldPhase::kJoining;
  view.primary_heard = primary_heard_;
  view.progress_at = progress_at_;
  view.agent_heard = agent_heard_;
  view.intake_resumed = intake_resumed_;
  view.command_writers = link.command_writers;
  switch (decideStandby(view, config_.takeover_after, config_.allowances)) {
    case StandbyDecision::kFollow:
    case StandbyDecision::kAwaitIntake:
    case StandbyDecision::kAwaitBurst: return;
    case StandbyDecision::kLeave: {
      // It leaves with its copy's outcome if that copy reached the end, otherwise with 0 (a
      // standby that took nothing over failed nothing).
      const bool at_end = state_.step >= scenario_.stepCount();
      const int outcome = !at_end ? kExitSuccess : monitor_.summary().success ? kExitSuccess : kExitNotSuccess;
      log(std::string(at_end ? "the run reached its end" : "the primary fell silent") +
          " and every agent left; the standby leaves (exit code " + std::to_string(outcome) + ")");
      actions_.push_back(world_action::FollowedToTheEnd{outcome});
      exitWith(outcome);
      return;
    }
    case StandbyDecision::kTakeOver: break;
  }
  // Catch up on what the agents answered: the primary may have published steps this copy missed.
  if (phase_ == WorldPhase::kRunning && config_.mode == ClockMode::kLockstep) {
    followTo(newest_answer_, now, true);
    if (!copyCanGoOn(state_.step, newest_answer_)) {
      logOnce("#cannot-take-over", "the primary went silent, but the agents answer step " + std::to_string(newest_answer_) +
                                       " and this standby's copy is at " + std::to_string(state_.step) +
                                       ": it lacks the steps between, so it cannot take the run over (its state reader "
                                       "matched late: start the primary with --wait-readers counting this standby)");
      return;
    }
  }
  takeOver(now);
}

void WorldProtocol::takeOver(double now) {
  role_ = WorldRole::kPrimary;
  took_over_ = std::make_pair(state_.step, now);
  const double silent = now - primary_heard_;
  monitor_.takeOver({state_.time, state_.step, silent});
  log("the primary world went silent " + milliseconds(silent) + " ms ago at step " + std::to_string(state_.step) +
      "; this standby takes the run over");
  ScenarioAnnouncement announcement;
  announcement.run_id = run_id_;
  announcement.name = scenario_.name;
  announcement.yaml = own_yaml_;
  announcement.defender_count = static_cast<std::uint32_t>(scenario_.defenderCount());
  actions_.push_back(world_action::PublishScenario{std::move(announcement)});
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    Agent& a = agents_[slot];
    a.answered.reset();
    if (const Answer* answer = answerFor(slot, state_.step); answer && answer->owner == a.owner) {
      a.answered = state_.step;
      a.command = answer->velocity;
    }
  }
  if (phase_ == WorldPhase::kJoining) {
    publish(RunPhase::kJoining, now);
    return;
  }
  step_started_ = now;
  next_deadline_ = now + period_;
  // This copy's last 64 states, then the one it is at, even when every answer to it is in: the
  // old world may have died before a recorder got them (a CI run's recording lacked a step); then
  // on. Agents ignore the older ones; an exporter keeps the first of each step (the same state).
  // Also at the run's last step: the recorder may lack the steps before it.
  for (WorldStateMessage& m : recent_states_) {
    if (m.step < state_.step) actions_.push_back(world_action::PublishState{std::move(m), Delivery::kEvery});
  }
  recent_states_.clear();
  if (state_.step >= scenario_.stepCount()) {
    finish(kExitSuccess, now);  // the last state was reached; its end did not reach this standby
    return;
  }
  catching_up_ = true;
  publish(RunPhase::kRunning, now);
  if (config_.mode == ClockMode::kLockstep) {
    while (phase_ == WorldPhase::kRunning && allAnswered()) advance(now);
  }
  catching_up_ = false;
}

void WorldProtocol::stepDown(const std::string& why, double now) {
  role_ = WorldRole::kStandby;
  following_ = true;
  if (own_yaml_.empty()) own_yaml_ = toYaml(scenario_);
  primary_heard_ = progress_at_ = now;
  log("stepping down: " + why + "; following the run as a standby");
}

double WorldProtocol::nextTick() const {
  double next = last_tick_ + kPollPeriod;
  if (role_ == WorldRole::kStandby && (phase_ == WorldPhase::kJoining || phase_ == WorldPhase::kRunning)) {
    if (!following_) return std::min(next, started_ + config_.join_timeout);
    return std::min(next, std::max(primary_heard_, progress_at_) + config_.takeover_after);
  }
  switch (phase_) {
    case WorldPhase::kJoining:
      next = std::min({next, last_publish_ + kHeartbeatPeriod, started_ + config_.join_timeout});
      break;
    case WorldPhase::kRunning:
      next = std::min(next, last_publish_ + kHeartbeatPeriod);
      if (config_.mode == ClockMode::kLockstep) next = std::min(next, step_started_ + config_.command_timeout);
      else next = std::min(next, next_deadline_);
      for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
        if (alive(slot)) next = std::min(next, agents_[slot].last_heard + config_.agent_timeout);
      }
      break;
    case WorldPhase::kEnding:
      next = std::min({next, last_publish_ + kEndRepeatPeriod, end_started_ + kEndWaitLimit});
      break;
    case WorldPhase::kCreated:
    case WorldPhase::kDone: return std::numeric_limits<double>::infinity();
  }
  return next;
}

std::string WorldProtocol::runLine(const RunSummary& summary, double now) const {
  const double wall = now - run_started_;
  const auto percentile = [this](double q) {
    std::vector<double> sorted = step_seconds_;
    const std::size_t i = std::min(sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(i), sorted.end());
    return sorted[i];
  };
  std::ostringstream line;
  line << summaryLine(summary) << "; " << state_.step << " steps in " << wall << " s ("
       << (wall > 0 ? static_cast<double>(state_.step) / wall : 0.0) << " steps/s)";
  if (summary.rejected_commands) line << ", " << summary.rejected_commands << " commands rejected";
  if (config_.mode == ClockMode::kRealtime) {
    line << ", late " << summary.late_commands << ", missing " << summary.missing_commands;
    const double answers = static_cast<double>(state_.step) * static_cast<double>(agents_.size());
    if (answers > 0) line << " (" << 100.0 * static_cast<double>(summary.late_commands) / answers << "% late)";
    if (!step_seconds_.empty()) {
      line << ", period jitter median " << percentile(0.5) * 1e6 << " us, p99 " << percentile(0.99) * 1e6 << " us";
    }
  } else if (!step_seconds_.empty()) {
    line << ", step latency median " << percentile(0.5) * 1e6 << " us, p99 " << percentile(0.99) * 1e6 << " us, max "
         << percentile(1.0) * 1e6 << " us";
  }
  return line.str();
}

}  // namespace herding::core
