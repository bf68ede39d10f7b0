#include "common/protocol/participant_renewal.h"

#include "common/io/scenario_loader.h"

namespace herding::core {

std::optional<std::string> ParticipantRenewal::check(const std::vector<std::string>& stuck, bool may_renew) {
  if (stuck.empty() || !may_renew || exhausted()) return std::nullopt;
  ++renewals_;
  return "no handshake with " + commaSeparated(stuck) + " in " + formatDouble(config_.stuck_after) +
         " s (Fast DDS 2.9 leaves one stuck now and then); renewing our participant";
}

}  // namespace herding::core
