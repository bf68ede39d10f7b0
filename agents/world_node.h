#pragma once
// The world process: owns time, integrates the agents' commands with the core, publishes the
// world state, and writes the same run folder as herd_sim.
#include <atomic>
#include <string>

#include "agents/reliability.h"
#include "common/scenario.h"

namespace herding::agents {

enum class ClockMode { kLockstep, kRealtime };

struct WorldOptions {
  int domain = 0;
  ClockMode mode = ClockMode::kLockstep;
  double rate_hz = 0.0;          // real time: steps per wall-clock second; 0 means 1/dt
  std::string out_dir;           // empty: no files
  double join_timeout = 30.0;    // s to wait for every agent to join
  double command_timeout = 10.0; // s of silence from a live agent in lockstep before giving up
  double resend_interval = 0.15; // s without progress before the state is published again (it
                                 // is also the world's heartbeat: agents call a world lost after
                                 // 0.75 s without a sample)
  double agent_timeout = 0.75;   // s of silence (not even a heartbeat) before an agent is lost
  int wait_readers = 0;          // start only once this many readers matched the world state
                                 // (agents plus recorders that must see the whole run)
  std::string security_dir;      // DDS Security keystore (tools/security/make-keys.sh); empty: off
  dds::Reliability reliability = dds::Reliability::kReliable;  // of the command reader
};

// Exit codes shared with herd_sim, plus the world's own.
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitNotSuccess = 1;
inline constexpr int kExitBadInput = 2;       // also: agents that never joined
inline constexpr int kExitAgentsSilent = 3;   // live agents stopped answering
inline constexpr int kExitInterrupted = 130;  // SIGINT/SIGTERM

int runWorld(const core::Scenario& scenario, const WorldOptions& options,
             const std::atomic<bool>& stop);

}  // namespace herding::agents
