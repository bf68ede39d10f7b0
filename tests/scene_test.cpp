#include "tools/logger/scene/scene.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/io/scenario_loader.h"
#include "common/sim/embedded_simulator.h"
#include "test_support.h"

namespace herding::logger {
namespace {

using Json = nlohmann::json;

const Json& entityOf(const Json& scene, const std::string& id) {
  for (const Json& e : scene["entities"]) {
    if (e["id"] == id) return e;
  }
  static const Json none;
  ADD_FAILURE() << "no entity " << id;
  return none;
}

// Every agent's sphere and metadata sit exactly at the state's position, stamped with its time.
TEST(Scene, AgentsAreDrawnWhereTheStateHasThem) {
  const core::Scenario s = core::loadScenarioFile(testing::sourcePath("scenarios/two_attackers.yaml"));
  core::EmbeddedSimulator sim(s);
  SceneBuilder builder(s);
  Json last;
  sim.run(1234, [&](const core::WorldState& state) {
    if (state.step % kSceneEverySteps == 0 || state.step == 1234)
      last = Json::parse(builder.update(state));
    else
      builder.observe(state);
  });
  const core::WorldState& state = sim.state();
  const Json& agents = entityOf(last, "agents");
  EXPECT_EQ(agents["frame_id"], "world");
  EXPECT_EQ(agents["timestamp"]["sec"], 12);
  EXPECT_EQ(agents["timestamp"]["nsec"], 340000000);
  ASSERT_EQ(agents["spheres"].size(), state.slotCount());
  for (std::size_t slot = 0; slot < state.slotCount(); ++slot) {
    EXPECT_EQ(agents["spheres"][slot]["pose"]["position"]["x"].get<double>(), state.agent(slot).position.x());
    EXPECT_EQ(agents["spheres"][slot]["pose"]["position"]["y"].get<double>(), state.agent(slot).position.y());
    EXPECT_EQ(agents["metadata"][slot]["key"], s.agentId(slot));
  }
  // Static parts: the four P/S texts and discs, no obstacles in this layout.
  EXPECT_EQ(entityOf(last, "areas")["cylinders"].size(), 2u);
  EXPECT_TRUE(entityOf(last, "obstacles")["cubes"].empty());
  // Trails grow to 50 points of one per 10 steps.
  EXPECT_EQ(entityOf(last, "trails")["lines"][0]["points"].size(), 50u);
}

// Teams by colour: a team's defenders share their colour, the two teams differ.
TEST(Scene, EachTeamHasItsColour) {
  const core::Scenario s = core::loadScenarioFile(testing::sourcePath("scenarios/two_attackers.yaml"));
  core::EmbeddedSimulator sim(s);
  SceneBuilder builder(s);
  Json last;
  sim.run(100, [&](const core::WorldState& state) { last = Json::parse(builder.update(state)); });
  const core::TeamPlan& plan = sim.plan();
  const Json& spheres = entityOf(last, "agents")["spheres"];
  const std::size_t m = s.attackers.size();
  for (std::size_t j = 0; j < plan.attacker_of.size(); ++j) {
    for (std::size_t l = 0; l < plan.attacker_of.size(); ++l) {
      const bool same_team = plan.attacker_of[j] == plan.attacker_of[l];
      EXPECT_EQ(spheres[m + j]["color"] == spheres[m + l]["color"], same_team) << "d" << j + 1 << " d" << l + 1;
    }
  }
}

// Every entity, the static ones (obstacles, P, S) included, is stamped with the state's time: a
// viewer seeking to any one scene shows all of it at that time.
TEST(Scene, EveryEntityIsStampedWithTheStatesTime) {
  const core::Scenario s = core::loadScenarioFile(testing::sourcePath("scenarios/paper.yaml"));
  core::EmbeddedSimulator sim(s);
  SceneBuilder builder(s);
  std::vector<Json> scenes;
  sim.run(250, [&](const core::WorldState& state) {
    if (state.step % 50 == 0)
      scenes.push_back(Json::parse(builder.update(state)));
    else
      builder.observe(state);
  });
  ASSERT_EQ(scenes.size(), 6u);
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    ASSERT_EQ(scenes[k].size(), 2u);
    EXPECT_TRUE(scenes[k]["deletions"].empty());
    std::vector<std::string> ids;
    for (const Json& e : scenes[k]["entities"]) {
      ids.push_back(e["id"]);
      EXPECT_EQ(e["timestamp"]["sec"], k / 2) << e["id"] << " in scene " << k;
      EXPECT_EQ(e["timestamp"]["nsec"], k % 2 == 0 ? 0 : 500000000) << e["id"] << " in scene " << k;
    }
    EXPECT_EQ(ids, (std::vector<std::string>{"obstacles", "areas", "agents", "trails", "goals", "status"}));
    // The static entities are the same every time but for their timestamp.
    Json obstacles = entityOf(scenes[k], "obstacles"), first = entityOf(scenes[0], "obstacles");
    obstacles.erase("timestamp");
    first.erase("timestamp");
    EXPECT_EQ(obstacles, first);
    EXPECT_EQ(entityOf(scenes[k], "obstacles")["cubes"].size(), s.obstacles.size());
  }
}

TEST(Scene, TheSchemaIsFoxglovesSceneUpdate) {
  const Json schema = Json::parse(sceneUpdateJsonSchema());
  EXPECT_EQ(schema["title"], "foxglove.SceneUpdate");
  EXPECT_TRUE(schema["properties"].contains("entities"));
}

}  // namespace
}  // namespace herding::logger
