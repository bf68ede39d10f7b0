#pragma once
// The command line shared by herd_attacker and herd_defender.
#include <string>

namespace herding::agents {

// Parses, runs the agent and returns its exit code. `fixed_id` is set for the attacker.
int agentMain(int argc, char** argv, const std::string& program, const std::string& fixed_id);

}  // namespace herding::agents
