#pragma once
// Command-line options shared by the executables, so each reads and explains them the same way.
#include <CLI/CLI.hpp>

#include <string>

#include "agents/dds/reliability.h"

namespace herding::agents {

// Checks of a numeric option that say what it takes ("--rate: must be a number > 0, not '-3'"),
// where CLI11's PositiveNumber and NonNegativeNumber print the whole range of a double.
CLI::Validator positiveNumber();
CLI::Validator nonNegativeNumber();

// --reliability reliable|best-effort, into `reliability`; `readers` names what it applies to.
CLI::Option* addReliabilityOption(CLI::App& app, dds::Reliability& reliability, const std::string& readers,
                                  const std::string& default_name);

}  // namespace herding::agents
