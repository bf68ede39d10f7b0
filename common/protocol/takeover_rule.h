#pragma once
// When a standby world takes the run over, leaves, or goes on following: the rule alone, as a pure
// function of what the standby has heard and when (docs/architecture.md, "A standby world").
// WorldProtocol feeds it on every tick of a standby; tests/takeover_rule_test.cpp checks each case.
#include <cstdint>

#include "common/protocol/middleware_allowances.h"

namespace herding::core {

struct StandbyView {
  double now = 0.0;
  bool joining = false;          // the run has not started (as far as this standby knows)
  double primary_heard = 0.0;    // the primary's newest state (or scenario) arrived
  double progress_at = 0.0;      // a new primary state, or an answer to a newer step, arrived
  double agent_heard = 0.0;      // the newest command of this run from any agent arrived
  double intake_resumed = -1.0;  // the standby heard something again after hearing nothing for long
  int command_writers = 0;       // matched with the standby's command reader
};

enum class StandbyDecision {
  kFollow,       // the run goes on: keep following
  kLeave,        // the primary's silence and every agent's: the run ended (or everyone died)
  kAwaitIntake,  // no agent heard either, not yet for long: maybe this standby's own intake stalls
  kAwaitBurst,   // the intake just resumed: let what waited in it come in first
  kTakeOver,
};

// `takeover_after`: herd_world --takeover-after (s of the primary's silence and of no progress).
StandbyDecision decideStandby(const StandbyView& view, double takeover_after, const MiddlewareAllowances& allowances);

// After a takeover's forced catch-up from the answers: the copy can go on only if the agents did
// not answer a step past its next one (lockstep), for a world behind them is one they ignore and
// step down for (the primary's rule for a world ahead). Such a copy lacks steps no answer still
// held can give back: a standby whose state reader matched after the primary had gone ahead.
bool copyCanGoOn(std::int64_t copy_step, std::int64_t agents_step);

}  // namespace herding::core
