#include "common/protocol/world_standby.h"

#include <algorithm>

#include "common/io/scenario_loader.h"
#include "common/protocol/takeover_rule.h"

namespace herding::core {

StandbyRole StandbyRole::following(RunCopy& run, double now) {
  StandbyRole standby;
  Following f;
  f.progress_at = now;
  standby.state_ = std::move(f);
  run.hearing.primary_heard = now;
  return standby;
}

void StandbyRole::start(RunCopy& run, double now) {
  run.hearing.primary_heard = now;
  run.log("standby for scenario '" + run.scenario.name + "'" +
          (run.config.where.empty() ? "" : " " + run.config.where) + ": waiting for its primary world");
}

bool StandbyRole::keepEarly(const RunCopy& run, const CommandMessage& command, double now) {
  auto* early = std::get_if<EarlySamples>(&state_);
  if (!early || command.run_id == 0) return false;
  if (early->commands.size() < kEarlySamples * run.slots.size()) early->commands.emplace_back(command, now);
  return true;
}

bool StandbyRole::keepEarly(const WorldStateMessage& message, double now) {
  auto* early = std::get_if<EarlySamples>(&state_);
  if (!early) return false;
  if (message.run_id != 0 && early->states.size() < kEarlySamples) early->states.emplace_back(message, now);
  return true;
}

std::optional<StandbyRole::EarlySamples> StandbyRole::onScenario(RunCopy& run, const ScenarioAnnouncement& announcement,
                                                                 double now) {
  if (!awaiting()) return std::nullopt;
  if (announcement.yaml != run.yaml) {
    run.logOnce(
        "#other-scenario " + std::to_string(announcement.run_id),
        "a world publishes another scenario ('" + announcement.name + "') than this standby's: not following it");
    return std::nullopt;
  }
  EarlySamples early = std::move(std::get<EarlySamples>(state_));
  run.run_id = announcement.run_id;
  state_ = following(run, now).state_;
  run.hearing.agent_heard = now;
  run.log("following the primary world's run of scenario '" + run.scenario.name + "'");
  return early;
}

void StandbyRole::onCommand(RunCopy& run, std::size_t slot, const CommandMessage& command, bool progressed,
                            double now) {
  Following& f = follow();
  if (progressed) f.progress_at = std::max(f.progress_at, run.heardAt(now));
  // Owners and liveness come from the primary's states and the agents' answers (followStep).
  if (command.owner == run.slots[slot].owner) run.heardFrom(slot, now);
  if (run.config.mode != ClockMode::kLockstep || command.step < 0) return;
  // An answer to step 0 says the primary started the run; one to a newer step than ours, that it
  // published that step: follow it there.
  if (run.phase == WorldPhase::kJoining) {
    WorldStateMessage first;
    run.describe(RunPhase::kRunning, -1, first);
    startFollowing(run, first, now);
  }
  if (run.phase == WorldPhase::kRunning) followTo(run, run.newest_answer, now);
}

void StandbyRole::startFollowing(RunCopy& run, const WorldStateMessage& first, double now) {
  run.phase = WorldPhase::kRunning;
  run.run_started = run.step_started = now;
  for (RunCopy::Slot& s : run.slots) s.last_heard = now;
  run.last_sample = now;
  run.reconcileAgents(first);
  if (first.step > 0) {
    std::string why;
    if (!readWorldState(first, run.scenario, run.state, why)) return;
    run.log({event::kFollowing, "", first.step},
            "following from step " + std::to_string(first.step) + ": this standby's copy of the run begins there");
  }
  run.observeStart();
}

void StandbyRole::onWorldState(RunCopy& run, const WorldStateMessage& message, double now) {
  Following& f = follow();
  run.noteIntake(now);
  run.hearing.primary_heard = std::max(run.hearing.primary_heard, run.heardAt(now));
  if (message.step > f.primary_step) {
    f.primary_step = message.step;
    f.progress_at = std::max(f.progress_at, run.heardAt(now));
  }
  if (message.phase == RunPhase::kFinished) {
    // Its last state comes with it: this copy of the trajectory is whole too.
    if (run.phase == WorldPhase::kRunning && message.step > run.state.step) {
      f.primary_states[message.step] = message;
      followTo(run, message.step, now);
    }
    run.log({event::kStandbyLeaves, "", run.state.step},
            "the primary world ended the run (exit code " + std::to_string(message.outcome) + "); the standby leaves");
    run.actions.emplace_back(std::in_place_type<world_action::FollowedToTheEnd>,
                             world_action::FollowedToTheEnd{message.outcome});
    run.exitWith(message.outcome);
    return;
  }
  if (message.phase == RunPhase::kJoining) {
    if (run.phase == WorldPhase::kJoining) run.reconcileAgents(message);
    return;
  }
  if (run.phase == WorldPhase::kJoining) {
    startFollowing(run, message, now);
    if (message.step <= run.state.step) return;
  }
  if (message.step < run.state.step) return;  // overtaken
  if (message.step == run.state.step) {
    adoptSameStep(run, message);
    return;
  }
  f.primary_states[message.step] = message;
  while (f.primary_states.size() > RunCopy::kRecentAnswers) f.primary_states.erase(f.primary_states.begin());
  followTo(run, message.step, now);
}

// The same step said again (with a loss or a rejoin maybe), or one this copy inferred first.
void StandbyRole::adoptSameStep(RunCopy& run, const WorldStateMessage& message) {
  WorldState theirs;
  std::string why;
  if (readWorldState(message, run.scenario, theirs, why)) {
    bool same = true;
    for (std::size_t slot = 0; same && slot < theirs.slotCount(); ++slot) {
      same = theirs.agent(slot).position == run.state.agent(slot).position;
    }
    if (!same) {
      run.logOnce("#diverged", "this standby's copy differed from the primary's at step " +
                                   std::to_string(message.step) + ": it takes the primary's");
      run.state = theirs;
    }
  }
  run.reconcileAgents(message);
}

// Up to `step`, and further while every live agent answered the step this copy is at: in
// lockstep the primary goes on at once then.
void StandbyRole::followTo(RunCopy& run, std::int64_t step, double now, bool force) {
  const auto answered = [&run] {
    for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
      if (run.alive(slot) && !run.ownAnswer(slot, run.state.step)) return false;
    }
    return true;
  };
  while (run.phase == WorldPhase::kRunning && run.state.step < run.scenario.stepCount() &&
         (run.state.step < step || (run.config.mode == ClockMode::kLockstep && answered())) &&
         followStep(run, now, force)) {}
}

// The step after this one, with the primary's decisions: its flags (a loss or a rejoin it
// decided at this step), the answers to this step as the commands it applied, its positions.
void StandbyRole::adoptStep(RunCopy& run, const WorldStateMessage& next) {
  WorldState theirs;
  std::string why;
  if (!readWorldState(next, run.scenario, theirs, why)) {
    run.logOnce("#bad-primary-state", "refused a state of the primary: " + why);
    return;
  }
  run.reconcileAgents(next);
  run.keepForTakeover(next);
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    const RunCopy::Answer* own = run.ownAnswer(slot, run.state.step);
    run.commands.setSlot(slot, own ? own->velocity : theirs.agent(slot).velocity);
  }
  const bool next_step = next.step == run.state.step + 1;
  if (next_step)
    run.monitor.observeCommands(run.state, run.commands);
  else
    run.logOnce("#gap", "this standby missed the primary's states " + std::to_string(run.state.step + 1) + ".." +
                            std::to_string(next.step - 1) +
                            ": its copy lacks them (a primary started with "
                            "--wait-readers counting this standby waits for it)");
  run.state = theirs;
  run.monitor.observeState(run.state);
  if (run.on_state) run.on_state(run.state);
}

// One step further, if the run shows it went there: from the primary's state when it came,
// otherwise (lockstep) from the answers.
bool StandbyRole::followStep(RunCopy& run, double now, bool force) {
  Following& f = follow();
  auto& states = f.primary_states;
  const auto next = states.find(run.state.step + 1);
  if (next == states.end() && !states.empty() && states.begin()->first <= run.state.step + 1) {
    states.erase(states.begin(), states.upper_bound(run.state.step));
  }
  if (next != states.end() || (run.config.mode != ClockMode::kLockstep && !states.empty())) {
    const WorldStateMessage message = next != states.end() ? next->second : states.begin()->second;
    states.erase(states.begin(), states.upper_bound(message.step));
    adoptStep(run, message);
    f.waiting.reset();
    return true;
  }
  if (run.config.mode != ClockMode::kLockstep) return false;
  return followFromAnswers(run, now, force);
}

// The primary published the next step, so every live agent had answered this one, those with none
// it declared lost here, a new nonce's answer is a process that took a lost agent's slot, and the
// answers are the commands it applied. A missing answer is waited for kAnswerGrace (it may come
// after another agent's answer to the next step). If it answered a later step, it was alive and
// its command is only late (wait for it, or for the primary's state). If it answered nothing since
// and this copy has not heard it for about the silence limit either (the primary loses nobody
// sooner; time this standby's own intake stalled is credited, creditStalls), it is lost (the
// primary cannot have gone on without it otherwise), once the primary's states are not coming and
// the grace is over: a late answer is the likelier while they come. Without the silence rule a
// standby deaf for 0.9 s after the primary's kill -9 lost an agent whose answer the primary had,
// and published that copy at takeover (docs/reliability.md).
bool StandbyRole::followFromAnswers(RunCopy& run, double now, bool force) {
  Following& f = follow();
  bool complete = true, lost_only = true;
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    if (!run.alive(slot) || run.ownAnswer(slot, run.state.step)) continue;
    complete = false;
    const bool silent = force || now - run.slots[slot].last_heard >= run.config.agent_timeout - kAnswerGrace;
    lost_only &= run.newest_by_slot[slot] < run.state.step && silent;
  }
  if (!complete) {
    if (!lost_only) return skipToPrimaryState(run, now, force);
    if (!force) {
      if (!f.waiting || f.waiting->first != run.state.step) f.waiting = std::make_pair(run.state.step, now);
      if (now - f.waiting->second < kAnswerGrace || now - run.hearing.primary_heard < kAnswerGrace) return false;
    }
  }
  f.waiting.reset();
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    RunCopy::Slot& s = run.slots[slot];
    const RunCopy::Answer* answer = run.answerFor(slot, run.state.step);
    Vec2 v = Vec2::Zero();
    if (answer && (answer->owner == s.owner || !run.alive(slot))) {
      if (!run.alive(slot)) {
        s.owner = answer->owner;
        run.setAlive(slot, true);
        run.monitor.rejoinAgent(s.id, run.state.time);
        run.log({event::kAgentRejoined, s.id, run.state.step},
                s.id + " rejoined at step " + std::to_string(run.state.step) + " (followed)");
      }
      v = answer->velocity;
    } else if (run.alive(slot)) {
      run.setAlive(slot, false);
      run.monitor.loseAgent(s.id, run.state.time);
      run.log({event::kAgentLost, s.id, run.state.step},
              s.id + " lost at step " + std::to_string(run.state.step) + " (followed)");
    }
    run.commands.setSlot(slot, v);
  }
  run.step();
  // Kept for a takeover: the primary published it, but a recorder may not have got it (nor the
  // primary's last states before it died, adopted or not: all of the last 64 are kept).
  WorldStateMessage inferred;
  run.describe(RunPhase::kRunning, -1, inferred);
  run.keepForTakeover(std::move(inferred));
  return true;
}

// The last resort of a copy that cannot go on (an answer it needs never came, nor the primary's
// state for the next step, and a later state did): on from that later state, without the steps
// between (logged; the copy's trajectory lacks them).
bool StandbyRole::skipToPrimaryState(RunCopy& run, double now, bool force) {
  Following& f = follow();
  if (f.primary_states.empty()) return false;
  if (!force) {
    if (!f.waiting || f.waiting->first != run.state.step) f.waiting = std::make_pair(run.state.step, now);
    if (now - f.waiting->second < kAnswerGrace) return false;
  }
  const WorldStateMessage message = f.primary_states.begin()->second;
  f.primary_states.erase(f.primary_states.begin());
  adoptStep(run, message);
  f.waiting.reset();
  return true;
}

StandbyRole::Tick StandbyRole::onTick(RunCopy& run, double now, const WorldLinkStatus& link) {
  if (awaiting()) {
    if (now - run.started >= run.config.join_timeout) {
      run.log("no primary world of scenario '" + run.scenario.name + "' appeared within " +
              formatDouble(run.config.join_timeout) + " s");
      run.exitWith(kExitBadInput);
    }
    return Tick::kFollows;
  }
  Following& f = follow();
  RunCopy::Hearing& hearing = run.hearing;
  // Time this standby itself did not run is not the primary's silence.
  const double stalled = now - run.last_tick - kOwnStallAllowance;
  if (stalled > 0.0) {
    hearing.primary_heard = std::min(now, hearing.primary_heard + stalled);
    f.progress_at = std::min(now, f.progress_at + stalled);
    hearing.agent_heard = std::min(now, hearing.agent_heard + stalled);
  }
  if (!link.reading_states) hearing.primary_heard = f.progress_at = now;  // not listening yet
  if (run.phase == WorldPhase::kRunning) {
    // The agents' silence as the primary counts it, should this copy take over: time in which this
    // standby heard no agent at all (its own intake stalled) is nobody's silence.
    run.creditStalls(now);
    followTo(run, std::max(run.newest_answer, f.primary_step), now);
  }
  StandbyView view;
  view.now = now;
  view.joining = run.phase == WorldPhase::kJoining;
  view.primary_heard = hearing.primary_heard;
  view.progress_at = f.progress_at;
  view.agent_heard = hearing.agent_heard;
  view.intake_resumed = hearing.intake_resumed;
  view.command_writers = link.command_writers;
  switch (decideStandby(view, run.config.takeover_after, run.config.allowances)) {
    case StandbyDecision::kFollow:
    case StandbyDecision::kAwaitIntake:
    case StandbyDecision::kAwaitBurst: return Tick::kFollows;
    case StandbyDecision::kLeave: leave(run); return Tick::kFollows;
    case StandbyDecision::kTakeOver: break;
  }
  // Catch up on what the agents answered: the primary may have published steps this copy missed.
  if (run.phase == WorldPhase::kRunning && run.config.mode == ClockMode::kLockstep) {
    followTo(run, run.newest_answer, now, true);
    if (!copyCanGoOn(run.state.step, run.newest_answer)) {
      run.logOnce("#cannot-take-over", "the primary went silent, but the agents answer step " +
                                           std::to_string(run.newest_answer) + " and this standby's copy is at " +
                                           std::to_string(run.state.step) +
                                           ": it lacks the steps between, so it cannot take the run over (its state "
                                           "reader matched late: start the primary with --wait-readers counting this "
                                           "standby)");
      return Tick::kFollows;
    }
  }
  return Tick::kTakesOver;
}

// It leaves with its copy's outcome if that copy reached the end, otherwise with 0 (a standby that
// took nothing over failed nothing).
void StandbyRole::leave(RunCopy& run) {
  const bool at_end = run.state.step >= run.scenario.stepCount();
  const int outcome = !at_end ? kExitSuccess : run.monitor.summary().success ? kExitSuccess : kExitNotSuccess;
  run.log({event::kStandbyLeaves, "", run.state.step},
          std::string(at_end ? "the run reached its end" : "the primary fell silent") +
              " and every agent left; the standby leaves (exit code " + std::to_string(outcome) + ")");
  run.actions.emplace_back(std::in_place_type<world_action::FollowedToTheEnd>, world_action::FollowedToTheEnd{outcome});
  run.exitWith(outcome);
}

double StandbyRole::nextTick(const RunCopy& run) const {
  const double next = run.last_tick + kPollPeriod;
  if (awaiting()) return std::min(next, run.started + run.config.join_timeout);
  return std::min(next, std::max(run.hearing.primary_heard, follow().progress_at) + run.config.takeover_after);
}

}  // namespace herding::core
