#include "tools/logger/scene/scene.h"

#include <gtest/gtest.h>
#include <cmath>
#include <cstdio>
#include <map>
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

std::map<std::string, std::string> metadataOf(const Json& entity) {
  std::map<std::string, std::string> m;
  for (const Json& kv : entity["metadata"]) m[kv["key"]] = kv["value"];
  return m;
}

// Spare defenders (late_attacker.yaml: a2 is not sensed yet, so three wait) are grey, a colour no
// attacker and no team has; the status names every defender's team as the defenders' plan has it.
TEST(Scene, SpareDefendersAreGreyAndEveryDefenderNamesItsTeam) {
  const core::Scenario s = core::loadScenarioFile(testing::sourcePath("scenarios/late_attacker.yaml"));
  core::EmbeddedSimulator sim(s);
  SceneBuilder builder(s);
  Json last;
  sim.run(100, [&](const core::WorldState& state) { last = Json::parse(builder.update(state)); });
  const core::TeamPlan& plan = sim.plan();
  const std::size_t m = s.attackers.size();
  const Json& spheres = entityOf(last, "agents")["spheres"];
  const std::map<std::string, std::string> status = metadataOf(entityOf(last, "status"));
  int spares = 0;
  for (std::size_t j = 0; j < plan.attacker_of.size(); ++j) {
    const std::string id = s.agentId(m + j);
    const int a = plan.attacker_of[j];
    EXPECT_EQ(status.at("team " + id), a < 0 ? "spare" : s.agentId(static_cast<std::size_t>(a))) << id;
    const Json& c = spheres[m + j]["color"];
    const bool grey = c["r"] == c["g"] && c["g"] == c["b"];
    EXPECT_EQ(grey, a < 0) << id << " " << c;
    spares += a < 0 ? 1 : 0;
  }
  EXPECT_EQ(spares, 3);
  for (std::size_t i = 0; i < m; ++i) {
    const Json& c = spheres[i]["color"];
    EXPECT_FALSE(c["r"] == c["g"] && c["g"] == c["b"]) << s.agentId(i);
  }
}

// The extent a viewer fits to holds every obstacle (with its outline), P, S and every start.
TEST(Scene, TheExtentHoldsTheObstaclesTheAreasAndEveryStart) {
  struct Case {
    const char* file;
    bool far_defender;  // d1 starts beyond P, S and the obstacles
  };
  for (const Case& c : {Case{"scenarios/paper.yaml", false}, Case{"scenarios/two_attackers_obstacles.yaml", false},
                        Case{"scenarios/paper.yaml", true}}) {
    const std::string file = std::string(c.file) + (c.far_defender ? " (d1 far)" : "");
    core::Scenario s = core::loadScenarioFile(testing::sourcePath(c.file));
    if (c.far_defender) s.defenders.positions[0] = core::Vec2(-40.0, -30.0);
    core::EmbeddedSimulator sim(s);
    SceneBuilder builder(s);
    const Json scene = Json::parse(builder.update(sim.state()));
    double x0, y0, x1, y1;
    ASSERT_EQ(
        std::sscanf(metadataOf(entityOf(scene, "areas")).at("extent").c_str(), "%lf,%lf,%lf,%lf", &x0, &y0, &x1, &y1),
        4)
        << file;
    // The tight box round the obstacles (their outlines enclose them), P, S and every start.
    double b0 = 1e9, c0 = 1e9, b1 = -1e9, c1 = -1e9;
    const auto add = [&](double x, double y, double r) {
      b0 = std::min(b0, x - r), c0 = std::min(c0, y - r), b1 = std::max(b1, x + r), c1 = std::max(c1, y + r);
    };
    for (const Json& outline : entityOf(scene, "obstacles")["lines"]) {
      for (const Json& p : outline["points"]) add(p["x"], p["y"], 0.0);
    }
    for (const core::Rectangle& o : s.obstacles) {
      for (const double sx : {-0.5, 0.5}) {
        for (const double sy : {-0.5, 0.5}) {
          EXPECT_TRUE(o.center.x() + sx * o.width >= x0 && o.center.x() + sx * o.width <= x1 &&
                      o.center.y() + sy * o.height >= y0 && o.center.y() + sy * o.height <= y1)
              << file;
        }
      }
    }
    for (const core::Circle& area : {s.protected_area, s.safe_area}) add(area.center.x(), area.center.y(), area.radius);
    for (std::size_t slot = 0; slot < s.agentCount(); ++slot) {
      add(sim.state().agent(slot).position.x(), sim.state().agent(slot).position.y(), 0.0);
    }
    EXPECT_NEAR(x0, b0, 2e-3) << file;  // the outline's points are drawn to the millimetre
    EXPECT_NEAR(y0, c0, 2e-3) << file;
    EXPECT_NEAR(x1, b1, 2e-3) << file;
    EXPECT_NEAR(y1, c1, 2e-3) << file;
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
    EXPECT_EQ(ids, (std::vector<std::string>{"obstacles", "areas", "agents", "trails", "goals", "groups", "status"}));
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
