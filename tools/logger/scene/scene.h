#pragma once
// The run as a foxglove.SceneUpdate (JSON, Foxglove's published schema): what a recording's scene
// channel and the live viewer show. Obstacles with their inflated outlines O^m, P and S, every agent
// (attacker i and its team in colour group i as in plot.py, spare defenders grey), short trails,
// each defender's goal on the arc when diagnostics come, in frame "world" at the run's simulated
// time. For viewers, metadata: "extent" on the areas (what to keep in view), "team dK" on the status
// (dK's attacker, or "spare") and "run_id". Pure: no DDS here.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/herding/herding_model.h"
#include "common/protocol/protocol_messages.h"
#include "common/scenario/scenario.h"
#include "common/sim/safety_metrics.h"
#include "common/sim/team_assignment.h"
#include "common/sim/world.h"

namespace herding::logger {

inline constexpr const char* kSceneTopic = "/scene";
inline constexpr const char* kSceneSchemaName = "foxglove.SceneUpdate";
// One scene per this many steps in recordings (10 Hz of simulated time at dt = 0.01 s).
inline constexpr std::int64_t kSceneEverySteps = 10;

// The JSON schema of foxglove.SceneUpdate exactly as Foxglove publishes it (@foxglove/schemas,
// MIT; tools/logger/scene/foxglove_scene_update.schema.json, checked against the npm package by
// tests/logger_test.sh).
const std::string& sceneUpdateJsonSchema();

class SceneBuilder {
 public:
  // `run_id`: the run's id on the wire, in the status as "run_id" (0: not known, left out), so a
  // viewer can tell a new run's scene from the last one's.
  explicit SceneBuilder(const core::Scenario& scenario, std::uint64_t run_id = 0);

  // The latest goal r_gj of a defender (herding/diagnostics), drawn on its arc.
  void addDiagnostics(const core::DiagnosticsMessage& d);
  // The run's phase, shown in the status text ("joining", "running", "finished").
  void setPhase(const std::string& phase) { phase_ = phase; }
  // Takes a state into the trails, the teams and the running ratios without drawing it. Feed
  // every state in order (update() does too): the teams are the defenders' own (TeamCoordinator).
  void observe(const core::WorldState& state);
  // observe(state), then the whole scene of that state as SceneUpdate JSON: every entity each time
  // (a viewer that seeks shows the full scene from any one message).
  std::string update(const core::WorldState& state);

 private:
  core::Scenario scenario_;
  core::HerdingModel model_;
  core::TeamCoordinator teams_;
  core::DefenderObservation observation_;
  std::vector<std::vector<core::Vec2>> trails_;  // per slot, the last kTrailPoints positions
  std::map<std::string, core::Vec2> goals_;
  std::optional<std::int64_t> last_step_;
  core::SafetyRatios now_, worst_;
  std::string phase_ = "running";
  std::uint64_t run_id_;
  // Obstacles, outlines, P, S: the same JSON every time but for the timestamp, which is first.
  std::vector<std::string> static_entities_after_timestamp_;
};

}  // namespace herding::logger
