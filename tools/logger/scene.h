#pragma once
// STUB of the live-viewer branch: the interface of the lead's scene.{h,cpp} (issue 17, item 1),
// with a minimal body so serve builds and runs; the real file replaces both files whole.
#include <string>

#include "common/protocol_messages.h"
#include "common/scenario.h"
#include "common/world.h"

namespace herding::logger {

inline constexpr const char* kSceneTopic = "/scene";  // MCAP/Foxglove channel topic
inline constexpr const char* kSceneSchemaName = "foxglove.SceneUpdate";
const std::string& sceneUpdateJsonSchema();  // Foxglove's published JSON schema text

class SceneBuilder {
 public:
  explicit SceneBuilder(const core::Scenario& scenario);   // obstacles, P, S from the scenario
  void addDiagnostics(const core::DiagnosticsMessage& d);  // goals on the arc, latest per defender
  // As in the lead's scene.h on main: the status text's phase, and a state taken into the trails and
  // teams without drawing it (every state in order).
  void setPhase(const std::string& phase) { phase_ = phase; }
  void observe(const core::WorldState& state);
  // The SceneUpdate JSON for one world state (timestamps = simulated time, frame "world"). Keeps trails.
  std::string update(const core::WorldState& state);

 private:
  std::string phase_ = "running";
};

}  // namespace herding::logger
