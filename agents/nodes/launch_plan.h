#pragma once
// What herd_launch starts, decided before anything runs: one command line per process (the world,
// maybe its standby, one herd_attacker per attacker, one herd_defender per defender, maybe a
// recorder), as pure data. `herd_launch --print` prints it; a launch spawns it and, with
// --respawn, starts a dead agent's line again.
#include <optional>
#include <string>
#include <vector>

#include "agents/dds/reliability.h"
#include "common/scenario/scenario.h"

namespace herding::agents {

// herd_launch's options (herd_launch --help says what each does).
struct LaunchOptions {
  std::string scenario_path;
  int domain = 0;
  std::string mode = "lockstep";
  double rate = 0.0;  // 0: the world's default
  std::string out_dir;
  double join_timeout = 30.0;
  double agent_timeout = 0.0;  // 0: the world's default
  double world_timeout = 0.0;  // 0: the agents' default; with a standby the allowance for it
  std::string record_path;     // empty: no recorder
  std::string security_dir;    // empty: unsecured
  std::string log_json;        // every world's and agent's --log-json; empty: none
  bool standby = false;
  bool print_only = false;  // commands for other machines: reliable unless reliability_given
  dds::Reliability reliability = dds::Reliability::kBestEffort;
  bool reliability_given = false;
  // Real-time knobs (process_priority.h), passed as --nice and --cpus: the worlds' and the agents'.
  std::optional<int> world_nice, agent_nice;
  std::string world_cpus, agent_cpus;
};

// herd_launch --mode realtime runs the worlds at this nice value when it may (and nothing says
// otherwise): the hub then keeps its period while the agents fill every core.
inline constexpr int kRealtimeWorldNice = -10;

struct PlannedProcess {
  std::string name;               // "world", "standby", an agent's id, "recorder"
  std::vector<std::string> argv;  // argv[0] is the executable's path
  bool world = false;             // the world or its standby: the launch lasts as long as one runs
  bool agent = false;             // what --respawn starts again
};

// The processes in start order: the world first, then the standby, the agents, the recorder.
// `bin_dir`: where the executables are.
std::vector<PlannedProcess> planLaunch(const LaunchOptions& options, const core::Scenario& scenario,
                                       const std::string& bin_dir);

// One line a POSIX shell runs as `process` (words quoted where they need it).
std::string commandLine(const PlannedProcess& process);

}  // namespace herding::agents
