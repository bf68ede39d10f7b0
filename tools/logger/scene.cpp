// STUB (see scene.h): a valid, empty SceneUpdate until the lead's scene.cpp is merged over it.
#include "tools/logger/scene.h"

namespace herding::logger {

const std::string& sceneUpdateJsonSchema() {
  static const std::string schema =
      R"({"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array"},"entities":{"type":"array"}}})";
  return schema;
}

SceneBuilder::SceneBuilder(const core::Scenario&) {}
void SceneBuilder::addDiagnostics(const core::DiagnosticsMessage&) {}
void SceneBuilder::observe(const core::WorldState&) {}
std::string SceneBuilder::update(const core::WorldState&) { return R"({"deletions":[],"entities":[]})"; }

}  // namespace herding::logger
