#include "common/protocol/agent_protocol.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/io/scenario_loader.h"

namespace herding::core {

AgentProtocol::AgentProtocol(AgentProtocolConfig config)
    : config_(std::move(config)),
      join_renewal_(
          {config_.renew_after.value_or(config_.allowances.join_renewal_after), config_.allowances.max_join_renewals}),
      world_handshake_renewal_({config_.allowances.world_handshake_stuck_after, config_.allowances.max_join_renewals}) {
}

std::vector<AgentAction> AgentProtocol::takeActions() {
  std::vector<AgentAction> out;
  out.swap(actions_);
  return out;
}

void AgentProtocol::log(std::string text) { actions_.push_back(agent_action::Log{std::move(text), std::nullopt}); }

void AgentProtocol::log(RunEvent event, std::string text) {
  actions_.push_back(agent_action::Log{std::move(text), std::move(event)});
}

void AgentProtocol::exitWith(int code) {
  if (phase_ == AgentPhase::kDone) return;
  phase_ = AgentPhase::kDone;
  exit_code_ = code;
  actions_.emplace_back(std::in_place_type<agent_action::Exit>, agent_action::Exit{code});
}

void AgentProtocol::send(std::int64_t step, double now) {
  CommandMessage c;
  c.agent_id = config_.id;
  c.run_id = run_id_;
  c.owner = config_.owner;
  c.step = step;
  c.velocity = last_command_;
  actions_.push_back(agent_action::SendCommand{std::move(c)});
  last_sent_ = now;
}

void AgentProtocol::start(double now) {
  if (phase_ != AgentPhase::kCreated) return;
  phase_ = AgentPhase::kAwaitingScenario;
  awaiting_since_ = now;
  participant_since_ = now;
  last_tick_ = now;
}

void AgentProtocol::onScenario(const ScenarioAnnouncement& announcement, double now) {
  // One world at a time: another run's scenario is taken only while waiting for a world, and never
  // that of a world already lost.
  if (phase_ != AgentPhase::kAwaitingScenario || announcement.run_id == lost_run_id_) return;
  try {
    scenario_ = std::make_unique<Scenario>(
        parseScenario(announcement.yaml, "scenario '" + announcement.name + "' from the world"));
  } catch (const ScenarioError& e) {
    for (const std::string& m : e.messages()) log(m);
    exitWith(kAgentExitBadInput);
    return;
  }
  const std::optional<std::size_t> slot = agentSlot(config_.id, *scenario_);
  if (!slot) {
    std::string attackers;
    for (const AttackerSpec& a : scenario_->attackers) attackers += (attackers.empty() ? "" : ", ") + a.id;
    log("unknown agent id '" + config_.id + "': scenario '" + scenario_->name + "' has " +
        (scenario_->listsAttackers() ? "the attackers " + attackers : std::string("the attacker")) + " and d1..d" +
        std::to_string(scenario_->defenderCount()));
    exitWith(kAgentExitBadInput);
    return;
  }
  slot_ = *slot;
  attacker_.reset();
  defender_.reset();
  model_ = std::make_unique<HerdingModel>(buildHerdingModel(*scenario_));
  const std::size_t m = scenario_->attackers.size();
  if (slot_ < m)
    attacker_ = std::make_unique<AttackerBrain>(*model_, *scenario_, static_cast<int>(slot_));
  else
    defender_ = std::make_unique<DefenderBrain>(*model_, *scenario_, static_cast<int>(slot_ - m));
  run_id_ = announcement.run_id;
  phase_ = AgentPhase::kInRun;
  joined_ = false;
  slot_unclaimed_ = false;
  join_renewal_ = ParticipantRenewal(join_renewal_.config());
  world_running_ = false;
  world_gone_logged_ = false;
  held_since_.reset();
  last_world_heard_ = now;
  last_step_ = -1;
  last_command_ = Vec2::Zero();
  rejected_states_ = 0;
  log({event::kJoining, config_.id, -1}, "joining scenario '" + scenario_->name + "'");
  send(kJoinRequestStep, now);
}

void AgentProtocol::onWorldState(const WorldStateMessage& message, double now) {
  if (phase_ != AgentPhase::kInRun || message.run_id != run_id_) return;
  last_world_heard_ = now;
  if (message.phase != RunPhase::kJoining) world_running_ = true;
  if (slot_ < message.agents.size()) {
    const AgentStatus& me = message.agents[slot_];
    joined_ = me.owner == config_.owner;
    slot_unclaimed_ = me.owner == 0;
    if (!joined_ && me.owner != 0 && me.alive) {
      // Held by another live process: a duplicate of ours, or our predecessor not yet declared
      // lost. Keep asking for a while; the world frees a lost agent's slot after its timeout.
      if (!held_since_) held_since_ = now;
      if (now - *held_since_ >= config_.claim_grace) {
        log({event::kIdRefused, config_.id, -1},
            "agent id '" + config_.id + "' is already held by another process; refused");
        exitWith(kAgentExitBadInput);
        return;
      }
    } else {
      held_since_.reset();
    }
    // Not ours (yet): keep asking, answer nothing.
    if (!joined_ && message.phase != RunPhase::kFinished) return;
  }
  if (message.phase == RunPhase::kFinished) {
    // Still waiting for our id (held by another process for less than claim_grace): the run is over
    // all the same, and nobody was refused for certain.
    log({event::kRunEnded, config_.id, message.step}, "the run ended (world exit code " +
                                                          std::to_string(message.outcome) + ")" +
                                                          (!joined_ && held_since_ ? ", before our id was free" : ""));
    exitWith(kAgentExitDone);
    return;
  }
  if (message.phase == RunPhase::kRunning) answer(message, now);
}

void AgentProtocol::answer(const WorldStateMessage& message, double now) {
  if (message.step == last_step_) {
    send(last_step_, now);  // a repeated state: the same answer (the brains have memory)
    return;
  }
  if (message.step < last_step_) return;  // an old state, overtaken
  std::string why;
  if (!readWorldState(message, *scenario_, state_, why)) {
    if (rejected_states_++ < 5) log("rejected a malformed world state: " + why);
    return;
  }
  if (attacker_) {
    last_command_ = attacker_->command(state_);
  } else {
    const DefenderCommand c = defender_->command(state_);
    last_command_ = c.velocity;
    DiagnosticsMessage d;
    d.agent_id = config_.id;
    d.run_id = run_id_;
    d.step = state_.step;
    d.psi = c.psi;
    d.psi_prime = c.psi_prime;
    d.psi_prime_rate = c.psi_prime_rate;
    d.goal = c.goal;
    d.mode = toString(c.mode);
    actions_.push_back(agent_action::SendDiagnostics{std::move(d)});
  }
  last_step_ = state_.step;
  ++computed_steps_;
  send(last_step_, now);
}

void AgentProtocol::worldLost(double now) {
  if (!config_.wait_for_world) {
    exitWith(kAgentExitNoWorld);
    return;
  }
  lost_run_id_ = run_id_;
  phase_ = AgentPhase::kAwaitingScenario;
  awaiting_since_ = now;
  participant_since_ = now;
  joined_ = false;
  world_handshake_renewal_ = ParticipantRenewal(world_handshake_renewal_.config());
  actions_.push_back(agent_action::Reconnect{});
  log("waiting for a new world (--wait-for-world)");
}

void AgentProtocol::onTick(double now, const AgentLinkStatus& link) {
  // Time this process itself was not running is not the world's silence.
  const double stalled = now - last_tick_ - kOwnStallAllowance;
  last_tick_ = now;
  if (phase_ == AgentPhase::kAwaitingScenario) {
    if (stalled > 0.0) awaiting_since_ = std::min(now, awaiting_since_ + stalled);
    if (now - awaiting_since_ >= config_.join_timeout) {
      log("no world appeared" + (config_.where.empty() ? "" : " " + config_.where) + " within " +
          formatDouble(config_.join_timeout) + " s");
      exitWith(kAgentExitNoWorld);
      return;
    }
    // Secured, a world discovered and not authenticated: Fast DDS 2.9.1's race (PR 3362) can leave
    // both sides of the pair stuck for good, and only a fresh participant gets a fresh handshake.
    // Its own count (max_join_renewals per wait for a world): a slow handshake at scale must not
    // become a renewal storm, and a renewal here must not use up those for an unheard join.
    const bool stuck =
        config_.renew_after && link.world_unauthenticated_for >= config_.allowances.world_handshake_stuck_after;
    if (const std::optional<std::string> why = world_handshake_renewal_.check(
            stuck ? std::vector<std::string>{"the world"} : std::vector<std::string>{})) {
      log({event::kParticipantRenewed, config_.id, -1}, *why);
      participant_since_ = now;
      actions_.push_back(agent_action::Reconnect{});
      return;
    }
    if (config_.renew_after && now - participant_since_ >= *config_.renew_after) {
      log({event::kParticipantRenewed, config_.id, -1},
          "no world after " + formatDouble(*config_.renew_after) + " s; renewing our participant");
      participant_since_ = now;
      actions_.push_back(agent_action::Reconnect{});
    }
    return;
  }
  if (phase_ != AgentPhase::kInRun) return;
  if (stalled > 0.0) last_world_heard_ = std::min(now, last_world_heard_ + stalled);
  const double silent = now - last_world_heard_;
  if (!world_running_) {
    // Until the run starts, the world is not silent but busy matching: each endpoint of a secured
    // participant needs its own key exchange, and 100 agents joining on 2 cores kept the world from
    // publishing for over 1.5 s. It gets the join timeout; once it runs, the silence rule holds.
    if (silent >= config_.join_timeout) {
      log("the world's scenario came, but it did not start the run within " + formatDouble(config_.join_timeout) +
          " s");
      worldLost(now);
      return;
    }
    // Secured, a world we hear that has not heard our join: Fast DDS 2.9 can leave a handshake
    // done on our side and stuck on the world's (docs/security.md; the world then timed out a run
    // in CI), and only a fresh participant gets a fresh one. Twice at most: a join that is slow
    // rather than stuck (100 unsecured agents on 2 cores) must not become a renewal storm.
    const bool unheard = config_.renew_after && slot_unclaimed_ && now - participant_since_ >= *config_.renew_after;
    if (join_renewal_.check(unheard ? std::vector<std::string>{"the world"} : std::vector<std::string>{})) {
      log({event::kParticipantRenewed, config_.id, -1}, "the world has not heard our join after " +
                                                            formatDouble(*config_.renew_after) +
                                                            " s; renewing our participant");
      participant_since_ = now;
      actions_.push_back(agent_action::Reconnect{});
    }
  } else if (silent >= kSilenceLimit + config_.world_timeout) {
    log({event::kWorldGone, config_.id, last_step_}, "the world vanished at step " + std::to_string(last_step_) +
                                                         " and did not come back within " +
                                                         formatDouble(config_.world_timeout) + " s");
    worldLost(now);
    return;
  } else if (silent >= kSilenceLimit) {
    if (!world_gone_logged_) {
      world_gone_logged_ = true;
      log({event::kWorldGone, config_.id, last_step_},
          "the world is gone (silent for " + formatDouble(std::round(silent * 1000.0) / 1000.0) + " s); waiting " +
              formatDouble(config_.world_timeout) + " s for it");
    }
  } else {
    world_gone_logged_ = false;
  }
  // Our heartbeat, whatever the world's silence (a world whose writes stall still hears us): the
  // join request until the world gave us our id, then the last command again (the world ignores
  // answers to old steps and knows we are alive).
  if (now - last_sent_ >= kHeartbeatPeriod) send(joined_ ? last_step_ : kJoinRequestStep, now);
}

void AgentProtocol::onStop(double) { exitWith(kAgentExitInterrupted); }

double AgentProtocol::nextTick() const {
  double next = last_tick_ + kPollPeriod;
  switch (phase_) {
    case AgentPhase::kAwaitingScenario:
      next = std::min(next, awaiting_since_ + config_.join_timeout);
      if (config_.renew_after) next = std::min(next, participant_since_ + *config_.renew_after);
      break;
    case AgentPhase::kInRun:
      next = std::min(
          {next, last_sent_ + kHeartbeatPeriod,
           last_world_heard_ + (world_running_ ? kSilenceLimit + config_.world_timeout : config_.join_timeout)});
      if (config_.renew_after && !world_running_ && slot_unclaimed_)
        next = std::min(next, participant_since_ + *config_.renew_after);
      break;
    case AgentPhase::kCreated:
    case AgentPhase::kDone: return std::numeric_limits<double>::infinity();
  }
  return next;
}

}  // namespace herding::core
