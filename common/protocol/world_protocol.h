#pragma once
// The world's side of the run protocol (docs/architecture.md, "Protocol") as a state machine with
// no middleware, threads or clock: events in (a command arrived, a timer fired, a stop was asked),
// actions out (publish this, log that, write the run's files, exit with this code). herd_world
// turns DDS samples into these events and the actions into writes; the protocol simulator of the
// tests drives the same class over a simulated network.
//
// A world holds one copy of the run (common/protocol/world_run_copy.h) and plays one role on it: a primary
// (common/protocol/world_primary.h) or a standby (common/protocol/world_standby.h). A takeover moves the copy to a
// primary; stepping down moves it back to a standby.
#include <cstdint>
#include <functional>
#include <optional>
#include <variant>
#include <vector>

#include "common/protocol/world_primary.h"
#include "common/protocol/world_protocol_types.h"
#include "common/protocol/world_run_copy.h"
#include "common/protocol/world_standby.h"
#include "common/scenario/scenario.h"
#include "common/sim/world.h"

namespace herding::core {

class WorldProtocol {
 public:
  // `on_state` sees every state of the run, from the initial one on (the trajectory); it is called
  // from within the event that made the state.
  WorldProtocol(const Scenario& scenario, const WorldProtocolConfig& config, std::uint64_t run_id,
                std::function<void(const WorldState&)> on_state = {});

  // Events; `now` is a monotonic time in seconds.
  void start(double now);
  void onCommand(const CommandMessage& command, CommandOrigin origin, double now);
  void onTick(double now, const WorldLinkStatus& link);
  void onStop(double now);
  // A scenario or a state on the topic from another world (the adapter drops its own).
  // `outranks_us`: the other writer wins a tie (the adapter compares the writers' ids).
  void onScenario(const ScenarioAnnouncement& announcement, double now);
  void onWorldState(const WorldStateMessage& message, bool outranks_us, double now);

  // The actions since the last call, in order.
  std::vector<WorldAction> takeActions();
  // When onTick is due at the latest.
  double nextTick() const;

  WorldPhase phase() const { return run_.phase; }
  WorldRole role() const {
    return std::holds_alternative<StandbyRole>(role_) ? WorldRole::kStandby : WorldRole::kPrimary;
  }
  std::optional<int> exitCode() const { return run_.exit_code; }
  const WorldState& state() const { return run_.state; }
  RunSummary summary() const { return run_.monitor.summary(); }
  std::uint64_t runId() const { return run_.run_id; }
  // The owner nonce of each slot (0: not joined).
  std::uint64_t ownerOf(std::size_t slot) const { return run_.slots[slot].owner; }

 private:
  // A standby still on the run, not yet at its end.
  StandbyRole* followingStandby();
  void takeOver(double now);
  StandbyRole& stepDown(const std::string& why, double now);

  RunCopy run_;
  std::variant<PrimaryRole, StandbyRole> role_;
};

}  // namespace herding::core
