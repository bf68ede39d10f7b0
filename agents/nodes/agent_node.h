#pragma once
// An agent process (the attacker or one defender): the core's agent protocol
// (common/protocol/agent_protocol.h) wired to DDS. It takes the scenario and the world state from the wire,
// computes its own command with the core, and publishes it.
#include <atomic>
#include <string>

#include "agents/dds/reliability.h"
#include "common/protocol/run_protocol.h"

namespace herding::agents {

struct AgentOptions {
  int domain = 0;
  std::string id;               // "attacker" or "d1".."dN"
  double join_timeout = 30.0;   // s to wait for a world to appear
  double world_timeout = 0.5;   // s a world silent for core::kSilenceLimit may take to come back:
                                // 1.25 s in all, well inside the 2 s a loss must be noticed in
  bool wait_for_world = false;  // after losing the world, wait for a new one and join it
  std::string security_dir;     // DDS Security keystore (tools/security/make-keys.sh); empty: off
  dds::Reliability reliability = dds::Reliability::kReliable;  // of the world-state reader
  std::string log_json;  // --log-json: the file events are appended to; empty: none
};

// Runs the agent until its protocol exits; returns the exit code (core::kAgentExit*).
int runAgent(const AgentOptions& options, const std::atomic<bool>& stop);

}  // namespace herding::agents
