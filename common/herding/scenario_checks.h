#pragma once
// Whether a scenario is one the paper's guarantees cover: its conditions (Secs. IV-VI, with the
// errata of docs/paper.md) and the sanity rules, on a structurally complete scenario. Here rather
// than beside the scenario's data, because the checks use the controllers' own math.
#include <vector>

#include "common/scenario/scenario.h"

namespace herding::core {

// Every violated rule; empty when the scenario is valid.
std::vector<Violation> validateScenario(const Scenario& scenario);

}  // namespace herding::core
