#pragma once
// What the run protocol allows for the middleware under it, in one place: every number here exists
// because of how Fast DDS 2.9 (Debian's 2.9.1) was measured to misbehave, not because the protocol
// needs it. Each field names the fault it covers and its measured size (docs/reliability.md,
// "Middleware faults"). The protocol simulator injects each fault at that size and sweeps the seeds
// twice: with kFastDds29Allowances over a link with those faults, and with kNoAllowances over a
// well-behaved link; every property holds in both (tests/protocol_sim_test.cpp).
//
// The protocol's own timing (heartbeat, silence limit, takeover delay, the grace for answers that
// overtake each other, a node's own descheduling) is in common/protocol/run_protocol.h.
#include <limits>

namespace herding::core {

struct MiddlewareAllowances {
  // Hearing no live agent at all for two heartbeats counts as the node's own intake stall, for at
  // most this long per episode. Fault: a process killed inside a write into a shared-memory port
  // holds the port's lock; every writer into it waits for the port health check (1 s; measured
  // 1,008 ms of silence at a world, 853-858 ms at the agents). Worlds are UDP-only since, but a
  // standby's or a recorder's peers may still hold such a lock.
  double intake_stall = 2.0;
  // After its intake resumes from such a stall, a standby waits this long before it takes over:
  // what waited comes in a burst, 1 ms apart, and the primary's last state may be in it (a takeover
  // on the burst's first answers lost d1-d3 on the real system).
  double burst_settle = 0.05;
  // A state from the world this one took over from, at the very step it took over at, arriving
  // within this long of the takeover, was sent before the takeover: no tie to step down for (the
  // dead primary's last state came late when it had held this world's port).
  double late_state = 0.4;
  // While the run is still joining, a standby gives its primary at least this long: 100 agents
  // joining on 2 cores, with secured key exchanges, kept a primary silent to its standby for over
  // 2 s (the two took the run from each other in turn).
  double joining_takeover_after = 10.0;
  // The agents' --world-timeout beside a standby (herd_launch --standby): a primary killed while it
  // held the lock of the standby's port leaves the standby deaf for about 1 s before its takeover
  // can begin (0.8-1.0 s measured); 0.75 s + 0.5 s is too short for that, 0.75 s + 1.5 s is not.
  double standby_world_timeout = 1.5;
  // A secured peer discovered this long ago and not authenticated is stuck: Fast DDS 2.9 leaves one
  // pair half-authenticated now and then (2 of 6 secured recordings, 3 of 5 secured launches); a
  // secured join takes 0.4-3.1 s here. A late reader (a standby, a recorder, serve) renews its
  // participant then, before it reads the run.
  double handshake_stuck_after = 5.0;
  // A secured agent that has discovered the world's participant (its announcement travels in
  // clear) and not authenticated it this long renews its participant, at most max_join_renewals
  // times per wait for a world (its own count). Fault: Fast DDS 2.9.1's SecurityManager race (PR 3362) leaves
  // both sides of a pair unauthenticated for good; only a new GUID recovers. Healthy pairs
  // authenticate in 0.4 s median, 3.2 s at the 99th percentile here; 3 s gave no false renewal in
  // 20 secured launches, 2 s made a third of the renewals false (docs/security.md).
  double world_handshake_stuck_after = 3.0;
  // A secured agent that hears a world which has not heard its join renews its participant after
  // this long, at most max_join_renewals times (a slow join, not a stuck one, must not become a
  // renewal storm: 100 unsecured agents on 2 cores).
  double join_renewal_after = 10.0;
  int max_join_renewals = 2;
};

// As measured on Debian's Fast DDS 2.9.1 (docs/reliability.md).
inline constexpr MiddlewareAllowances kFastDds29Allowances{};

// For a middleware that never stalls a port, never leaves a handshake half done and delivers
// nothing late: no allowance at all (what the simulator's well-behaved link runs with); a stuck
// handshake is never presumed, so nothing is ever renewed.
inline constexpr MiddlewareAllowances kNoAllowances{0.0,
                                                    0.0,
                                                    0.0,
                                                    0.0,
                                                    0.0,
                                                    std::numeric_limits<double>::infinity(),
                                                    std::numeric_limits<double>::infinity(),
                                                    std::numeric_limits<double>::infinity(),
                                                    0};

}  // namespace herding::core
