#include "agents/nodes/cli_options.h"

#include <cmath>
#include <cstdlib>

namespace herding::agents {

namespace {

CLI::Validator numberCheck(bool zero_allowed) {
  const std::string wanted = zero_allowed ? "a number >= 0" : "a number > 0";
  return CLI::Validator(
      [zero_allowed, wanted](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool number = !text.empty() && end == text.c_str() + text.size() && std::isfinite(v);
        if (number && (v > 0 || (zero_allowed && v == 0))) return "";
        return "must be " + wanted + ", not '" + text + "'";
      },
      zero_allowed ? "NUMBER >= 0" : "NUMBER > 0");
}

}  // namespace

CLI::Validator positiveNumber() { return numberCheck(false); }
CLI::Validator nonNegativeNumber() { return numberCheck(true); }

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
