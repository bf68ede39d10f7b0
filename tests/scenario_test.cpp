// Whole runs: the paper's scenario and every shipped layout, asserted on their outcome.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <vector>

#include "common/herding/scenario_checks.h"
#include "common/io/run_output.h"
#include "common/sim/embedded_simulator.h"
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
      if (word == "herded=true")
        EXPECT_TRUE(r.herded);
      else if (word == "herded=false")
        EXPECT_FALSE(r.herded);
      else if (word == "breached=true")
        EXPECT_TRUE(r.breached);
      else if (word == "breached=false")
        EXPECT_FALSE(r.breached);
      else if (word == "violated=R_ad")
        EXPECT_GE(r.max_ratio.r_ad, 1.0);
      else if (word == "violated=R_dd")
        EXPECT_GE(r.max_ratio.r_dd, 1.0);
      else if (word == "violated=E_ao")
        EXPECT_GE(r.max_ratio.e_ao, 1.0);
      else if (word == "violated=E_do")
        EXPECT_GE(r.max_ratio.e_do, 1.0);
      else
        ADD_FAILURE() << "unknown expectation " << word;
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

namespace herding::core {
namespace {

// validateScenario rule by rule, for the rules no file of tests/data/invalid/ breaks: one change to
// the paper's scenario breaks one rule, whose key and whole message come back alone.
std::vector<Violation> violationsAfter(const std::function<void(Scenario&)>& change) {
  Scenario s = testing::paperScenario();
  change(s);
  return validateScenario(s);
}

std::string listed(const std::vector<Violation>& violations) {
  std::string text;
  for (const Violation& v : violations) text += "\n  " + v.key + ": " + v.message;
  return text;
}

std::vector<std::string> keysOf(const std::vector<Violation>& violations) {
  std::vector<std::string> keys;
  keys.reserve(violations.size());
  for (const Violation& v : violations) keys.push_back(v.key);
  return keys;
}

struct RuleCase {
  const char* rule;
  std::function<void(Scenario&)> change;
  Violation expected;
};

TEST(ScenarioChecks, ThePapersScenarioBreaksNoRule) {
  EXPECT_TRUE(validateScenario(testing::paperScenario()).empty()) << listed(validateScenario(testing::paperScenario()));
}

TEST(ScenarioChecks, EachRuleReportsItsKeyAndMessage) {
  const std::vector<RuleCase> cases = {
      {"nameIsGiven", [](Scenario& s) { s.name.clear(); }, {"name", "name must not be empty"}},
      {"durationCoversOneStep",
       [](Scenario& s) { s.duration = 0.005; },
       {"duration", "duration (0.005) must be at least dt (0.01)"}},
      {"attackerIdIsPlain",
       [](Scenario& s) { s.attackers[0].id = "a b"; },
       {"attackers[0].id", "attackers[0].id ('a b') must be 1 to 32 letters, digits, '_' or '-'"}},
      {"trapEpsIsBelowRightAngle",
       [](Scenario& s) { s.herding.trap_eps = 2.0; },
       {"herding.trap_eps", "herding.trap_eps (2) must lie in (0, pi/2)"}},
      {"finiteTimeExponentIsBelowOne",
       [](Scenario& s) { s.herding.k_d2 = 1.0; },
       {"herding.k_d2", "herding.k_d2 (1) must lie in (0, 1)"}},
      {"psiRateBoundIsNotNegative",
       [](Scenario& s) { s.herding.psi_prime_rate_max = -1.0; },
       {"herding.psi_prime_rate_max", "herding.psi_prime_rate_max (-1) must not be negative"}},
      {"marginsAreOrdered",
       [](Scenario& s) { s.herding.formation_obstacle_bar_extra = 2.0; },
       {"herding.formation_obstacle_margins",
        "herding.formation_obstacle_margins ([2, 1.5]) must satisfy 0 <= bar < upper"}},
      {"attackerSensesDefenderRepulsion",
       [](Scenario& s) {
         s.obstacles.clear();
         s.attackers[0].sensing_radius = 0.6;
       },
       {"attacker.sensing_radius", "attacker.sensing_radius (0.6) must reach R_d^{a,u} (0.65)"}},
      {"defenderMinimumClearsTwoRadii",
       [](Scenario& s) { s.herding.defender_defender.lower = 0.15; },
       {"herding.defender_defender_triplet",
        "herding.defender_defender_triplet lower (0.15) must be at least 2 * defenders.radius (0.2) "
        "(docs/paper.md E8)"}},
      {"arcGoalsClearDefenderObstacleZones",
       [](Scenario& s) { s.herding.defender_obstacle.upper = 0.35; },
       {"herding.defender_obstacle_margins",
        "herding.defender_obstacle_margins upper (0.35) must be below herding.safe_margin + defenders.radius (0.3) "
        "so that the goals on the arc lie outside the defenders' obstacle zones"}},
      // Alone: the arc's later rules and the obstacle push (Delta_S < 0 here) do not run.
      {"arcMagnitudeIsPositive",
       [](Scenario& s) { s.herding.spread_deg = 250.0; },
       {"herding.spread_deg",
        "herding.spread_deg (250) must be below 240 so that the arc's repulsions add up (Delta_S > 0)"}},
      {"safeAreaIsSeparatedFromProtectedArea",
       [](Scenario& s) {
         s.obstacles.clear();
         s.safe_area.center = Vec2(0.0, 6.0);
       },
       {"safe_area.center", "safe_area and protected_area overlap (centres 6 apart, radii 5 and 2)"}},
      {"attackersStartOutsideProtectedArea",
       [](Scenario& s) { s.attackers[0].position = Vec2(0.5, 0.5); },
       {"attacker.position", "attacker.position starts inside the protected area"}},
      {"obstacleExponentConverges",
       [](Scenario& s) {
         s.obstacles = {Rectangle{Vec2(10.0, 23.0), 20.0, 5.0}};
       },
       {"obstacles[0]", "obstacles[0]: the exponent n of Eq. (superQuadCont2) does not converge"}},
      {"defendersStartOutsideObstacleMinimum",
       [](Scenario& s) { s.defenders.positions[0] = s.obstacles[0].center; },
       {"defenders.positions", "defenders.positions[0] (d1) lies inside obstacles[0]'s minimum distance"}},
  };
  for (const RuleCase& c : cases) {
    const std::vector<Violation> violations = violationsAfter(c.change);
    ASSERT_EQ(violations.size(), 1u) << c.rule << listed(violations);
    EXPECT_EQ(violations[0].key, c.expected.key) << c.rule;
    EXPECT_EQ(violations[0].message, c.expected.message) << c.rule;
  }
}

// A failed sanity rule, a missing attacker, slow defenders: the rules after them do not run.
TEST(ScenarioChecks, EarlyExitsSkipTheLaterRules) {
  const auto sanity = violationsAfter([](Scenario& s) {
    s.dt = 0.0;
    s.defenders.max_speed = 0.5;
  });
  EXPECT_EQ(keysOf(sanity), std::vector<std::string>{"dt"}) << listed(sanity);
  const auto no_attacker = violationsAfter([](Scenario& s) {
    s.attackers.clear();
    s.defenders.radius = -1.0;
  });
  EXPECT_EQ(keysOf(no_attacker), std::vector<std::string>{"attackers"}) << listed(no_attacker);
  const auto slow = violationsAfter([](Scenario& s) {
    s.defenders.max_speed = 0.8;
    s.herding.safe_margin = 0.1;
  });
  EXPECT_EQ(keysOf(slow), std::vector<std::string>{"defenders.max_speed"}) << listed(slow);
}

TEST(ScenarioChecks, ViolationsComeInRuleOrder) {
  const auto sanity = violationsAfter([](Scenario& s) {
    s.herding.k_d2 = 2.0;
    s.defenders.radius = 0.0;
    s.duration = -1.0;
    s.dt = 0.0;
    s.name.clear();
  });
  EXPECT_EQ(keysOf(sanity), (std::vector<std::string>{"name", "dt", "duration", "defenders.radius", "herding.k_d2"}))
      << listed(sanity);
  const auto paper = violationsAfter([](Scenario& s) {
    s.herding.defender_obstacle.upper = 0.35;
    s.herding.defender_defender.lower = 0.15;
  });
  EXPECT_EQ(keysOf(paper),
            (std::vector<std::string>{"herding.defender_defender_triplet", "herding.defender_obstacle_margins"}))
      << listed(paper);
}

}  // namespace
}  // namespace herding::core
