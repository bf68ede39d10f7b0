#include "common/protocol/state_read_gate.h"

#include "common/io/scenario_loader.h"

namespace herding::core {

StateReadGate::Action StateReadGate::next(const Seen& seen, Clock::time_point now) {
  if (states_read_) return Action::kWait;
  if (seen.agents && seen.command_writers >= *seen.agents) {
    states_read_ = true;
    return Action::kReadStates;
  }
  if (std::optional<std::string> why = renewal_.check(seen.stuck_peers)) {
    renewal_reason_ = *why + " before reading the run";
    if (seen.agents) scenario_at_ = now;  // the new participant gets the whole wait
    return Action::kRenew;
  }
  if (!seen.agents) return Action::kWait;  // no scenario yet: nothing to count writers against
  if (!scenario_at_) scenario_at_ = now;
  if (now - *scenario_at_ < config_.writer_wait) return Action::kWait;
  states_read_ = true;
  shortfall_ = std::to_string(seen.command_writers) + " of " + std::to_string(*seen.agents) +
               " command writers matched after " +
               formatDouble(std::chrono::duration<double>(config_.writer_wait).count()) + " s";
  if (!seen.stuck_peers.empty()) {
    shortfall_ += "; no handshake with " + commaSeparated(seen.stuck_peers) + " after " +
                  std::to_string(renewal_.renewals()) + " renewals";
  }
  return Action::kReadStates;
}

}  // namespace herding::core
