#include "common/protocol/takeover_rule.h"

#include <algorithm>

#include "common/protocol/run_protocol.h"

namespace herding::core {

StandbyDecision decideStandby(const StandbyView& v, double takeover_after, const MiddlewareAllowances& allowances) {
  // While the run is joining there is no run to lose yet, and a primary busy with many joins (and
  // their key exchanges) can be silent for long.
  const double limit = v.joining ? std::max(takeover_after, allowances.joining_takeover_after) : takeover_after;
  if (v.now - v.primary_heard < limit || v.now - v.progress_at < limit) return StandbyDecision::kFollow;
  // Every agent gone too (none matched, or none heard for longer than an intake stall: a killed
  // process stays matched for its lease): nothing to take over.
  if (v.command_writers == 0 || v.now - v.agent_heard >= std::max(allowances.intake_stall, kSilenceLimit)) {
    return StandbyDecision::kLeave;
  }
  // Agents repeat themselves every heartbeat: none heard since the primary went silent means this
  // standby's own intake may stall (a port whose lock the killed primary held).
  if (v.now - v.agent_heard >= 2.0 * kHeartbeatPeriod) return StandbyDecision::kAwaitIntake;
  if (v.now - v.intake_resumed < allowances.burst_settle) return StandbyDecision::kAwaitBurst;
  return StandbyDecision::kTakeOver;
}

bool copyCanGoOn(std::int64_t copy_step, std::int64_t agents_step) { return agents_step <= copy_step + 1; }

}  // namespace herding::core
