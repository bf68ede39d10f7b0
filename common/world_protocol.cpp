#include "common/world_protocol.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/run_output.h"
#include "common/scenario_loader.h"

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
  const std::size_t slots = 1 + static_cast<std::size_t>(scenario_.defenderCount());
  agents_.resize(slots);
  owners_.assign(slots, 0);
  for (std::size_t slot = 0; slot < slots; ++slot) agents_[slot].id = slotId(slot);
  commands_.defenders.assign(slots - 1, Vec2::Zero());
  const double rate = config_.rate_hz > 0.0 ? config_.rate_hz : 1.0 / scenario_.dt;
  period_ = 1.0 / rate;
  step_seconds_.reserve(static_cast<std::size_t>(std::min<std::int64_t>(scenario_.stepCount(), 1 << 20)));
}

std::vector<WorldAction> WorldProtocol::takeActions() {
  std::vector<WorldAction> out;
  out.swap(actions_);
  return out;
}

bool WorldProtocol::alive(std::size_t slot) const {
  return slot == 0 ? state_.attacker.alive : state_.defenders[slot - 1].alive;
}

void WorldProtocol::setAlive(std::size_t slot, bool value) {
  (slot == 0 ? state_.attacker : state_.defenders[slot - 1]).alive = value;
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
  describeWorldState(state_, run_id_, phase, outcome, owners_, message_);
  actions_.push_back(world_action::PublishState{message_});
  last_publish_ = now;
}

void WorldProtocol::start(double now) {
  if (phase_ != WorldPhase::kCreated) return;
  phase_ = WorldPhase::kJoining;
  started_ = now;
  last_tick_ = now;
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
  if (command.run_id != run_id_) return;  // an agent still answering an earlier world
  const std::optional<std::size_t> found = agentSlot(command.agent_id, scenario_.defenderCount());
  if (!found) {
    monitor_.countRejected(1);
    logOnce("#unknown " + command.agent_id, "refused commands from unknown agent id '" + command.agent_id + "'");
    return;
  }
  const std::size_t slot = *found;
  Agent& agent = agents_[slot];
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
  if (command.step > state_.step || command.step < kJoinRequestStep) {
    monitor_.countRejected(1);  // an answer to a state never published: malformed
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
    std::string names;
    for (const std::string& id : missing) names += (names.empty() ? "" : ", ") + id;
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
  // Hearing nobody at all: more likely its own intake is stuck (kIntakeStallLimit per episode,
  // which the next sample ends).
  if (now - last_sample_ > 2.0 * kHeartbeatPeriod) {
    const double intake = std::min(now - std::max(last_tick_, last_sample_ + 2.0 * kHeartbeatPeriod),
                                   kIntakeStallLimit - intake_stall_credit_);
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
    if (slot == 0) commands_.attacker = v;
    else commands_.defenders[slot - 1] = v;
  }
  stepWorld(state_, commands_, scenario_, monitor_);
  if (on_state_) on_state_(state_);
  if (state_.step >= scenario_.stepCount()) {
    finish(kExitSuccess, now);
    return;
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

double WorldProtocol::nextTick() const {
  double next = last_tick_ + kPollPeriod;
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
