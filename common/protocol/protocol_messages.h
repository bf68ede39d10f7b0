#pragma once
// The run protocol's messages as plain structs, field for field those of idl/herding.idl, and the
// conversions between them and the core's world state. agents/dds/translators.* moves them to and from
// the generated DDS types; the protocol state machines and their simulator use only these.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/math/types.h"
#include "common/scenario/scenario.h"
#include "common/sim/world.h"

namespace herding::core {

enum class AgentRole { kAttacker, kDefender };

enum class RunPhase {
  kJoining,  // waiting for agents; `agents` holds the start positions and who joined
  kRunning,
  kFinished,  // the end of the run; `outcome` is the world's exit code
};

// Topic herding/scenario: the validated scenario as its canonical YAML (core::toYaml).
struct ScenarioAnnouncement {
  std::uint64_t run_id = 0;  // random per world start: samples of other runs are ignored
  std::string name;
  std::string yaml;
  std::uint32_t defender_count = 0;
};

struct AgentStatus {
  std::string id;
  AgentRole role = AgentRole::kDefender;
  Vec2 position{0.0, 0.0};
  Vec2 velocity{0.0, 0.0};  // applied over the step that ended at the state's time
  bool alive = true;
  std::uint64_t owner = 0;  // nonce of the process that holds the id; 0: nobody yet
};

// Topic herding/world_state: one per step.
struct WorldStateMessage {
  std::uint64_t run_id = 0;
  std::int64_t step = 0;
  double time = 0.0;
  RunPhase phase = RunPhase::kJoining;
  std::int32_t outcome = -1;
  std::vector<AgentStatus> agents;  // by slot: the attackers, then d1..dN (Scenario::agentId)
};

// The step of a join request (and of an agent's heartbeat before it holds its id).
inline constexpr std::int64_t kJoinRequestStep = -1;

// Topic herding/command, keyed by agent_id.
struct CommandMessage {
  std::string agent_id;
  std::uint64_t run_id = 0;
  std::uint64_t owner = 0;               // random per agent process
  std::int64_t step = kJoinRequestStep;  // the state this answers
  Vec2 velocity{0.0, 0.0};
};

// Topic herding/diagnostics: what a defender computed for a step.
struct DiagnosticsMessage {
  std::string agent_id;
  std::uint64_t run_id = 0;
  std::int64_t step = 0;
  double psi = 0.0;
  double psi_prime = 0.0;
  double psi_prime_rate = 0.0;
  Vec2 goal{0.0, 0.0};
  std::string mode;
};

// Agents by slot, the order of WorldStateMessage: the scenario's attackers (slots 0..M-1), then
// defender dj at slot M + j - 1.
std::optional<std::size_t> agentSlot(const std::string& id, const Scenario& scenario);
std::string slotId(std::size_t slot, const Scenario& scenario);

// Fills `out` (its buffers are reused from step to step) with `state`, the run's id, phase and
// outcome, and the owner of each slot.
void describeWorldState(const Scenario& scenario, const WorldState& state, std::uint64_t run_id, RunPhase phase,
                        std::int32_t outcome, const std::vector<std::uint64_t>& owners, WorldStateMessage& out);

// The world state of a message for `scenario`. False, with the reason, if it does not fit: a wrong
// agent count, id or role, a negative step, non-finite numbers.
bool readWorldState(const WorldStateMessage& message, const Scenario& scenario, WorldState& out, std::string& why);

}  // namespace herding::core
