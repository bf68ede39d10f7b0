#include "common/protocol/world_run_copy.h"

#include <algorithm>
#include <cmath>

#include "common/io/scenario_loader.h"

namespace herding::core {

std::string milliseconds(double seconds) { return std::to_string(std::llround(seconds * 1000.0)); }

RunCopy::RunCopy(const Scenario& scenario_in, const WorldProtocolConfig& config_in, std::uint64_t run_id_in,
                 std::function<void(const WorldState&)> on_state_in)
    : scenario(scenario_in),
      config(config_in),
      run_id(run_id_in),
      on_state(std::move(on_state_in)),
      yaml(toYaml(scenario)),
      model(buildHerdingModel(scenario)),
      state(initialState(scenario)),
      monitor(scenario, model) {
  const std::size_t count = scenario.agentCount();
  slots.resize(count);
  owners.assign(count, 0);
  for (std::size_t slot = 0; slot < count; ++slot) slots[slot].id = scenario.agentId(slot);
  commands.attackers.assign(scenario.attackers.size(), Vec2::Zero());
  commands.defenders.assign(static_cast<std::size_t>(scenario.defenderCount()), Vec2::Zero());
  newest_by_slot.assign(count, -1);
  const double rate = config.rate_hz > 0.0 ? config.rate_hz : 1.0 / scenario.dt;
  period = 1.0 / rate;
  step_seconds.reserve(static_cast<std::size_t>(std::min<std::int64_t>(scenario.stepCount(), 1 << 20)));
}

void RunCopy::log(std::string text) { actions.push_back(world_action::Log{std::move(text), std::nullopt}); }

void RunCopy::log(RunEvent event, std::string text) {
  actions.push_back(world_action::Log{std::move(text), std::move(event)});
}

void RunCopy::logOnce(const std::string& key, std::string text) {
  if (logged_once.insert(key).second) log(std::move(text));
}

void RunCopy::exitWith(int code) {
  phase = WorldPhase::kDone;
  exit_code = code;
  actions.emplace_back(std::in_place_type<world_action::Exit>, world_action::Exit{code});
}

std::size_t RunCopy::joinedCount() const {
  return static_cast<std::size_t>(
      std::count_if(slots.begin(), slots.end(), [](const Slot& s) { return s.owner != 0; }));
}

bool RunCopy::allAnswered() const {
  for (std::size_t slot = 0; slot < slots.size(); ++slot) {
    if (alive(slot) && slots[slot].answered != state.step) return false;
  }
  return true;
}

void RunCopy::heardFrom(std::size_t slot, double now) {
  slots[slot].last_heard = last_sample = now;
  intake_stall_credit = 0.0;
}

bool RunCopy::recordAnswer(std::size_t slot, const CommandMessage& command) {
  if (command.step < 0) return false;
  std::deque<Answer>& recent = slots[slot].recent;
  for (Answer& a : recent) {
    if (a.step == command.step && a.owner == command.owner) return false;  // a repeat: the same answer
  }
  if (recent.size() == kRecentAnswers) recent.pop_front();
  recent.push_back({command.step, command.velocity, command.owner});
  if (command.step <= newest_by_slot[slot]) return false;
  newest_by_slot[slot] = command.step;
  // The run went at least as far as the second newest of the agents' newest answers: a single
  // agent's claim (a hostile one's answer to a step far ahead) proves nothing.
  std::int64_t first = -1, second = -1;
  for (std::int64_t s : newest_by_slot) {
    if (s > first) {
      second = first;
      first = s;
    } else if (s > second) {
      second = s;
    }
  }
  if (second <= newest_answer) return false;
  newest_answer = second;
  return true;
}

const RunCopy::Answer* RunCopy::answerFor(std::size_t slot, std::int64_t step) const {
  const Slot& s = slots[slot];
  const Answer* other = nullptr;
  for (const Answer& r : s.recent) {
    if (r.step != step) continue;
    if (r.owner == s.owner) return &r;
    if (!other) other = &r;
  }
  return other;
}

const RunCopy::Answer* RunCopy::ownAnswer(std::size_t slot, std::int64_t step) const {
  const Answer* answer = answerFor(slot, step);
  return answer && answer->owner == slots[slot].owner ? answer : nullptr;
}

void RunCopy::describe(RunPhase run_phase, std::int32_t outcome, WorldStateMessage& out) {
  for (std::size_t slot = 0; slot < slots.size(); ++slot) owners[slot] = slots[slot].owner;
  describeWorldState(scenario, state, run_id, run_phase, outcome, owners, out);
}

void RunCopy::observeStart() {
  monitor.observeState(state);
  if (on_state) on_state(state);
}

void RunCopy::step() {
  stepWorld(state, commands, scenario, monitor);
  if (on_state) on_state(state);
}

// Each change is recorded at this copy's step, as the primary recorded it at its own (it publishes
// a change at once, or with the next step).
void RunCopy::reconcileAgents(const WorldStateMessage& message) {
  if (message.agents.size() != slots.size()) return;
  for (std::size_t slot = 0; slot < slots.size(); ++slot) {
    const AgentStatus& theirs = message.agents[slot];
    Slot& s = slots[slot];
    if (theirs.owner != 0 && theirs.owner != s.owner) {
      const bool rejoin = s.owner != 0 && phase == WorldPhase::kRunning;
      s.owner = theirs.owner;
      s.answered.reset();
      // The primary heard the new owner just now; this copy heard it under a nonce it did not know.
      s.last_heard = std::max(s.last_heard, hearing.primary_heard);
      if (rejoin && theirs.alive) {
        setAlive(slot, true);
        monitor.rejoinAgent(s.id, state.time);
      }
    }
    if (phase != WorldPhase::kRunning || theirs.alive == alive(slot)) continue;
    setAlive(slot, theirs.alive);
    if (theirs.alive)
      monitor.rejoinAgent(s.id, state.time);
    else
      monitor.loseAgent(s.id, state.time);
  }
}

void RunCopy::keepForTakeover(WorldStateMessage message) {
  recent_states.push_back(std::move(message));
  if (recent_states.size() > kRecentAnswers) recent_states.pop_front();
}

void RunCopy::creditStalls(double now) {
  // Time this node itself was not running is nobody's silence: their samples were waiting for it.
  double credit = std::max(0.0, now - last_tick - kOwnStallAllowance);
  // Hearing nobody at all: more likely its own intake is stuck (allowances.intake_stall per
  // episode, which the next sample ends).
  if (now - last_sample > 2.0 * kHeartbeatPeriod) {
    const double intake = std::min(now - std::max(last_tick, last_sample + 2.0 * kHeartbeatPeriod),
                                   config.allowances.intake_stall - intake_stall_credit);
    if (intake > credit) {
      intake_stall_credit += intake - credit;
      credit = intake;
    }
  }
  if (credit <= 0.0) return;
  for (Slot& s : slots) s.last_heard = std::min(now, s.last_heard + credit);
}

// What waited in a stalled intake (the standby's own, when a killed primary held its port) comes
// in a burst.
void RunCopy::noteIntake(double now) {
  const double heard = std::max(hearing.agent_heard, hearing.primary_heard);
  if (now - heard > 2.0 * kHeartbeatPeriod) {
    hearing.intake_resumed = now;
    hearing.stalled_since = heard;
  }
}

// A burst's samples waited in the intake, and say nothing of the primary after the stall began.
double RunCopy::heardAt(double now) const {
  return now - hearing.intake_resumed < config.allowances.burst_settle ? std::min(now, hearing.stalled_since) : now;
}

}  // namespace herding::core
