// herd_world: the world process of a distributed run.
#include <CLI/CLI.hpp>

#include <iostream>

#include "agents/dds/dds_entities.h"
#include "agents/nodes/cli_options.h"
#include "agents/nodes/process_priority.h"
#include "agents/nodes/process_signals.h"
#include "agents/nodes/world_node.h"
#include "common/io/scenario_loader.h"

int main(int argc, char** argv) {
  using namespace herding;
  CLI::App app{
      "herd_world: owns time in a distributed run. Publishes the scenario and the world "
      "state over DDS, applies each agent's command clamped to its max speed, and writes "
      "DIR/summary.json and DIR/trajectory.csv like herd_sim.\nExit codes: 0 success, 1 "
      "not a success, 2 bad input or agents that never joined, 3 agents stopped "
      "answering, 130 interrupted."};
  std::string scenario_path;
  agents::WorldOptions options;
  core::WorldProtocolConfig& protocol = options.protocol;
  std::string mode = "lockstep";
  app.add_option("SCENARIO", scenario_path, "scenario YAML file")->required();
  app.add_option("--domain", options.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--mode", mode, "lockstep (default; timing-independent) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--rate", protocol.rate_hz, "realtime: steps per second (default 1/dt)")
      ->check(herding::agents::positiveNumber());
  app.add_option("--out", options.out_dir, "folder for summary.json and trajectory.csv");
  app.add_option("--join-timeout", protocol.join_timeout, "s to wait for every agent to join")
      ->check(herding::agents::positiveNumber());
  app.add_option("--command-timeout", protocol.command_timeout,
                 "lockstep: s without a live agent's command before giving up")
      ->check(herding::agents::positiveNumber());
  app.add_option("--agent-timeout", protocol.agent_timeout,
                 "s of silence after which an agent is lost and the run goes on without it (raise it "
                 "on lossy networks)")
      ->check(herding::agents::positiveNumber());
  CLI::Option* standby =
      app.add_flag("--standby", protocol.standby,
                   "follow the primary world of this scenario (same file) and take the run over if it goes "
                   "silent; writes nothing meanwhile (loads DIR/standby/ with --security)");
  app.add_option("--takeover-after", protocol.takeover_after,
                 "standby: s without the primary's states or any sign the run goes on before taking over")
      ->check(herding::agents::positiveNumber())
      ->needs(standby);
  app.add_option("--wait-readers", protocol.wait_readers,
                 "start only once this many readers matched the world state (agents + recorders)")
      ->check(herding::agents::nonNegativeNumber());
  agents::addReliabilityOption(app, options.reliability, "the world's command reader", "reliable");
  // Accepted as before; the world no longer cleans at all: a clean racing with agents that are
  // just making their ports deletes them, and a restarted world no longer needs it (each
  // participant takes a random slot with no port left of a killed one). herd_launch cleans.
  bool no_shm_clean = true;
  app.add_flag("--no-shm-clean", no_shm_clean,
               "accepted for compatibility: the world never runs `fastdds shm clean` (herd_launch does, "
               "before it starts anything)");
  app.add_option("--security", options.security_dir,
                 "DDS Security keystore from tools/security/make-keys.sh; loads DIR/world/")
      ->check(CLI::ExistingDirectory);
  app.add_option("--log-json", options.log_json,
                 "append this process's run events to FILE, one JSON object a line (docs/architecture.md, \"Events\")");
  agents::ProcessPriority priority;
  agents::addPriorityOptions(app, priority);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : core::kExitBadInput;
  }
  if (const std::string why = agents::applyPriority(priority); !why.empty()) {
    std::cerr << "herd_world: " << why << "\n";
    return core::kExitBadInput;
  }
  protocol.mode = mode == "realtime" ? core::ClockMode::kRealtime : core::ClockMode::kLockstep;
  core::Scenario scenario;
  if (!core::loadScenarioOrReport(scenario_path, scenario, std::cerr)) return core::kExitBadInput;
  agents::installStopHandlers();
  try {
    return agents::runWorld(scenario, options, agents::stopFlag());
  } catch (const std::exception& e) {
    std::cerr << "herd_world: " << e.what() << "\n";
    return core::kExitBadInput;
  }
}
