#include "agents/dds/translators.h"

#include "common/io/scenario_loader.h"

namespace herding::dds {

namespace {
void toWire(const core::Vec2& in, msg::Vector2& out) {
  out.x(in.x());
  out.y(in.y());
}
core::Vec2 fromWire(const msg::Vector2& in) { return {in.x(), in.y()}; }
}  // namespace

void toWire(const core::ScenarioAnnouncement& in, msg::ScenarioDescription& out) {
  out.run_id(in.run_id);
  out.name(in.name);
  out.yaml(in.yaml);
  out.defender_count(in.defender_count);
}

void fromWire(const msg::ScenarioDescription& in, core::ScenarioAnnouncement& out) {
  out.run_id = in.run_id();
  out.name = in.name();
  out.yaml = in.yaml();
  out.defender_count = in.defender_count();
}

void toWire(const core::WorldStateMessage& in, msg::WorldState& out) {
  out.run_id(in.run_id);
  out.step(in.step);
  out.time(in.time);
  out.phase(in.phase == core::RunPhase::kJoining   ? msg::PHASE_JOINING
            : in.phase == core::RunPhase::kRunning ? msg::PHASE_RUNNING
                                                   : msg::PHASE_FINISHED);
  out.outcome(in.outcome);
  std::vector<msg::AgentStatus>& agents = out.agents();
  agents.resize(in.agents.size());
  for (std::size_t i = 0; i < in.agents.size(); ++i) {
    const core::AgentStatus& a = in.agents[i];
    msg::AgentStatus& w = agents[i];
    if (w.id() != a.id) w.id(a.id);
    w.role(a.role == core::AgentRole::kAttacker ? msg::ROLE_ATTACKER : msg::ROLE_DEFENDER);
    toWire(a.position, w.position());
    toWire(a.velocity, w.velocity());
    w.alive(a.alive);
    w.owner(a.owner);
  }
}

void fromWire(const msg::WorldState& in, core::WorldStateMessage& out) {
  out.run_id = in.run_id();
  out.step = in.step();
  out.time = in.time();
  // A phase this build does not know reads as JOINING: nothing is answered or ended on it.
  out.phase = in.phase() == msg::PHASE_RUNNING    ? core::RunPhase::kRunning
              : in.phase() == msg::PHASE_FINISHED ? core::RunPhase::kFinished
                                                  : core::RunPhase::kJoining;
  out.outcome = in.outcome();
  const std::vector<msg::AgentStatus>& agents = in.agents();
  out.agents.resize(agents.size());
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const msg::AgentStatus& w = agents[i];
    core::AgentStatus& a = out.agents[i];
    if (a.id != w.id()) a.id = w.id();
    a.role = w.role() == msg::ROLE_ATTACKER ? core::AgentRole::kAttacker : core::AgentRole::kDefender;
    a.position = fromWire(w.position());
    a.velocity = fromWire(w.velocity());
    a.alive = w.alive();
    a.owner = w.owner();
  }
}

void toWire(const core::CommandMessage& in, msg::Command& out) {
  if (out.agent_id() != in.agent_id) out.agent_id(in.agent_id);
  out.run_id(in.run_id);
  out.owner(in.owner);
  out.step(in.step);
  toWire(in.velocity, out.velocity());
}

void fromWire(const msg::Command& in, core::CommandMessage& out) {
  if (out.agent_id != in.agent_id()) out.agent_id = in.agent_id();
  out.run_id = in.run_id();
  out.owner = in.owner();
  out.step = in.step();
  out.velocity = fromWire(in.velocity());
}

void toWire(const core::DiagnosticsMessage& in, msg::Diagnostics& out) {
  if (out.agent_id() != in.agent_id) out.agent_id(in.agent_id);
  out.run_id(in.run_id);
  out.step(in.step);
  out.psi(in.psi);
  out.psi_prime(in.psi_prime);
  out.psi_prime_rate(in.psi_prime_rate);
  toWire(in.goal, out.goal());
  out.mode(in.mode);
}

void fromWire(const msg::Diagnostics& in, core::DiagnosticsMessage& out) {
  out.agent_id = in.agent_id();
  out.run_id = in.run_id();
  out.step = in.step();
  out.psi = in.psi();
  out.psi_prime = in.psi_prime();
  out.psi_prime_rate = in.psi_prime_rate();
  out.goal = fromWire(in.goal());
  out.mode = in.mode();
}

core::Scenario scenarioFromWire(const msg::ScenarioDescription& message) {
  return core::parseScenario(message.yaml(), "scenario '" + message.name() + "' from the world");
}

}  // namespace herding::dds
