#include "agents/nodes/herd_agent_main.h"

#include <CLI/CLI.hpp>

#include <iostream>

#include "agents/nodes/agent_node.h"
#include "agents/nodes/cli_options.h"
#include "agents/nodes/process_priority.h"
#include "agents/nodes/process_signals.h"
#include "common/scenario/scenario.h"

namespace herding::agents {

int agentMain(int argc, char** argv, const std::string& program, const std::string& fixed_id) {
  CLI::App app{program +
               ": one agent of a distributed run. Takes the scenario and the world state "
               "from the world over DDS (no scenario file), computes its own command with the "
               "herding core and publishes it.\nExit codes: 0 the run ended, 2 unknown or duplicate "
               "id or invalid scenario, 3 no world appeared or it vanished, 130 interrupted."};
  AgentOptions options;
  options.id = fixed_id;
  const bool defender = fixed_id.empty();
  if (defender) {
    app.add_option("--id", options.id, "this defender's id, d1..dN")->required();
  } else {
    app.add_option("--id", options.id,
                   "this attacker's id: " + fixed_id +
                       " (the default) for a scenario with `attacker:`, "
                       "a1..aM or its `id` for one with `attackers:`");
  }
  app.add_option("--domain", options.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--join-timeout", options.join_timeout, "s to wait for a world to appear")
      ->check(herding::agents::positiveNumber());
  app.add_option("--world-timeout", options.world_timeout,
                 "s a vanished world may take to come back before this agent exits with 3")
      ->check(herding::agents::positiveNumber());
  app.add_option("--security", options.security_dir,
                 "DDS Security keystore from tools/security/make-keys.sh; loads DIR/<id>/")
      ->check(CLI::ExistingDirectory);
  addReliabilityOption(app, options.reliability, "this agent's world-state reader", "reliable");
  app.add_flag("--wait-for-world", options.wait_for_world,
               "when the world vanishes, wait for a new world and join it instead of exiting");
  app.add_option("--log-json", options.log_json,
                 "append this process's run events to FILE, one JSON object a line (docs/architecture.md, \"Events\")");
  ProcessPriority priority;
  addPriorityOptions(app, priority);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : core::kAgentExitBadInput;
  }
  if (const std::string why = applyPriority(priority); !why.empty()) {
    std::cerr << program << ": " << why << "\n";
    return core::kAgentExitBadInput;
  }
  const bool defender_like = core::looksLikeDefenderId(options.id);
  if (defender && !defender_like) {
    std::cerr << program << ": --id must be a defender id d1..dN, not '" << options.id << "'\n";
    return core::kAgentExitBadInput;
  }
  if (!defender && (defender_like || options.id.empty())) {
    std::cerr << program << ": --id must be an attacker's id (attacker, a1..aM), not '" << options.id << "'\n";
    return core::kAgentExitBadInput;
  }
  installStopHandlers();
  try {
    return runAgent(options, stopFlag());
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return core::kAgentExitBadInput;
  }
}

}  // namespace herding::agents
