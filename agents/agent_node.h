#pragma once
// An agent process (the attacker or one defender): takes the scenario and the world state from
// the wire, computes its own command with the core, and publishes it.
#include <atomic>
#include <string>

#include "agents/reliability.h"

namespace herding::agents {

struct AgentOptions {
  int domain = 0;
  std::string id;               // "attacker" or "d1".."dN"
  double join_timeout = 30.0;   // s to wait for a world to appear
  double world_timeout = 0.5;   // s a vanished world may take to come back (after 0.75 s of silence):
                                // 1.25 s in all, well inside the 2 s a loss must be noticed in
  bool wait_for_world = false;  // after losing the world, wait for a new one and join it
  std::string security_dir;     // DDS Security keystore (tools/security/make-keys.sh); empty: off
  dds::Reliability reliability = dds::Reliability::kReliable;  // of the world-state reader
};

inline constexpr int kAgentExitDone = 0;        // the run ended
inline constexpr int kAgentExitBadInput = 2;    // unknown or duplicate id, invalid scenario
inline constexpr int kAgentExitNoWorld = 3;     // no world appeared, or it vanished
inline constexpr int kAgentExitInterrupted = 130;

int runAgent(const AgentOptions& options, const std::atomic<bool>& stop);

}  // namespace herding::agents
