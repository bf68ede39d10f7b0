#pragma once
// The primary world: it writes the run (scenario, states) on its copy. Joining: it publishes the
// scenario and takes join requests; running: it steps on every agent's answer (lockstep) or on its
// clock (real time); ending: FINISHED published, it waits for the agents to see it. A primary
// steps down for another world writing the run further ahead (the caller then makes it a standby).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "common/protocol/world_protocol_types.h"
#include "common/protocol/world_run_copy.h"

namespace herding::core {

class PrimaryRole {
 public:
  // Why this world is to step down, if it is.
  using StepDown = std::optional<std::string>;

  // The run's first primary, at start().
  void start(RunCopy& run, double now);
  // A standby that takes the run over with its copy.
  void takeOver(RunCopy& run, double now);

  StepDown onCommand(RunCopy& run, std::size_t slot, const CommandMessage& command, double now);
  StepDown onWorldState(RunCopy& run, const WorldStateMessage& message, bool outranks_us, double now);
  void onTick(RunCopy& run, double now, const WorldLinkStatus& link);
  void onStop(RunCopy& run, double now);
  double nextTick(const RunCopy& run) const;

 private:
  void publish(RunCopy& run, RunPhase phase, double now, std::int32_t outcome = -1);
  void joined(RunCopy& run, double now);
  void tickJoining(RunCopy& run, double now, const WorldLinkStatus& link);
  void startRun(RunCopy& run, double now);
  void tickRunning(RunCopy& run, double now);
  void commandsTimedOut(RunCopy& run, double now);
  void declareSilentAgentsLost(RunCopy& run, double now);
  void advance(RunCopy& run, double now);       // applies the commands to the current state and goes on
  void realtimeStep(RunCopy& run, double now);  // one real-time period: counts late and missing, then advance
  void finish(RunCopy& run, int code, double now);
  void tickEnding(RunCopy& run, double now, const WorldLinkStatus& link);
  std::string runLine(const RunCopy& run, const RunSummary& summary, double now) const;

  bool all_joined_ = false;
  double next_deadline_ = 0.0;  // real time: when the current state's period ends
  double last_publish_ = 0.0;
  double end_started_ = 0.0;
  int outcome_ = kExitSuccess;
  std::optional<std::pair<std::int64_t, double>> took_over_;  // at this step, then
  bool catching_up_ = false;                                  // within takeOver(): its states are Delivery::kEvery
};

}  // namespace herding::core
