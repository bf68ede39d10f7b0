#include "common/io/scenario_loader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.h"

namespace herding::core {
namespace {

std::string firstLine(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

std::string allMessages(const ScenarioError& e) {
  std::string text;
  for (const std::string& m : e.messages()) text += m + "\n";
  return text;
}

TEST(ScenarioLoader, ReadsThePaperScenarioWithDefaults) {
  const Scenario& s = testing::paperScenario();
  EXPECT_EQ(s.name, "paper-acc2019");
  EXPECT_EQ(s.stepCount(), 15000);
  ASSERT_EQ(s.obstacles.size(), 6u);
  EXPECT_EQ(s.obstacles[3].center, Vec2(15, 43));
  EXPECT_EQ(s.obstacles[5].width, 4.0);
  EXPECT_EQ(s.defenderCount(), 3);
  EXPECT_EQ(s.defenders.positions[1], Vec2(6, 2));
  EXPECT_EQ(s.herding.formation_radius, 0.55);
  EXPECT_EQ(s.herding.attacker_defender.bar, 0.6);  // docs/paper.md E3
}

TEST(ScenarioLoader, CanonicalYamlRoundTripsExactly) {
  const Scenario& s = testing::paperScenario();
  const std::string text = toYaml(s);
  const Scenario back = parseScenario(text, "round-trip");
  EXPECT_EQ(toYaml(back), text);
  EXPECT_EQ(back.defenders.positions, s.defenders.positions);
  EXPECT_EQ(back.herding.spread_deg, s.herding.spread_deg);
}

// The dynamics and sensing blocks read back to the last bit, and a scenario of ideal agents writes
// neither (so that its canonical text, and every hash of it, stays what it was).
TEST(ScenarioLoader, DynamicsAndSensingRoundTripAndStayOutOfIdealScenarios) {
  EXPECT_EQ(toYaml(testing::paperScenario()).find("\ndynamics:"), std::string::npos);
  EXPECT_EQ(toYaml(testing::paperScenario()).find("\nsensing:"), std::string::npos);
  Scenario s = testing::paperScenario();
  s.defender_dynamics.model = DynamicsModel::kUnicycle;
  s.defender_dynamics.max_turn_rate = 1.25;
  s.defender_dynamics.initial_heading = -0.5;
  s.attacker_dynamics.model = DynamicsModel::kDoubleIntegrator;
  s.attacker_dynamics.max_acceleration = 0.7;
  s.sensing.position_sigma = 0.05;
  s.sensing.delay_steps = 3;
  s.sensing.state_loss = 0.125;
  s.sensing.seed = 18446744073709551615ull;
  const std::string text = toYaml(s);
  const Scenario back = parseScenario(text, "round-trip");
  EXPECT_EQ(toYaml(back), text);
  EXPECT_EQ(back.defender_dynamics.model, DynamicsModel::kUnicycle);
  EXPECT_EQ(back.defender_dynamics.max_turn_rate, 1.25);
  EXPECT_EQ(back.defender_dynamics.offset, 0.05);
  EXPECT_EQ(back.defender_dynamics.initial_heading, -0.5);
  EXPECT_EQ(back.attacker_dynamics.model, DynamicsModel::kDoubleIntegrator);
  EXPECT_EQ(back.attacker_dynamics.max_acceleration, 0.7);
  EXPECT_EQ(back.sensing.delay_steps, 3);
  EXPECT_EQ(back.sensing.state_loss, 0.125);
  EXPECT_EQ(back.sensing.seed, 18446744073709551615ull);
}

// Every file in tests/data/invalid/ starts with `# expect: MESSAGE`; loading it must fail with a
// message containing MESSAGE (file, line, key and numbers).
TEST(ScenarioLoader, RejectsEveryInvalidFileWithItsMessage) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::sourcePath("tests/data/invalid"))) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    const std::string header = firstLine(entry.path());
    ASSERT_EQ(header.rfind("# expect: ", 0), 0u) << entry.path();
    const std::string expected = header.substr(10);
    try {
      loadScenarioFile(entry.path().string());
      ADD_FAILURE() << entry.path() << " was accepted";
    } catch (const ScenarioError& e) {
      const std::string text = allMessages(e);
      EXPECT_NE(text.find(expected), std::string::npos)
          << entry.path() << "\n  expected: " << expected << "\n  got: " << text;
      EXPECT_EQ(text.rfind(entry.path().string(), 0), 0u) << "messages name the file";
    }
  }
  EXPECT_GE(files, 20);
}

TEST(ScenarioLoader, ReportsEveryProblemAtOnceWithLines) {
  const std::string text =
      "name: x\ndt: fast\nduration: 10\nprotected_area: {center: [0, 0], radius: 2}\n"
      "safe_area: {center: [-5, 60], radius: 5}\nattacker: {position: [20, 48], radius: 0.1, "
      "max_speed: 1.0, sensing_radius: 10, colour: red}\n";
  try {
    parseScenario(text, "inline.yaml");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    const std::string all = allMessages(e);
    EXPECT_NE(all.find("inline.yaml:2: dt (fast) must be a number"), std::string::npos) << all;
    EXPECT_NE(all.find("inline.yaml:6: unknown key attacker.colour"), std::string::npos) << all;
    EXPECT_NE(all.find("missing key defenders"), std::string::npos) << all;
  }
}

TEST(ScenarioLoader, MissingFileIsAClearError) {
  try {
    loadScenarioFile("/nonexistent/x.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.messages().at(0), "/nonexistent/x.yaml: cannot open the scenario file");
  }
}

TEST(ScenarioLoader, FormatsNumbersInShortestRoundTripForm) {
  EXPECT_EQ(formatDouble(0.01), "0.01");
  EXPECT_EQ(formatDouble(150.0), "150");
  EXPECT_EQ(formatDouble(0.1 + 0.2), "0.30000000000000004");
}

TEST(ScenarioLoader, ListsIdsCommaSeparated) {
  EXPECT_EQ(commaSeparated({"attacker", "d1", "d2"}), "attacker, d1, d2");
  EXPECT_EQ(commaSeparated({"d3"}), "d3");
  EXPECT_EQ(commaSeparated({}), "");
}

}  // namespace
}  // namespace herding::core
