#pragma once
// A run's events for machines: what a process's log says to a person, as a stable kind with the
// agent and step concerned, one JSON object per line (`--log-json FILE`, docs/architecture.md,
// "Events"). Tests and tools read these, not the wording of the log.
#include <cstdint>
#include <string>

namespace herding::core {

// The kinds, by who emits them. A new kind may be added; a kind's name and fields never change.
namespace event {
// The world (primary or standby).
inline constexpr const char* kScenarioPublished = "scenario_published";
inline constexpr const char* kAgentJoined = "agent_joined";           // agent
inline constexpr const char* kAllJoined = "all_joined";               // step 0
inline constexpr const char* kAgentLost = "agent_lost";               // agent, step
inline constexpr const char* kAgentRejoined = "agent_rejoined";       // agent, step
inline constexpr const char* kAgentHeardAgain = "agent_heard_again";  // agent, step
inline constexpr const char* kPrimarySilent = "primary_silent";       // step: a standby takes over
inline constexpr const char* kSteppingDown = "stepping_down";         // a primary becomes a standby
inline constexpr const char* kFollowing = "following";                // a standby follows from step
inline constexpr const char* kStandbyLeaves = "standby_leaves";
// Any process.
inline constexpr const char* kParticipantRenewed = "participant_renewed";
// An agent.
inline constexpr const char* kJoining = "joining";
inline constexpr const char* kIdRefused = "id_refused";  // agent
inline constexpr const char* kRunEnded = "run_ended";
inline constexpr const char* kWorldGone = "world_gone";  // step: the last heard
}  // namespace event

struct RunEvent {
  std::string kind;        // one of event::k...
  std::string agent;       // the agent concerned, "" if none
  std::int64_t step = -1;  // the step concerned, -1 if none
};

// {"process":"world","event":"agent_lost","agent":"d2","step":412,"text":"d2 lost (...)"}: keys in
// this order, "agent" and "step" only when set, strings JSON-escaped.
std::string eventJsonLine(const std::string& process, const RunEvent& event, const std::string& text);

}  // namespace herding::core
