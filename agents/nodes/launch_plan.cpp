#include "agents/nodes/launch_plan.h"

#include <algorithm>

#include "common/io/scenario_loader.h"
#include "common/protocol/middleware_allowances.h"

namespace herding::agents {

namespace {

using Words = std::vector<std::string>;

void append(Words& argv, const Words& words) { argv.insert(argv.end(), words.begin(), words.end()); }

PlannedProcess worldProcess(const LaunchOptions& o, const core::Scenario& scenario, const std::string& bin) {
  PlannedProcess world{"world",
                       {bin + "/herd_world", o.scenario_path, "--domain", std::to_string(o.domain), "--mode", o.mode,
                        "--join-timeout", core::formatDouble(o.join_timeout)},
                       true,
                       false};
  if (!o.print_only) world.argv.emplace_back("--no-shm-clean");  // herd_launch cleans before anyone starts
  if (o.rate > 0.0) append(world.argv, {"--rate", core::formatDouble(o.rate)});
  if (o.agent_timeout > 0.0) append(world.argv, {"--agent-timeout", core::formatDouble(o.agent_timeout)});
  if (!o.out_dir.empty()) append(world.argv, {"--out", o.out_dir});
  if (!o.record_path.empty() || o.standby) {
    // The world starts only once the recorder and the standby read the world state too: they see
    // the whole run from its first state.
    const std::size_t readers = scenario.agentCount() + (o.record_path.empty() ? 0 : 1) + (o.standby ? 1 : 0);
    append(world.argv, {"--wait-readers", std::to_string(readers)});
  }
  return world;
}

// The primary's line without --wait-readers (that is the primary's start; a standby starts
// nothing), with --standby.
PlannedProcess standbyProcess(PlannedProcess world) {
  world.name = "standby";
  const auto wait = std::find(world.argv.begin(), world.argv.end(), "--wait-readers");
  if (wait != world.argv.end()) world.argv.erase(wait, wait + 2);
  world.argv.emplace_back("--standby");
  return world;
}

// Agents wait for the world as long as the world waits for them (discovery of 100 processes on 2
// cores takes longer than the agents' default 30 s).
std::vector<PlannedProcess> agentProcesses(const LaunchOptions& o, const core::Scenario& scenario,
                                           const std::string& bin) {
  const std::string domain = std::to_string(o.domain), join = core::formatDouble(o.join_timeout);
  std::vector<PlannedProcess> agents;
  for (const core::AttackerSpec& a : scenario.attackers) {
    PlannedProcess attacker{a.id, {bin + "/herd_attacker", "--domain", domain, "--join-timeout", join}, false, true};
    if (scenario.listsAttackers()) attacker.argv.insert(attacker.argv.begin() + 1, {"--id", a.id});
    agents.push_back(attacker);
  }
  for (int j = 0; j < scenario.defenderCount(); ++j) {
    const std::string id = core::defenderId(j);
    agents.push_back(
        {id, {bin + "/herd_defender", "--id", id, "--domain", domain, "--join-timeout", join}, false, true});
  }
  return agents;
}

}  // namespace

std::vector<PlannedProcess> planLaunch(const LaunchOptions& o, const core::Scenario& scenario,
                                       const std::string& bin_dir) {
  std::vector<PlannedProcess> plan{worldProcess(o, scenario, bin_dir)};
  if (o.standby) plan.push_back(standbyProcess(plan.front()));
  for (PlannedProcess& agent : agentProcesses(o, scenario, bin_dir)) plan.push_back(std::move(agent));
  if (!o.record_path.empty()) {
    plan.push_back({"recorder",
                    {bin_dir + "/herd_logger", "record", "-o", o.record_path, "--domain", std::to_string(o.domain)},
                    false,
                    false});
  }
  if (!o.security_dir.empty()) {
    for (PlannedProcess& p : plan) append(p.argv, {"--security", o.security_dir});
  }
  if (!o.log_json.empty()) {
    for (PlannedProcess& p : plan) {
      if (p.world || p.agent) append(p.argv, {"--log-json", o.log_json});
    }
  }
  double world_timeout = o.world_timeout;
  if (o.standby && world_timeout <= 0.0) world_timeout = core::kFastDds29Allowances.standby_world_timeout;
  if (world_timeout > 0.0) {
    for (PlannedProcess& p : plan) {
      if (p.agent) append(p.argv, {"--world-timeout", core::formatDouble(world_timeout)});
    }
  }
  // Every process of a launch shares this host, where samples are lost only to overload and the
  // lockstep's re-publish repairs them for less than the middleware's acknowledgments
  // (docs/performance.md, "Best-effort readers"). Printed commands are for other machines, whose
  // losses are real: reliable unless asked.
  const auto knobs = [](const std::optional<int>& nice, const std::string& cpus) {
    Words words;
    if (nice) append(words, {"--nice", std::to_string(*nice)});
    if (!cpus.empty()) append(words, {"--cpus", cpus});
    return words;
  };
  for (PlannedProcess& p : plan) {
    if (p.world) append(p.argv, knobs(o.world_nice, o.world_cpus));
    if (p.agent) append(p.argv, knobs(o.agent_nice, o.agent_cpus));
  }
  dds::Reliability reliability = o.reliability;
  if (o.print_only && !o.reliability_given) reliability = dds::Reliability::kReliable;
  if (reliability != dds::Reliability::kReliable) {
    for (PlannedProcess& p : plan) {
      if (p.name != "recorder") append(p.argv, {"--reliability", dds::toString(reliability)});
    }
  }
  return plan;
}

std::string commandLine(const PlannedProcess& process) {
  const auto quote = [](const std::string& word) {
    if (!word.empty() &&
        word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:") ==
            std::string::npos) {
      return word;
    }
    std::string quoted = "'";
    for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return quoted + "'";
  };
  std::string line;
  for (const std::string& word : process.argv) line += (line.empty() ? "" : " ") + quote(word);
  return line;
}

}  // namespace herding::agents
