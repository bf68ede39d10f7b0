#pragma once
// What every node of a distributed run agrees on: the clock modes, the exit codes and the timing
// of the run protocol (docs/architecture.md, "Protocol"). One source for each number.
namespace herding::core {

enum class ClockMode {
  kLockstep,  // state k+1 only once every live agent answered state k: the same run as herd_sim
  kRealtime,  // one state per period of wall-clock time; the latest command of each agent applies
};

// Exit codes of herd_sim and herd_world.
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitNotSuccess = 1;
inline constexpr int kExitBadInput = 2;       // also: agents that never joined
inline constexpr int kExitAgentsSilent = 3;   // a live agent stopped answering in lockstep
inline constexpr int kExitInterrupted = 130;  // SIGINT/SIGTERM

// Exit codes of herd_attacker and herd_defender.
inline constexpr int kAgentExitDone = 0;      // the run ended
inline constexpr int kAgentExitBadInput = 2;  // unknown or duplicate id, invalid scenario
inline constexpr int kAgentExitNoWorld = 3;   // no world appeared, or it vanished
inline constexpr int kAgentExitInterrupted = 130;

// Every node sends at least this often while it runs: the world publishes (or re-publishes) its
// state, an agent answers or repeats its last command (its join request until it holds its id).
inline constexpr double kHeartbeatPeriod = 0.15;
// Silence after which a peer is taken for gone: the world's default --agent-timeout, and the
// first part of an agent's limit for the world (then --world-timeout more).
inline constexpr double kSilenceLimit = 0.75;
// How often the world says FINISHED again while agents are still there, and for how long at most.
inline constexpr double kEndRepeatPeriod = 0.1;
inline constexpr double kEndWaitLimit = 2.0;
// A node that was not itself running for longer than this (descheduled, stopped, blocked) does not
// count that time as its peers' silence: their samples were waiting for it.
inline constexpr double kOwnStallAllowance = 0.1;
// A standby world takes the run over when, for this long, neither the primary's states nor any
// sign that the run goes on (an agent answering a newer step) reached it: two heartbeats and a
// half, well under the 1.25 s after which agents take the world for gone (herd_world
// --takeover-after). While the run is still joining the primary gets longer
// (MiddlewareAllowances::joining_takeover_after).
inline constexpr double kTakeoverAfter = 0.4;
// A standby following the run from the agents' answers (the primary's states do not reach it)
// waits this long for a live agent's missing answer before it takes it for lost, as the
// primary did: an answer can come after another agent's answer to the next step.
inline constexpr double kAnswerGrace = 0.25;
// The longest a node waits between two ticks of its protocol, for the conditions it polls
// (matched readers, acknowledgments).
inline constexpr double kPollPeriod = 0.05;
// A process that finds its id held by a live owner keeps asking this long before it gives up: a
// restarted agent whose predecessor the world has not declared lost yet gets its slot back.
inline constexpr double kClaimGrace = 2.0;

}  // namespace herding::core
