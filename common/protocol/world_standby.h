#pragma once
// The standby world: it writes nothing. Awaiting: no primary of its scenario heard yet (what comes
// before the primary's scenario is kept, then replayed in order). Following: its copy goes where
// the run shows it went, from the primary's states or, between them, from the agents' answers
// (lockstep); when the primary falls silent (common/protocol/takeover_rule.h) the caller makes it a primary.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include "common/protocol/world_protocol_types.h"
#include "common/protocol/world_run_copy.h"

namespace herding::core {

class StandbyRole {
 public:
  // What came before the primary's scenario told the run id (the topics are independent: states
  // and answers can come first); replayed once it is known.
  struct EarlySamples {
    std::vector<std::pair<WorldStateMessage, double>> states;
    std::vector<std::pair<CommandMessage, double>> commands;
  };
  static constexpr std::size_t kEarlySamples = 256;

  // A standby from the start, awaiting its primary.
  StandbyRole() = default;
  // A primary that stepped down: it follows the run at once.
  static StandbyRole following(RunCopy& run, double now);

  bool awaiting() const { return std::holds_alternative<EarlySamples>(state_); }
  void start(RunCopy& run, double now);
  // A sample before the run id is known; false once it is (the caller goes on with it).
  bool keepEarly(const RunCopy& run, const CommandMessage& command, double now);
  bool keepEarly(const WorldStateMessage& message, double now);
  // The primary's scenario: the samples to replay once it is this standby's (nullopt otherwise).
  std::optional<EarlySamples> onScenario(RunCopy& run, const ScenarioAnnouncement& announcement, double now);
  // A command of this run, already kept in the copy; `progressed`: it showed the run went further.
  void onCommand(RunCopy& run, std::size_t slot, const CommandMessage& command, bool progressed, double now);
  void onWorldState(RunCopy& run, const WorldStateMessage& message, double now);
  // Up to `step` (the run showed it got there); `force`: without waiting for a missing answer.
  void followTo(RunCopy& run, std::int64_t step, double now, bool force = false);
  enum class Tick { kFollows, kTakesOver };
  Tick onTick(RunCopy& run, double now, const WorldLinkStatus& link);
  double nextTick(const RunCopy& run) const;

 private:
  struct Following {
    double progress_at = 0.0;        // a new primary state, or an answer to a newer step, arrived
    std::int64_t primary_step = -1;  // the newest step of the primary's states
    std::map<std::int64_t, WorldStateMessage> primary_states;  // received, ahead of this copy
    std::optional<std::pair<std::int64_t, double>> waiting;    // for a missing answer to this step, since
  };

  Following& follow() { return std::get<Following>(state_); }
  const Following& follow() const { return std::get<Following>(state_); }
  void startFollowing(RunCopy& run, const WorldStateMessage& first, double now);
  bool followStep(RunCopy& run, double now, bool force);
  bool followFromAnswers(RunCopy& run, double now, bool force);
  bool skipToPrimaryState(RunCopy& run, double now, bool force);
  void adoptStep(RunCopy& run, const WorldStateMessage& next);
  void adoptSameStep(RunCopy& run, const WorldStateMessage& message);
  void leave(RunCopy& run);

  std::variant<EarlySamples, Following> state_;
};

}  // namespace herding::core
