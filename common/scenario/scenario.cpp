#include "common/scenario/scenario.h"

#include <cctype>

namespace herding::core {

std::int64_t Scenario::stepCount() const { return static_cast<std::int64_t>(std::llround(duration / dt)); }

std::string defenderId(int index) { return "d" + std::to_string(index + 1); }
bool looksLikeDefenderId(const std::string& id) {
  return id.size() >= 2 && id[0] == 'd' && id.find_first_not_of("0123456789", 1) == std::string::npos;
}

std::string listedAttackerId(int index) { return "a" + std::to_string(index + 1); }

std::string Scenario::agentId(std::size_t slot) const {
  if (slot < attackers.size()) return attackers[slot].id;
  return defenderId(static_cast<int>(slot - attackers.size()));
}

std::optional<std::size_t> Scenario::slotOf(const std::string& id) const {
  for (std::size_t i = 0; i < attackers.size(); ++i) {
    if (attackers[i].id == id) return i;
  }
  if (id.size() < 2 || id.size() > 7 || id[0] != 'd' || id[1] == '0') return std::nullopt;
  int value = 0;
  for (std::size_t i = 1; i < id.size(); ++i) {
    if (id[i] < '0' || id[i] > '9') return std::nullopt;
    value = value * 10 + (id[i] - '0');
  }
  if (value < 1 || value > defenderCount()) return std::nullopt;
  return attackers.size() + static_cast<std::size_t>(value) - 1;
}

std::vector<int> balancedTeamSizes(int defenders, int attackers) {
  if (attackers <= 0) return {};
  const int low = defenders / attackers;
  if (defenders % attackers == 0) return {low};
  return {low, low + 1};
}

}  // namespace herding::core
