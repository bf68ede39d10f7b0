#pragma once
// The one place scenarios are read: YAML text to a validated Scenario, or every reason why not.
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/scenario/scenario.h"

namespace herding::core {

// Thrown with every problem found; each message reads `FILE:LINE: KEY (VALUE) what is wrong`.
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(std::vector<std::string> messages);
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
};

// Reads, checks keys and types, and validates (validateScenario). `origin` names the source in
// messages (the file's path).
Scenario parseScenario(const std::string& yaml_text, const std::string& origin);
Scenario loadScenarioFile(const std::string& path);

// For command-line tools: loads into `out`, or writes every message to `errors`, one per line,
// and returns false (the tool then exits 2).
bool loadScenarioOrReport(const std::string& path, Scenario& out, std::ostream& errors);

// The canonical YAML text of a scenario: every key, herding defaults written out. Parsing it gives
// back the same scenario to the last bit (numbers are written in shortest round-trip form).
std::string toYaml(const Scenario& scenario);

// The shortest decimal text that reads back as exactly `value`.
std::string formatDouble(double value);

// "a, b, c" (empty for none): ids in messages.
std::string commaSeparated(const std::vector<std::string>& items);

}  // namespace herding::core
