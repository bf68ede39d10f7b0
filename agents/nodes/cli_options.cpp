#include "agents/nodes/cli_options.h"

namespace herding::agents {

CLI::Option* addReliabilityOption(CLI::App& app, dds::Reliability& reliability, const std::string& readers,
                                  const std::string& default_name) {
  const std::string reliable = dds::toString(dds::Reliability::kReliable);
  const std::string best_effort = dds::toString(dds::Reliability::kBestEffort);
  const std::string help = "how " + readers + " take a lost sample (default " + default_name +
                           "): reliable (the middleware repairs it; for lossy networks) or best-effort (the "
                           "lockstep's 150 ms re-publish repairs it; faster on one host, needed for 100 agents)";
  auto set = [&reliability](const std::string& name) { reliability = *dds::parseReliability(name); };
  return app.add_option_function<std::string>("--reliability", set, help)
      ->check(CLI::IsMember({reliable, best_effort}));
}

}  // namespace herding::agents
