#include "common/protocol/world_protocol.h"

#include <limits>

namespace herding::core {

WorldProtocol::WorldProtocol(const Scenario& scenario, const WorldProtocolConfig& config, std::uint64_t run_id,
                             std::function<void(const WorldState&)> on_state)
    : run_(scenario, config, run_id, std::move(on_state)) {
  if (config.standby) role_.emplace<StandbyRole>();
}

std::vector<WorldAction> WorldProtocol::takeActions() {
  std::vector<WorldAction> out;
  out.swap(run_.actions);
  return out;
}

StandbyRole* WorldProtocol::followingStandby() {
  if (run_.phase != WorldPhase::kJoining && run_.phase != WorldPhase::kRunning) return nullptr;
  return std::get_if<StandbyRole>(&role_);
}

void WorldProtocol::start(double now) {
  if (run_.phase != WorldPhase::kCreated) return;
  run_.phase = WorldPhase::kJoining;
  run_.started = now;
  run_.last_tick = now;
  std::visit([&](auto& role) { role.start(run_, now); }, role_);
}

void WorldProtocol::onCommand(const CommandMessage& command, CommandOrigin origin, double now) {
  if (run_.phase != WorldPhase::kJoining && run_.phase != WorldPhase::kRunning) return;
  // A writer not yet known is skipped, not counted: agents repeat themselves every heartbeat.
  if (origin == CommandOrigin::kUnknownWriter) return;
  // Agent X's commands count only from a writer in partition X (what access control enforces).
  if (origin == CommandOrigin::kOtherPartition) {
    run_.monitor.countRejected(1);
    run_.logOnce("#other-partition",
                 "refused commands written outside the partition of the agent they name (counted as rejected)");
    return;
  }
  StandbyRole* standby = std::get_if<StandbyRole>(&role_);
  if (standby && standby->keepEarly(run_, command, now)) return;
  if (command.run_id != run_.run_id || run_.run_id == 0) return;  // an agent still answering an earlier world
  const std::optional<std::size_t> slot = agentSlot(command.agent_id, run_.scenario);
  if (!slot) {
    run_.monitor.countRejected(1);
    run_.logOnce("#unknown " + command.agent_id, "refused commands from unknown agent id '" + command.agent_id + "'");
    return;
  }
  run_.noteIntake(now);
  const bool progressed = run_.recordAnswer(*slot, command);
  run_.hearing.agent_heard = now;
  if (standby) {
    standby->onCommand(run_, *slot, command, progressed, now);
    return;
  }
  if (const PrimaryRole::StepDown why = std::get<PrimaryRole>(role_).onCommand(run_, *slot, command, now)) {
    stepDown(*why, now).followTo(run_, run_.newest_answer, now);
  }
}

void WorldProtocol::onScenario(const ScenarioAnnouncement& announcement, double now) {
  StandbyRole* standby = std::get_if<StandbyRole>(&role_);
  if (!standby || run_.phase != WorldPhase::kJoining) return;
  std::optional<StandbyRole::EarlySamples> early = standby->onScenario(run_, announcement, now);
  if (!early) return;
  // What came before, in its order; answers first: a state may need them to be followed past.
  for (const auto& [command, at] : early->commands) {
    if (command.run_id == run_.run_id) onCommand(command, CommandOrigin::kOwnPartition, at);
  }
  for (const auto& [state, at] : early->states) onWorldState(state, false, at);
}

void WorldProtocol::onWorldState(const WorldStateMessage& message, bool outranks_us, double now) {
  StandbyRole* standby = std::get_if<StandbyRole>(&role_);
  if (standby && standby->keepEarly(message, now)) return;
  if (run_.run_id == 0 || message.run_id != run_.run_id) return;
  if (run_.phase != WorldPhase::kJoining && run_.phase != WorldPhase::kRunning) return;
  if (!standby) {
    const PrimaryRole::StepDown why = std::get<PrimaryRole>(role_).onWorldState(run_, message, outranks_us, now);
    if (!why) return;
    standby = &stepDown(*why, now);
  }
  standby->onWorldState(run_, message, now);
}

void WorldProtocol::onTick(double now, const WorldLinkStatus& link) {
  if (StandbyRole* standby = followingStandby()) {
    if (standby->onTick(run_, now, link) == StandbyRole::Tick::kTakesOver) takeOver(now);
  } else if (auto* primary = std::get_if<PrimaryRole>(&role_)) {
    primary->onTick(run_, now, link);
  }
  run_.last_tick = now;
}

void WorldProtocol::onStop(double now) {
  if (auto* primary = std::get_if<PrimaryRole>(&role_)) {
    primary->onStop(run_, now);
  } else if (run_.phase != WorldPhase::kDone) {
    run_.exitWith(kExitInterrupted);  // a standby writes nothing: nothing to end
  }
}

void WorldProtocol::takeOver(double now) { role_.emplace<PrimaryRole>().takeOver(run_, now); }

StandbyRole& WorldProtocol::stepDown(const std::string& why, double now) {
  StandbyRole& standby = role_.emplace<StandbyRole>(StandbyRole::following(run_, now));
  run_.log({event::kSteppingDown, "", run_.state.step}, "stepping down: " + why + "; following the run as a standby");
  return standby;
}

double WorldProtocol::nextTick() const {
  if (const auto* primary = std::get_if<PrimaryRole>(&role_)) return primary->nextTick(run_);
  if (run_.phase != WorldPhase::kJoining && run_.phase != WorldPhase::kRunning) {
    return std::numeric_limits<double>::infinity();
  }
  return std::get<StandbyRole>(role_).nextTick(run_);
}

}  // namespace herding::core
