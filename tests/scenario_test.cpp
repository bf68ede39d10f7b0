// Whole runs: the paper's scenario and every shipped layout, asserted on their outcome.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/sim/embedded_simulator.h"
#include "common/io/run_output.h"
#include "test_support.h"

namespace herding::core {
namespace {

RunSummary runToEnd(const Scenario& s) {
  EmbeddedSimulator sim(s);
  sim.run(s.stepCount());
  return sim.summary();
}

TEST(PaperScenario, HerdsTheAttackerSafelyAsInSectionVII) {
  const RunSummary r = runToEnd(testing::paperScenario());
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(r.herded);
  EXPECT_FALSE(r.breached);
  ASSERT_TRUE(r.t_safe.has_value());
  EXPECT_NEAR(*r.t_safe, 74.1, 10.0);  // the reference run of docs/paper.md
  EXPECT_LT(r.max_ratio.e_ao, 1.0);
  EXPECT_LT(r.max_ratio.e_do, 1.0);
  EXPECT_LT(r.max_ratio.r_dd, 1.0);
  EXPECT_LT(r.max_ratio.r_ad, 1.0);
  EXPECT_LE(r.max_defender_speed_ratio, 1.0);
  // The reference maxima of docs/paper.md: E_ao 0.26, E_do 0.54, R_dd 0.58, R_ad 0.55, speed 2.5/3.
  EXPECT_NEAR(r.max_ratio.e_ao, 0.26, 0.03);
  EXPECT_NEAR(r.max_ratio.e_do, 0.54, 0.03);
  EXPECT_NEAR(r.max_ratio.r_dd, 0.58, 0.03);
  EXPECT_NEAR(r.max_ratio.r_ad, 0.55, 0.03);
  EXPECT_EQ(r.steps, 15000);
}

// Theorem 3 in closed loop: once formed, every defender sits on its goal and tracks it.
TEST(PaperScenario, DefendersConvergeToTheirArcSlots) {
  const Scenario& s = testing::paperScenario();
  const HerdingModel model = buildHerdingModel(s);
  AgentTeam team(s, model);
  WorldState state = initialState(s);
  StepCommands commands;
  double worst_error_late = 0.0;
  for (std::int64_t k = 0; k < s.stepCount(); ++k) {
    team.computeCommands(state, commands);
    if (state.time >= 45.0) {  // d3 resolves a conflict with d2 at 41.6 s
      for (std::size_t j = 0; j < state.defenders.size(); ++j) {
        const DefenderCommand& c = team.defenderCommands()[j];
        worst_error_late = std::max(worst_error_late, (state.defenders[j].position - c.goal).norm());
        EXPECT_EQ(c.mode, DefenderMode::kTrack) << "t = " << state.time;
      }
    }
    advanceWorld(state, commands, s);
  }
  EXPECT_LT(worst_error_late, 0.01);
}

TEST(PaperScenario, RunsAreDeterministic) {
  const Scenario& s = testing::paperScenario();
  EmbeddedSimulator a(s), b(s);
  a.run(3000);
  b.run(3000);
  EXPECT_EQ(a.state().attackers[0].position, b.state().attackers[0].position);
  EXPECT_EQ(a.state().defenders[2].position, b.state().defenders[2].position);
}

// Each shipped layout's comment says `# expect: success` or
// `# expect: failure herded=B breached=B violated=R_ad[,..]`; the run must agree.
TEST(ShippedScenarios, BehaveAsTheirCommentsSay) {
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::sourcePath("scenarios"))) {
    if (entry.path().extension() != ".yaml") continue;
    std::ifstream in(entry.path());
    std::string line, expect;
    while (std::getline(in, line)) {
      if (line.rfind("# expect: ", 0) == 0) expect = line.substr(10);
    }
    ASSERT_FALSE(expect.empty()) << entry.path() << " has no `# expect:` line";
    const RunSummary r = runToEnd(loadScenarioFile(entry.path().string()));
    SCOPED_TRACE(entry.path().string() + ": " + summaryLine(r));
    ++checked;
    if (expect == "success") {
      EXPECT_TRUE(r.success);
      continue;
    }
    EXPECT_FALSE(r.success);
    std::istringstream words(expect);
    std::string word;
    words >> word;
    ASSERT_EQ(word, "failure");
    while (words >> word) {
      if (word == "herded=true") EXPECT_TRUE(r.herded);
      else if (word == "herded=false") EXPECT_FALSE(r.herded);
      else if (word == "breached=true") EXPECT_TRUE(r.breached);
      else if (word == "breached=false") EXPECT_FALSE(r.breached);
      else if (word == "violated=R_ad") EXPECT_GE(r.max_ratio.r_ad, 1.0);
      else if (word == "violated=R_dd") EXPECT_GE(r.max_ratio.r_dd, 1.0);
      else if (word == "violated=E_ao") EXPECT_GE(r.max_ratio.e_ao, 1.0);
      else if (word == "violated=E_do") EXPECT_GE(r.max_ratio.e_do, 1.0);
      else ADD_FAILURE() << "unknown expectation " << word;
    }
  }
  EXPECT_GE(checked, 6);
}

}  // namespace
}  // namespace herding::core

namespace herding::core {
namespace {

// Issue "beyond the paper": the shipped layouts on which the paper's controller fails (G6, G8)
// succeed with herding.approach: safe, and the paper's own scenario still does.
TEST(SafeApproach, SucceedsWhereThePapersControllerFails) {
  for (const char* name : {"from_east.yaml", "behind_protected.yaml", "paper.yaml"}) {
    Scenario s = loadScenarioFile(testing::sourcePath(std::string("scenarios/") + name));
    s.herding.approach = Approach::kSafe;
    const RunSummary r = runToEnd(s);
    EXPECT_TRUE(r.success) << name << ": " << summaryLine(r);
    EXPECT_FALSE(r.breached) << name;
  }
}

}  // namespace
}  // namespace herding::core
