#pragma once
// Shared fixtures for the core tests: the paper's scenario and its model.
#include <string>

#include "common/herding/herding_model.h"
#include "common/io/scenario_loader.h"
#include "common/scenario/scenario.h"

namespace herding::testing {

inline std::string sourcePath(const std::string& relative) { return std::string(HERDING_SOURCE_DIR) + "/" + relative; }

inline const core::Scenario& paperScenario() {
  static const core::Scenario scenario = core::loadScenarioFile(sourcePath("scenarios/paper.yaml"));
  return scenario;
}

inline const core::HerdingModel& paperModel() {
  static const core::HerdingModel model = core::buildHerdingModel(paperScenario());
  return model;
}

}  // namespace herding::testing
