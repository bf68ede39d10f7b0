#include "agents/nodes/launch_plan.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "common/io/scenario_loader.h"

namespace herding::agents {
namespace {

core::Scenario shipped(const std::string& name) {
  return core::loadScenarioFile(std::string(HERDING_SOURCE_DIR) + "/scenarios/" + name);
}

bool has(const PlannedProcess& p, const std::string& word) {
  return std::find(p.argv.begin(), p.argv.end(), word) != p.argv.end();
}

// The word after `option`, or "" without it.
std::string valueOf(const PlannedProcess& p, const std::string& option) {
  const auto it = std::find(p.argv.begin(), p.argv.end(), option);
  return it == p.argv.end() || it + 1 == p.argv.end() ? "" : *(it + 1);
}

const PlannedProcess& named(const std::vector<PlannedProcess>& plan, const std::string& name) {
  for (const PlannedProcess& p : plan) {
    if (p.name == name) return p;
  }
  throw std::runtime_error("no process " + name);
}

TEST(LaunchPlan, OneProcessPerAgentAfterTheWorld) {
  LaunchOptions o;
  o.scenario_path = "paper.yaml";
  const std::vector<PlannedProcess> plan = planLaunch(o, shipped("paper.yaml"), "/bin");
  ASSERT_EQ(plan.size(), 5u);  // the world, the attacker, d1..d3
  EXPECT_EQ(plan[0].name, "world");
  EXPECT_TRUE(plan[0].world);
  EXPECT_EQ(plan[0].argv[0], "/bin/herd_world");
  EXPECT_EQ(plan[1].argv[0], "/bin/herd_attacker");
  EXPECT_FALSE(has(plan[1], "--id")) << "a scenario with one `attacker:` has the fixed id";
  for (int j = 0; j < 3; ++j) {
    const PlannedProcess& d = plan[2 + static_cast<std::size_t>(j)];
    EXPECT_EQ(valueOf(d, "--id"), "d" + std::to_string(j + 1));
    EXPECT_TRUE(d.agent);
  }
  for (const PlannedProcess& p : plan) {
    EXPECT_EQ(valueOf(p, "--join-timeout"), valueOf(plan[0], "--join-timeout")) << p.name << " waits as the world does";
    EXPECT_EQ(valueOf(p, "--domain"), "0");
  }
}

TEST(LaunchPlan, TheWorldWaitsForEveryReaderAndTheStandbyForNothing) {
  LaunchOptions o;
  o.standby = true;
  o.record_path = "run.mcap";
  const std::vector<PlannedProcess> plan = planLaunch(o, shipped("two_attackers.yaml"), "/bin");
  const core::Scenario scenario = shipped("two_attackers.yaml");
  EXPECT_EQ(valueOf(named(plan, "world"), "--wait-readers"), std::to_string(scenario.agentCount() + 2));
  const PlannedProcess& standby = named(plan, "standby");
  EXPECT_TRUE(standby.world);
  EXPECT_TRUE(has(standby, "--standby"));
  EXPECT_FALSE(has(standby, "--wait-readers"));
  EXPECT_EQ(named(plan, "recorder").argv[1], "record");
  EXPECT_EQ(valueOf(named(plan, "a1"), "--id"), "a1") << "listed attackers are started by id";
  // Beside a standby, agents give a silent world the allowance for its takeover.
  for (const PlannedProcess& p : plan) {
    EXPECT_EQ(valueOf(p, "--world-timeout"), p.agent ? "1.5" : "") << p.name;
  }
}

TEST(LaunchPlan, PrintedCommandsAreReliableAndLaunchedOnesBestEffort) {
  LaunchOptions o;
  o.record_path = "run.mcap";
  for (const PlannedProcess& p : planLaunch(o, shipped("paper.yaml"), "/bin")) {
    EXPECT_EQ(valueOf(p, "--reliability"), p.name == "recorder" ? "" : "best-effort") << p.name;
  }
  EXPECT_TRUE(has(planLaunch(o, shipped("paper.yaml"), "/bin")[0], "--no-shm-clean"));
  o.print_only = true;
  for (const PlannedProcess& p : planLaunch(o, shipped("paper.yaml"), "/bin")) {
    EXPECT_FALSE(has(p, "--reliability")) << p.name << ": reliable, the default, for other machines";
    EXPECT_FALSE(has(p, "--no-shm-clean")) << p.name;
  }
  o.reliability_given = true;  // --print --reliability best-effort
  EXPECT_EQ(valueOf(planLaunch(o, shipped("paper.yaml"), "/bin")[0], "--reliability"), "best-effort");
}

TEST(LaunchPlan, EveryProcessLoadsTheKeystore) {
  LaunchOptions o;
  o.security_dir = "/keys";
  o.standby = true;
  for (const PlannedProcess& p : planLaunch(o, shipped("paper.yaml"), "/bin")) {
    EXPECT_EQ(valueOf(p, "--security"), "/keys") << p.name;
  }
}

TEST(LaunchPlan, EveryWorldAndAgentAppendsItsEventsToTheOneFile) {
  LaunchOptions o;
  o.scenario_path = "paper.yaml";
  o.standby = true;
  o.record_path = "run.mcap";
  o.log_json = "events.jsonl";
  const std::vector<PlannedProcess> plan = planLaunch(o, shipped("paper.yaml"), "/bin");
  for (const PlannedProcess& p : plan) {
    EXPECT_EQ(valueOf(p, "--log-json"), p.name == "recorder" ? "" : "events.jsonl") << p.name;
  }
  o.log_json.clear();
  for (const PlannedProcess& p : planLaunch(o, shipped("paper.yaml"), "/bin")) EXPECT_FALSE(has(p, "--log-json"));
}

TEST(LaunchPlan, ACommandLineQuotesWhatTheShellWouldSplit) {
  PlannedProcess p{"world", {"/bin/herd_world", "my scenario.yaml", "--out", "it's", "plain-word_1.0"}, true, false};
  EXPECT_EQ(commandLine(p), "/bin/herd_world 'my scenario.yaml' --out 'it'\\''s' plain-word_1.0");
}

// The real-time knobs go to the worlds (the standby too) and to every agent, never to the recorder.
TEST(LaunchPlan, NiceAndCpusGoToTheWorldsAndTheAgents) {
  LaunchOptions o;
  o.scenario_path = "paper.yaml";
  o.standby = true;
  o.record_path = "run.mcap";
  o.world_nice = -10;
  o.world_cpus = "0";
  o.agent_cpus = "1";
  const std::vector<PlannedProcess> plan = planLaunch(o, shipped("paper.yaml"), "/bin");
  for (const PlannedProcess& p : plan) {
    EXPECT_EQ(valueOf(p, "--nice"), p.world ? "-10" : "") << p.name;
    EXPECT_EQ(valueOf(p, "--cpus"), p.world ? "0" : p.agent ? "1" : "") << p.name;
  }
  EXPECT_FALSE(has(named(plan, "recorder"), "--cpus"));
  LaunchOptions plain;
  plain.scenario_path = "paper.yaml";
  EXPECT_FALSE(has(named(planLaunch(plain, shipped("paper.yaml"), "/bin"), "world"), "--nice"));
}

}  // namespace
}  // namespace herding::agents
