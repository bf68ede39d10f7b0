#pragma once
// An agent's side of the run protocol (the attacker or one defender) as a state machine with no
// middleware, threads or clock: it takes the scenario and the world states as they arrive, computes
// its own command with the core's brains once per step, and says what to send, log or do next.
// herd_attacker and herd_defender wrap it in DDS; the protocol simulator of the tests drives it
// over a simulated network.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "common/herding/herding_model.h"
#include "common/protocol/middleware_allowances.h"
#include "common/protocol/participant_renewal.h"
#include "common/protocol/protocol_messages.h"
#include "common/protocol/run_events.h"
#include "common/protocol/run_protocol.h"
#include "common/scenario/scenario.h"
#include "common/sim/agent_brains.h"
#include "common/sim/world.h"

namespace herding::core {

struct AgentProtocolConfig {
  std::string id;                    // "attacker" or "d1".."dN"
  std::uint64_t owner = 0;           // this process's nonce: random, never 0
  double join_timeout = 30.0;        // s to wait for a world (and for it to start the run)
  double world_timeout = 0.5;        // s a world silent for kSilenceLimit may take to come back
  bool wait_for_world = false;       // after losing the world, wait for a new one and join it
  double claim_grace = kClaimGrace;  // s our id may stay held by a live process before we give up
  // Secured: make a fresh participant after this long without a world, or with one that has not
  // heard our join (allowances.join_renewal_after, at most allowances.max_join_renewals times).
  std::optional<double> renew_after;
  MiddlewareAllowances allowances = kFastDds29Allowances;
  std::string where;  // where the world was looked for, for messages ("on domain 4")
};

// What the middleware says on each tick.
struct AgentLinkStatus {
  // Secured: how long (s) the world's participant has been discovered (its announcement travels in
  // clear) and not authenticated; 0 while it is undiscovered, once it is authenticated, and
  // unsecured (agents/dds/handshake_watch.h).
  double world_unauthenticated_for = 0.0;
};

namespace agent_action {
struct SendCommand {
  CommandMessage message;
};
struct SendDiagnostics {
  DiagnosticsMessage message;
};
// Something to tell the user, and what it means for machines if it is an event.
struct Log {
  std::string text;
  std::optional<RunEvent> event;
};
// Make a fresh participant: the old one would keep sending to a dead world's locators (its
// shared-memory port among them) and might not reach a new world that reuses them.
struct Reconnect {};
struct Exit {
  int code;
};
}  // namespace agent_action

using AgentAction = std::variant<agent_action::SendCommand, agent_action::SendDiagnostics, agent_action::Log,
                                 agent_action::Reconnect, agent_action::Exit>;

enum class AgentPhase {
  kCreated,
  kAwaitingScenario,  // no world yet (or a new one after the last was lost)
  kInRun,             // joining and then answering one world's run
  kDone,              // Exit given
};

class AgentProtocol {
 public:
  explicit AgentProtocol(AgentProtocolConfig config);

  // Events; `now` is a monotonic time in seconds.
  void start(double now);
  void onScenario(const ScenarioAnnouncement& announcement, double now);
  void onWorldState(const WorldStateMessage& message, double now);
  void onTick(double now, const AgentLinkStatus& link);
  void onStop(double now);

  std::vector<AgentAction> takeActions();
  double nextTick() const;

  AgentPhase phase() const { return phase_; }
  std::optional<int> exitCode() const { return exit_code_; }
  std::uint64_t runId() const { return run_id_; }
  bool holdsId() const { return joined_; }
  // The steps this process computed a command for: how many, and the last one (for the tests'
  // check that no step is computed twice or skipped).
  std::int64_t computedSteps() const { return computed_steps_; }
  std::int64_t lastComputedStep() const { return last_step_; }

 private:
  void log(std::string text);
  void log(RunEvent event, std::string text);
  void send(std::int64_t step, double now);
  void exitWith(int code);
  void worldLost(double now);
  void answer(const WorldStateMessage& message, double now);

  AgentProtocolConfig config_;
  AgentPhase phase_ = AgentPhase::kCreated;
  std::optional<int> exit_code_;
  std::vector<AgentAction> actions_;

  double awaiting_since_ = 0.0;                 // kAwaitingScenario: since when
  double participant_since_ = 0.0;              // for renew_after
  bool slot_unclaimed_ = false;                 // the world's last state gives our slot to nobody yet
  ParticipantRenewal join_renewal_;             // for a world that has not heard our join (a stuck handshake)
  ParticipantRenewal world_handshake_renewal_;  // for a world discovered and not authenticated
  std::uint64_t run_id_ = 0;
  std::uint64_t lost_run_id_ = 0;  // a world we lost: its scenario is not joined again

  std::unique_ptr<Scenario> scenario_;
  std::unique_ptr<HerdingModel> model_;
  std::unique_ptr<AttackerBrain> attacker_;
  std::unique_ptr<DefenderBrain> defender_;
  std::size_t slot_ = 0;
  WorldState state_;

  bool joined_ = false;         // the latest state shows our nonce as the owner of our id
  bool world_running_ = false;  // a running (or final) state of this run came
  bool world_gone_logged_ = false;
  std::optional<double> held_since_;  // our id seen held by another live process since
  double last_world_heard_ = 0.0;
  double last_sent_ = 0.0;
  double last_tick_ = 0.0;
  std::int64_t last_step_ = -1;  // the newest step answered
  Vec2 last_command_{0.0, 0.0};
  std::int64_t computed_steps_ = 0;
  int rejected_states_ = 0;
};

}  // namespace herding::core
