#pragma once
// When a node makes a fresh DDS participant because a secured handshake looks stuck: one rule for
// every node that renews (an agent whose world has not heard its join, a standby world and a
// recorder before they read the run, herd_logger serve at any time). Fast DDS 2.9 leaves a pair
// half-authenticated now and then, and only a new participant (a new GUID, so new handshakes)
// recovers (docs/security.md). Pure: the node says whom it sees stuck; the unit counts, limits and
// words the renewal.
#include <optional>
#include <string>
#include <vector>

#include "common/protocol/middleware_allowances.h"

namespace herding::core {

class ParticipantRenewal {
 public:
  struct Config {
    // A peer whose handshake has not completed this long after it appeared is stuck; the node
    // reports it only then (agents/dds/handshake_watch.h, or an agent's own timer).
    double stuck_after = kFastDds29Allowances.handshake_stuck_after;
    int max_renewals = -1;  // at most this many renewals; -1: no limit
  };

  ParticipantRenewal() : ParticipantRenewal(Config{}) {}
  explicit ParticipantRenewal(Config config) : config_(config) {}

  // `stuck`: whom the node sees stuck (roster ids, or "the world"); `may_renew`: a renewal now loses
  // nothing the node needs (a reader of the run's states may not: it would drop every agent's
  // volatile commands while the new handshakes run). Returns why to renew now, once per renewal
  // (the node renews before it asks again), or nothing.
  std::optional<std::string> check(const std::vector<std::string>& stuck, bool may_renew = true);

  int renewals() const { return renewals_; }
  bool exhausted() const { return config_.max_renewals >= 0 && renewals_ >= config_.max_renewals; }
  const Config& config() const { return config_; }

 private:
  Config config_;
  int renewals_ = 0;
};

}  // namespace herding::core
