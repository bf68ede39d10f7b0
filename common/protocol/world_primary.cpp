#include "common/protocol/world_primary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/io/run_output.h"
#include "common/io/scenario_loader.h"

namespace herding::core {

namespace {
ScenarioAnnouncement announce(const RunCopy& run) {
  ScenarioAnnouncement announcement;
  announcement.run_id = run.run_id;
  announcement.name = run.scenario.name;
  announcement.yaml = run.yaml;
  announcement.defender_count = static_cast<std::uint32_t>(run.scenario.defenderCount());
  return announcement;
}
}  // namespace

void PrimaryRole::publish(RunCopy& run, RunPhase phase, double now, std::int32_t outcome) {
  WorldStateMessage message;
  run.describe(phase, outcome, message);
  run.actions.push_back(
      world_action::PublishState{std::move(message), catching_up_ ? Delivery::kEvery : Delivery::kNewestOnly});
  last_publish_ = now;
}

void PrimaryRole::start(RunCopy& run, double now) {
  run.actions.push_back(world_action::PublishScenario{announce(run)});
  run.log({event::kScenarioPublished, "", -1}, "scenario '" + run.scenario.name + "' published" +
                                                   (run.config.where.empty() ? "" : " " + run.config.where) +
                                                   ", waiting for " + std::to_string(run.slots.size()) + " agents");
  publish(run, RunPhase::kJoining, now);
}

PrimaryRole::StepDown PrimaryRole::onCommand(RunCopy& run, std::size_t slot, const CommandMessage& command,
                                             double now) {
  // Two agents answering a step past the next one: another world of this run is ahead (one that
  // took over while this one could not hear it); follow it.
  if (run.newest_answer > run.state.step + 1 && run.phase == WorldPhase::kRunning &&
      run.config.mode == ClockMode::kLockstep) {
    return "the agents answer step " + std::to_string(run.newest_answer) + " of another world (this one at " +
           std::to_string(run.state.step) + ")";
  }
  RunCopy::Slot& agent = run.slots[slot];
  bool publish_now = false;
  if (agent.owner == 0) {
    agent.owner = command.owner;
    run.log({event::kAgentJoined, agent.id, -1}, agent.id + " joined");
    publish_now = true;  // owners are part of the state: the agent learns it holds its id
  } else if (agent.owner != command.owner) {
    if (run.alive(slot) || command.step != kJoinRequestStep) {
      run.logOnce("#claim " + agent.id + " " + std::to_string(command.owner),
                  "refused a second process claiming agent id '" + agent.id + "' (the first one holds it)");
      return std::nullopt;
    }
    // A lost agent restarted with the same id: the new process takes its slot.
    agent.owner = command.owner;
    agent.answered.reset();
    run.setAlive(slot, true);
    run.monitor.rejoinAgent(agent.id, run.state.time);
    run.log({event::kAgentRejoined, agent.id, run.state.step},
            agent.id + " rejoined at step " + std::to_string(run.state.step));
    publish_now = true;
  } else if (!run.alive(slot)) {
    // Declared lost but still there (it was only silent): it takes its place again.
    agent.answered.reset();
    run.setAlive(slot, true);
    run.monitor.rejoinAgent(agent.id, run.state.time);
    run.log({event::kAgentHeardAgain, agent.id, run.state.step},
            agent.id + " is back (heard again) at step " + std::to_string(run.state.step));
    publish_now = true;
  }
  run.heardFrom(slot, now);

  if (run.phase == WorldPhase::kJoining) {
    if (publish_now) publish(run, RunPhase::kJoining, now);
    if (!all_joined_ && run.joinedCount() == run.slots.size()) joined(run, now);
    return std::nullopt;
  }
  if (publish_now) publish(run, RunPhase::kRunning, now);     // a rejoined agent needs the state at once
  if (command.step == kJoinRequestStep) return std::nullopt;  // a join request or an early heartbeat
  // An answer to a step ahead: another world published it (the one this one took over from, or
  // one that took over from this one while they could not reach each other). It counts once this
  // world gets there (advance). Further ahead than the answers kept, or past the run's end, it
  // answers nothing any world can have published: malformed.
  const std::int64_t step = run.state.step;
  const bool plausible_ahead =
      command.step <=
      std::min<std::int64_t>(step + static_cast<std::int64_t>(RunCopy::kRecentAnswers), run.scenario.stepCount());
  if (command.step > step && plausible_ahead) return std::nullopt;
  if (command.step > step || command.step < kJoinRequestStep) {
    run.monitor.countRejected(1);
    return std::nullopt;
  }
  if (agent.answered && command.step < *agent.answered) return std::nullopt;  // stale
  agent.answered = command.step;
  // A non-finite velocity is kept: the step rejects and counts it, and the agent holds still.
  agent.command = command.velocity;
  if (run.config.mode == ClockMode::kLockstep) {
    while (run.phase == WorldPhase::kRunning && run.allAnswered()) advance(run, now);
  }
  return std::nullopt;
}

void PrimaryRole::joined(RunCopy& run, double now) {
  all_joined_ = true;
  for (RunCopy::Slot& s : run.slots) s.last_heard = now;
  run.log({event::kAllJoined, "", run.state.step}, "all " + std::to_string(run.slots.size()) + " agents joined in " +
                                                       formatDouble(std::round((now - run.started) * 1000.0) / 1000.0) +
                                                       " s");
  if (run.config.wait_readers <= 0) startRun(run, now);
}

PrimaryRole::StepDown PrimaryRole::onWorldState(RunCopy& run, const WorldStateMessage& message, bool outranks_us,
                                                double now) {
  // Another world writes this run: the one further ahead goes on (the writers' ids break a tie).
  // The state this world took over at, from the world it took over from, is no tie: it left
  // before the takeover (late, as when a killed primary held this world's port).
  const std::int64_t step = run.state.step;
  const bool stale =
      took_over_ && message.step == took_over_->first && now - took_over_->second < run.config.allowances.late_state;
  const bool other_ahead = message.step > step || (message.step == step && outranks_us && !stale);
  if (!other_ahead) {
    run.logOnce("#second-writer", "another world writes this run too (at step " + std::to_string(message.step) +
                                      ", this one at " + std::to_string(step) + "): it is to step down");
    return std::nullopt;
  }
  return "another world writes this run, at step " + std::to_string(message.step) + " (this one at " +
         std::to_string(step) + ")";
}

void PrimaryRole::onTick(RunCopy& run, double now, const WorldLinkStatus& link) {
  switch (run.phase) {
    case WorldPhase::kJoining: tickJoining(run, now, link); break;
    case WorldPhase::kRunning: tickRunning(run, now); break;
    case WorldPhase::kEnding: tickEnding(run, now, link); break;
    case WorldPhase::kCreated:
    case WorldPhase::kDone: break;
  }
}

void PrimaryRole::onStop(RunCopy& run, double now) {
  switch (run.phase) {
    case WorldPhase::kCreated: run.exitWith(kExitInterrupted); break;
    case WorldPhase::kJoining:
      outcome_ = kExitInterrupted;
      publish(run, RunPhase::kFinished, now, outcome_);
      run.phase = WorldPhase::kEnding;
      end_started_ = now;
      break;
    case WorldPhase::kRunning: finish(run, kExitInterrupted, now); break;
    case WorldPhase::kEnding:
    case WorldPhase::kDone: break;
  }
}

void PrimaryRole::tickJoining(RunCopy& run, double now, const WorldLinkStatus& link) {
  if (all_joined_ && link.state_readers >= run.config.wait_readers) {
    startRun(run, now);
    return;
  }
  if (now - run.started >= run.config.join_timeout) {
    std::vector<std::string> missing;
    for (const RunCopy::Slot& s : run.slots) {
      if (s.owner == 0) missing.push_back(s.id);
    }
    const std::string names = commaSeparated(missing);
    world_action::JoinTimedOut timed_out;
    timed_out.text = "join timeout after " + formatDouble(run.config.join_timeout) + " s: " +
                     (missing.empty() ? "fewer than " + std::to_string(run.config.wait_readers) +
                                            " readers of the world state (--wait-readers)"
                                      : "no agent joined as " + names);
    timed_out.missing = std::move(missing);
    run.actions.push_back(std::move(timed_out));
    outcome_ = kExitBadInput;
    publish(run, RunPhase::kFinished, now, outcome_);
    run.phase = WorldPhase::kEnding;
    end_started_ = now;
    return;
  }
  if (now - last_publish_ >= kHeartbeatPeriod) publish(run, RunPhase::kJoining, now);
}

void PrimaryRole::startRun(RunCopy& run, double now) {
  run.phase = WorldPhase::kRunning;
  run.run_started = now;
  run.step_started = now;
  next_deadline_ = now + run.period;
  for (RunCopy::Slot& s : run.slots) s.last_heard = now;  // silence counts from the start of the run
  run.last_sample = now;
  run.observeStart();
  publish(run, RunPhase::kRunning, now);
  if (run.state.step >= run.scenario.stepCount()) finish(run, kExitSuccess, now);
}

void PrimaryRole::tickRunning(RunCopy& run, double now) {
  run.creditStalls(now);
  declareSilentAgentsLost(run, now);
  if (run.config.mode == ClockMode::kLockstep) {
    while (run.phase == WorldPhase::kRunning && run.allAnswered()) advance(run, now);
    if (run.phase != WorldPhase::kRunning) return;
    if (now - run.step_started >= run.config.command_timeout) {
      commandsTimedOut(run, now);
      return;
    }
  } else if (now >= next_deadline_) {
    realtimeStep(run, now);
    if (run.phase != WorldPhase::kRunning) return;
    next_deadline_ += run.period;
    // Fell behind by more than a period (a busy machine): go on from now rather than publishing a
    // burst of steps to catch up; the rate stays at most the nominal one.
    if (now > next_deadline_) next_deadline_ = now + run.period;
    return;
  }
  // A lost sample is not waited for: the same state again (agents answer it with the same command).
  if (now - last_publish_ >= kHeartbeatPeriod) publish(run, RunPhase::kRunning, now);
}

void PrimaryRole::commandsTimedOut(RunCopy& run, double now) {
  std::string silent;
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    if (run.alive(slot) && run.slots[slot].answered != run.state.step) {
      silent += (silent.empty() ? "" : ", ") + run.slots[slot].id;
    }
  }
  run.actions.push_back(world_action::CommandsTimedOut{"no command for step " + std::to_string(run.state.step) +
                                                       " within " + formatDouble(run.config.command_timeout) +
                                                       " s from " + silent + "; stopping"});
  finish(run, kExitAgentsSilent, now);
}

void PrimaryRole::declareSilentAgentsLost(RunCopy& run, double now) {
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    RunCopy::Slot& s = run.slots[slot];
    if (!run.alive(slot) || now - s.last_heard < run.config.agent_timeout) continue;
    run.setAlive(slot, false);
    s.answered.reset();
    run.monitor.loseAgent(s.id, run.state.time);
    run.log({event::kAgentLost, s.id, run.state.step},
            s.id + " lost (silent for " + milliseconds(now - s.last_heard) + " ms) at step " +
                std::to_string(run.state.step) + ", t = " + formatDouble(run.state.time) + " s; going on without it");
  }
}

void PrimaryRole::advance(RunCopy& run, double now) {
  if (run.config.mode == ClockMode::kLockstep) run.step_seconds.push_back(now - run.step_started);
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    const RunCopy::Slot& s = run.slots[slot];
    run.commands.setSlot(slot, run.alive(slot) && s.answered ? s.command : Vec2::Zero());
  }
  run.step();
  if (run.state.step >= run.scenario.stepCount()) {
    finish(run, kExitSuccess, now);
    return;
  }
  // Answers that came ahead of this state (after a takeover: the previous world published it).
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    if (const RunCopy::Answer* early = run.ownAnswer(slot, run.state.step)) {
      run.slots[slot].answered = run.state.step;
      run.slots[slot].command = early->velocity;
    }
  }
  if (run.config.mode == ClockMode::kRealtime) {
    // How far this period between two published states is from the nominal one.
    run.step_seconds.push_back(std::abs(now - run.step_started - run.period));
  }
  publish(run, RunPhase::kRunning, now);
  run.step_started = now;
}

void PrimaryRole::realtimeStep(RunCopy& run, double now) {
  std::int64_t late = 0, missing = 0;
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    if (!run.alive(slot) || run.slots[slot].answered == run.state.step) continue;
    if (run.slots[slot].answered)
      ++late;
    else
      ++missing;
  }
  run.monitor.countLate(late);
  run.monitor.countMissing(missing);
  advance(run, now);
}

void PrimaryRole::finish(RunCopy& run, int code, double now) {
  const RunSummary summary = run.monitor.summary();
  outcome_ = code != kExitSuccess ? code : (summary.success ? kExitSuccess : kExitNotSuccess);
  publish(run, RunPhase::kFinished, now, outcome_);  // first, so agents leave while the files are written
  run.actions.push_back(world_action::RunEnded{summary, runLine(run, summary, now)});
  run.phase = WorldPhase::kEnding;
  end_started_ = now;
}

void PrimaryRole::tickEnding(RunCopy& run, double now, const WorldLinkStatus& link) {
  // Reliable readers acknowledge the end; a best-effort one may miss it, so it is said again while
  // agents' command writers are still matched (an agent leaves when it sees the end).
  if ((link.end_acknowledged && link.command_writers == 0) || now - end_started_ >= kEndWaitLimit) {
    run.exitWith(outcome_);
    return;
  }
  if (link.command_writers > 0 && now - last_publish_ >= kEndRepeatPeriod) {
    publish(run, RunPhase::kFinished, now, outcome_);
  }
}

void PrimaryRole::takeOver(RunCopy& run, double now) {
  const RunCopy::Hearing& hearing = run.hearing;
  took_over_ = std::make_pair(run.state.step, now);
  const double silent = now - hearing.primary_heard;
  run.monitor.takeOver({run.state.time, run.state.step, silent});
  run.log({event::kPrimarySilent, "", run.state.step}, "the primary world went silent " + milliseconds(silent) +
                                                           " ms ago at step " + std::to_string(run.state.step) +
                                                           "; this standby takes the run over");
  run.actions.push_back(world_action::PublishScenario{announce(run)});
  for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
    RunCopy::Slot& s = run.slots[slot];
    s.answered.reset();
    if (const RunCopy::Answer* answer = run.ownAnswer(slot, run.state.step)) {
      s.answered = run.state.step;
      s.command = answer->velocity;
    }
  }
  if (run.phase == WorldPhase::kJoining) {
    publish(run, RunPhase::kJoining, now);
    return;
  }
  run.step_started = now;
  next_deadline_ = now + run.period;
  // This copy's last 64 states, then the one it is at, even when every answer to it is in: the
  // old world may have died before a recorder got them; then
  // on. Agents ignore the older ones; an exporter keeps the first of each step (the same state).
  // Also at the run's last step: the recorder may lack the steps before it.
  for (WorldStateMessage& m : run.recent_states) {
    if (m.step < run.state.step) run.actions.push_back(world_action::PublishState{std::move(m), Delivery::kEvery});
  }
  run.recent_states.clear();
  if (run.state.step >= run.scenario.stepCount()) {
    finish(run, kExitSuccess, now);  // the last state was reached; its end did not reach this standby
    return;
  }
  catching_up_ = true;
  publish(run, RunPhase::kRunning, now);
  if (run.config.mode == ClockMode::kLockstep) {
    while (run.phase == WorldPhase::kRunning && run.allAnswered()) advance(run, now);
  }
  catching_up_ = false;
}

double PrimaryRole::nextTick(const RunCopy& run) const {
  double next = run.last_tick + kPollPeriod;
  switch (run.phase) {
    case WorldPhase::kJoining:
      next = std::min({next, last_publish_ + kHeartbeatPeriod, run.started + run.config.join_timeout});
      break;
    case WorldPhase::kRunning:
      next = std::min(next, last_publish_ + kHeartbeatPeriod);
      if (run.config.mode == ClockMode::kLockstep)
        next = std::min(next, run.step_started + run.config.command_timeout);
      else
        next = std::min(next, next_deadline_);
      for (std::size_t slot = 0; slot < run.slots.size(); ++slot) {
        if (run.alive(slot)) next = std::min(next, run.slots[slot].last_heard + run.config.agent_timeout);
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

std::string PrimaryRole::runLine(const RunCopy& run, const RunSummary& summary, double now) const {
  const double wall = now - run.run_started;
  const std::vector<double>& seconds = run.step_seconds;
  const auto percentile = [&seconds](double q) {
    std::vector<double> sorted = seconds;
    const std::size_t i = std::min(sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(i), sorted.end());
    return sorted[i];
  };
  const std::int64_t steps = run.state.step;
  std::ostringstream line;
  line << summaryLine(summary) << "; " << steps << " steps in " << wall << " s ("
       << (wall > 0 ? static_cast<double>(steps) / wall : 0.0) << " steps/s)";
  if (summary.rejected_commands) line << ", " << summary.rejected_commands << " commands rejected";
  if (run.config.mode == ClockMode::kRealtime) {
    line << ", late " << summary.late_commands << ", missing " << summary.missing_commands;
    const double answers = static_cast<double>(steps) * static_cast<double>(run.slots.size());
    if (answers > 0) line << " (" << 100.0 * static_cast<double>(summary.late_commands) / answers << "% late)";
    if (!seconds.empty()) {
      line << ", period jitter median " << percentile(0.5) * 1e6 << " us, p99 " << percentile(0.99) * 1e6 << " us";
    }
  } else if (!seconds.empty()) {
    line << ", step latency median " << percentile(0.5) * 1e6 << " us, p99 " << percentile(0.99) * 1e6 << " us, max "
         << percentile(1.0) * 1e6 << " us";
  }
  return line.str();
}

}  // namespace herding::core
