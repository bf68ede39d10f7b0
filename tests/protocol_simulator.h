#pragma once
// A deterministic simulation of a distributed run: the world's and every agent's protocol state
// machines (the same classes herd_world, herd_attacker and herd_defender run, with the real
// controllers) over a simulated network driven by one seed. Time is simulated; every delivery,
// timer, loss, duplicate, delay spike, process kill, restart, pause and hostile sample comes from
// the seed, so a seed replays exactly (docs/reliability.md, "The protocol simulator").
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/protocol/world_protocol.h"
#include "common/scenario/scenario.h"
#include "common/sim/safety_metrics.h"
#include "common/sim/world.h"

namespace herding::testing {

// What the network does to each sample, both ways.
struct LinkFaults {
  double loss = 0.0;          // probability a sample is lost
  double duplicate = 0.0;     // probability it arrives twice
  double delay_min = 0.0001;  // s; uniform in [min, max]: samples overtake each other
  double delay_max = 0.002;
  double spike = 0.0;          // probability of a delay spike on top
  double spike_delay = 0.2;    // s, at most
  bool repair = false;         // reliable readers: a lost sample arrives after a repair instead
  double repair_delay = 0.02;  // s, at most
};

struct AgentKill {
  std::string id;
  std::int64_t at_step = 0;             // kill -9 once the world published this step
  std::optional<double> restart_after;  // s later, a new process with the same id
};

struct Claimant {
  std::string id;  // a second process with the id of a live agent
  std::int64_t at_step = 0;
};

struct Pause {
  std::string who;  // "world" or an agent id: the process stops running, then goes on
  std::int64_t at_step = 0;
  double length = 0.0;  // s
  // Only what arrives waits; the process's timers run on (its receiving thread is stuck, as when
  // a killed process holds the lock of the port it listens on).
  bool intake_only = false;
};

struct Hostile {
  std::string id;               // this agent's commands are corrupted:
  int nan_every = 3;            // a NaN velocity for every step divisible by this
  std::int64_t future_at = 10;  // and, once, an answer to step future_at + 1000 when at this step
};

struct WorldEnd {
  std::int64_t at_step = 0;
  bool kill = true;                          // kill -9; false: SIGINT (the world ends the run itself)
  std::optional<double> second_world_after;  // s later a new world (new run id) starts
  // The killed world held the lock of its standby's shared-memory port: the standby hears
  // nothing for this long (s) from the kill (Fast DDS 2.9's health check gives the port up).
  double standby_deaf = 0.0;
  // The standby's writes block for this long (s) from the kill (a write into a port whose lock
  // the killed world held waits for that health check): what it publishes meanwhile waits in its
  // outbox (core::Outbox) and goes out in a burst.
  double standby_write_stall = 0.0;
  // The killed primary's last state the standby heard reaches it again this long (s) after its
  // takeover: the copy that waited in the port the killed world held, which the standby had
  // heard by another path (docs/reliability.md, "Middleware faults"; core's allowance late_state).
  double last_state_again_after = 0.0;
};

// The primary and its standby cannot reach each other for a while (the agents reach both).
struct WorldPartition {
  std::int64_t at_step = 0;
  double length = 0.0;  // s
};

struct SimPlan {
  std::string label;  // what the seed chose, for the failure message
  core::Scenario scenario;
  core::WorldProtocolConfig world;
  double world_timeout = 0.5;  // the agents' --world-timeout
  bool wait_for_world = false;
  LinkFaults faults;
  double start_spread = 0.05;  // processes start at random times within this
  double discovery_delay = 0.01;
  std::vector<AgentKill> kills;
  std::vector<Claimant> claimants;
  std::vector<Pause> pauses;
  std::optional<Hostile> hostile;
  std::optional<std::int64_t> kill_all_at;  // every agent process killed with -9 at once
  bool standby = false;                     // a standby world follows the primary
  // The standby's state reader matches this long after the standby started (its node reads the
  // primary's states only once it hears every agent, and discovery or a handshake can take long):
  // it then gets the primary's history (64 states) and what follows. The primary waits for it when
  // world.wait_readers counts it, as herd_launch --standby has it.
  double standby_late_match = 0.0;
  std::optional<WorldPartition> world_partition;
  // A secured run in which this agent's first participant and the first world never complete
  // their handshake (Fast DDS 2.9.1's SecurityManager race, docs/security.md): nothing passes
  // between the two, either way; the agent sees the world discovered and not authenticated. Only
  // a fresh participant (its Reconnect) gets a fresh handshake. Every agent of the plan is secured.
  std::optional<std::string> stuck_handshake;
  bool ghost = false;  // samples of an earlier run keep arriving at every process
  std::optional<WorldEnd> world_end;
};

// One agent process, from start to exit.
struct ProcessRecord {
  std::string id;
  int instance = 0;  // 0: the first process of this id; 1.. restarts; claimants too
  bool claimant = false;
  double started = 0.0;
  std::optional<double> exited;
  std::optional<int> exit_code;
  std::optional<double> killed;
  struct Computed {
    std::uint64_t run_id;
    std::int64_t step;
  };
  std::vector<Computed> computed;  // the steps it computed a command for, in order
  std::vector<std::string> log;
};

struct SimEvent {
  double time = 0.0;
  std::string text;
};

struct SimResult {
  // Of the world that ended the run (the first world's run: the primary or its standby); before
  // anyone ended it, of the first world.
  std::vector<core::WorldState> trajectory;  // its states, from step 0
  std::optional<core::RunSummary> summary;   // as it wrote it
  std::optional<int> world_exit;
  std::optional<double> world_exit_time;
  std::optional<double> run_ended_time;    // when it ended the run
  std::string ended_by;                    // "world" or "standby"
  std::map<std::string, int> world_exits;  // every world process that exited, by name
  // A step published twice with different positions (by two worlds): "step k: world / standby".
  // Published: written to the wire by the node's outbox, not only decided by the protocol.
  std::vector<std::string> conflicting_states;
  // The running states of the first world's run a recorder got (from either world), by step: it
  // reads reliably, but a sample lost on the way is repaired only if its writer was not killed.
  std::set<std::int64_t> recorded_steps;
  // The primary and its standby were kept apart (a partition, a pause or deaf spell of the primary) until this
  // time, the last such spell's end; and the last time both wrote running states of the run, each
  // within two heartbeats of the other's (two primaries at once).
  std::optional<double> worlds_reunited_at;
  // How long after its first participant and the first world discovered each other the world
  // heard the agent of plan.stuck_handshake join.
  std::optional<double> stuck_agent_join_delay;
  std::optional<double> both_writing_at;
  std::optional<int> second_world_exit;
  std::optional<double> second_world_exit_time;
  std::optional<core::RunSummary> second_summary;
  std::vector<ProcessRecord> processes;
  std::map<std::string, double> lost_at;  // id -> when the world first declared it lost
  // id -> how long the first world had heard nothing of that agent's process when it declared it
  // lost (the network's silence; less than --agent-timeout would be the protocol's fault)
  std::map<std::string, double> silence_at_loss;
  std::map<std::string, std::vector<core::DiagnosticsMessage>> diagnostics;  // per defender id
  std::map<std::string, double> killed_at;                                   // id -> when its first process was killed
  std::vector<SimEvent> world_log;
  double end_time = 0.0;               // when the last process ended
  bool hung = false;                   // the time limit came first
  std::int64_t nan_commands_sent = 0;  // distinct steps the hostile agent answered with NaN
  std::vector<std::int64_t> nan_steps;
  std::int64_t future_commands_sent = 0;
};

// The fault mix of a seed: scenario, clock mode, link faults and at most a few process faults.
// Seeds from here on plan runs of two_attackers.yaml.
inline constexpr std::uint64_t kSeveralAttackersSeeds = 1000000;
SimPlan planForSeed(std::uint64_t seed);
// Every fault off: the whole scenario over a lossy, reordering, duplicating network.
SimPlan wholeRunPlan(std::uint64_t seed);
// A shipped scenario cut to `duration` s, no fault at all (the regression tests add theirs).
SimPlan plainPlan(const std::string& scenario_file, double duration, const std::string& label);

// The same plan on a well-behaved middleware: none of its faults (a port lock's deaf or blocked
// spell, a late match), and no allowance for them (core::kNoAllowances). Network faults and process
// faults stay.
SimPlan withoutMiddlewareFaults(SimPlan plan);
inline constexpr const char* kWellBehavedLabel = " [well-behaved middleware, no allowances]";

SimResult simulate(const SimPlan& plan, std::uint64_t seed);

// The properties a run must have (docs/reliability.md); empty when it has them all. `reference`
// is herd_sim's trajectory of the same scenario, `reference_summary` its summary.
std::vector<std::string> checkProperties(const SimPlan& plan, const SimResult& result,
                                         const std::vector<core::WorldState>& reference,
                                         const core::RunSummary& reference_summary);

// The scenario files the plans use, from the source tree.
core::Scenario loadShippedScenario(const std::string& name);

// A time or a rate in a plan's label or a failure, to the millisecond.
std::string formatMillis(double v);

}  // namespace herding::testing
