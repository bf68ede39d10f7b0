#pragma once
// The world process: the core's world protocol (common/protocol/world_protocol.h) wired to DDS. Commands
// become events, the protocol's actions become writes, log lines and the run folder's files.
#include <atomic>
#include <string>

#include "agents/dds/reliability.h"
#include "common/protocol/run_protocol.h"
#include "common/protocol/world_protocol.h"
#include "common/scenario/scenario.h"

namespace herding::agents {

struct WorldOptions {
  int domain = 0;
  core::WorldProtocolConfig protocol;  // mode, rate, join/command/agent timeouts, wait_readers
  std::string out_dir;                 // empty: no files
  std::string security_dir;            // DDS Security keystore (tools/security/make-keys.sh); empty: off
  dds::Reliability reliability = dds::Reliability::kReliable;  // of the command reader
  std::string log_json;  // --log-json: the file events are appended to; empty: none
};

// Runs one world until its protocol exits; returns the exit code (core::kExit*).
int runWorld(const core::Scenario& scenario, const WorldOptions& options, const std::atomic<bool>& stop);

}  // namespace herding::agents
