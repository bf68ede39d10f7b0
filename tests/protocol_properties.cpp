// The properties every simulated run must have (checkProperties, docs/reliability.md).
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/io/run_output.h"
#include "common/io/scenario_loader.h"
#include "tests/protocol_simulator.h"

namespace herding::testing {

using namespace herding::core;

namespace {

// How long two primaries may both write after they reach each other again: the lagging one hears
// a state ahead (or answers past its next step) within a heartbeat or two, a few more under loss.
constexpr double kTwoWritersGrace = 1.0;
// From an agent's renewal to the world's hearing its join: discovery, the scenario, the join.
constexpr double kRenewedJoinGrace = 1.0;

using Failures = std::vector<std::string>;

bool sameState(const WorldState& a, const WorldState& b) {
  const auto same = [](const AgentState& x, const AgentState& y) {
    return x.position == y.position && x.velocity == y.velocity && x.alive == y.alive;
  };
  if (a.step != b.step || a.time != b.time || !same(a.attackers[0], b.attackers[0]) ||
      a.defenders.size() != b.defenders.size()) {
    return false;
  }
  for (std::size_t j = 0; j < a.defenders.size(); ++j) {
    if (!same(a.defenders[j], b.defenders[j])) return false;
  }
  return true;
}

double wrapAngle(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a < -kPi) a += 2.0 * kPi;
  return a;
}

bool documentedWorldExit(int code) {
  static const std::set<int> codes = {kExitSuccess, kExitNotSuccess, kExitBadInput, kExitAgentsSilent,
                                      kExitInterrupted};
  return codes.count(code) > 0;
}

bool documentedAgentExit(int code) {
  static const std::set<int> codes = {kAgentExitDone, kAgentExitBadInput, kAgentExitNoWorld, kAgentExitInterrupted};
  return codes.count(code) > 0;
}

// What the plan makes of the run, as several properties read it.
struct PlanFacts {
  std::int64_t steps = 0;
  bool lockstep = false;
  bool world_killed = false;    // kill -9 of the only world: the run dies with it
  bool primary_killed = false;  // kill -9 of the primary beside a standby: the standby ends the run
  bool world_stopped = false;   // SIGINT to the world
  double max_delay = 0.0;       // s, the longest a sample is on the way (spikes and repairs too)
};

PlanFacts factsOf(const SimPlan& plan) {
  PlanFacts facts;
  facts.steps = plan.scenario.stepCount();
  facts.lockstep = plan.world.mode == ClockMode::kLockstep;
  facts.world_killed = plan.world_end && plan.world_end->kill && !plan.standby;
  facts.primary_killed = plan.world_end && plan.world_end->kill && plan.standby;
  facts.world_stopped = plan.world_end && !plan.world_end->kill;
  facts.max_delay = plan.faults.delay_max + (plan.faults.spike > 0 ? plan.faults.spike_delay : 0.0) +
                    std::max(0.03, plan.faults.repair_delay) + 0.002;
  return facts;
}

// Every run ends: nothing is left running at the time limit.
void checkRunEnds(const SimResult& r, Failures& failures) {
  if (r.hung)
    failures.push_back("the run did not end: processes still running at t = " + formatMillis(r.end_time) + " s");
}

// A world not killed exits with a documented code, the one its end calls for, at most kEndWaitLimit after the run.
void checkWorldExit(const SimPlan& plan, const PlanFacts& facts, const SimResult& r, Failures& failures) {
  if (facts.world_killed) return;
  if (!r.world_exit) {
    failures.push_back("the world never exited");
    return;
  }
  const int code = *r.world_exit;
  if (!documentedWorldExit(code)) failures.push_back("the world exited with undocumented code " + std::to_string(code));
  if (facts.world_stopped && code != kExitInterrupted) {
    failures.push_back("the world exited " + std::to_string(code) + " after SIGINT, not 130");
  }
  if ((!plan.world_end || facts.primary_killed) && code != kExitSuccess && code != kExitNotSuccess) {
    failures.push_back("the run did not end normally: world exit " + std::to_string(code));
  }
  if (r.run_ended_time && *r.world_exit_time - *r.run_ended_time > kEndWaitLimit + kPollPeriod + 1e-6) {
    failures.push_back("the world took " + formatMillis(*r.world_exit_time - *r.run_ended_time) +
                       " s to exit after the run ended");
  }
}

// Every world process that exited (the primary, its standby, a second world) exited with a documented code.
void checkWorldExitCodesDocumented(const SimResult& r, Failures& failures) {
  for (const auto& [name, code] : r.world_exits) {
    if (!documentedWorldExit(code)) failures.push_back(name + " exited with undocumented code " + std::to_string(code));
  }
}

// In lockstep no step is published with two different states.
void checkOneStatePerStep(const PlanFacts& facts, const SimResult& r, Failures& failures) {
  // (In real time a standby that missed the primary's newest state decides that step anew: the
  // commands a real-time step applies depend on when they arrived.)
  if (!facts.lockstep) return;
  for (const std::string& conflict : r.conflicting_states) {
    failures.push_back("two different states for one step: " + conflict);
  }
}

// Beside a standby: one takeover per primary death, and the standby ends that run; none of a primary never stopped.
void checkOneTakeoverPerPrimaryDeath(const SimPlan& plan, const PlanFacts& facts, const SimResult& r,
                                     Failures& failures) {
  if (!plan.standby || !r.summary) return;
  const std::size_t takeovers = r.summary->world_takeovers.size();
  // Cut off from the primary while the run stalls, a standby cannot tell a dead primary from a
  // live one: it takes over, and once they reach each other again one of them steps down.
  const bool cut_off = plan.world_partition.has_value();
  if (facts.primary_killed && (cut_off ? takeovers < 1 : takeovers != 1)) {
    failures.push_back(std::to_string(takeovers) + " takeovers after the primary's death, not 1");
  }
  if (facts.primary_killed && r.ended_by != "standby") {
    failures.push_back("the run was ended by " + r.ended_by + ", not the standby");
  }
  const bool world_paused = std::any_of(plan.pauses.begin(), plan.pauses.end(),
                                        [](const Pause& p) { return p.who == "world" && !p.intake_only; });
  if (!facts.primary_killed && !world_paused && !cut_off && takeovers != 0) {
    failures.push_back(std::to_string(takeovers) + " takeovers with a primary that never stopped");
  }
}

// A stuck handshake is noticed within its allowance, and the fresh participant joins at once.
void checkStuckHandshakeRenewed(const SimPlan& plan, const SimResult& r, Failures& failures) {
  if (!plan.stuck_handshake) return;
  const double bound = plan.world.allowances.world_handshake_stuck_after + kRenewedJoinGrace;
  if (!r.stuck_agent_join_delay) {
    failures.push_back(*plan.stuck_handshake + ", its handshake with the world stuck, never joined");
  } else if (*r.stuck_agent_join_delay > bound) {
    failures.push_back(*plan.stuck_handshake + ", its handshake with the world stuck, joined " +
                       formatMillis(*r.stuck_agent_join_delay) + " s after they discovered each other, not within " +
                       formatMillis(bound) + " s");
  }
}

// Once the two worlds reach each other again, one steps down within kTwoWritersGrace.
void checkTwoPrimariesBecomeOne(const SimPlan& plan, const SimResult& r, Failures& failures) {
  // The other's states (or the agents' answers) show it which is ahead, within a few heartbeats
  // over a lossy link.
  if (!plan.standby || !r.both_writing_at) return;
  const double reunited = r.worlds_reunited_at.value_or(0.0);
  if (*r.both_writing_at > reunited + kTwoWritersGrace) {
    failures.push_back("two worlds wrote the run " + formatMillis(*r.both_writing_at - reunited) +
                       " s after they reached each other again");
  }
}

// A run whose world is neither stopped nor killed alone runs every step and writes its summary.
void checkRunCompletes(const SimPlan& plan, const PlanFacts& facts, const SimResult& r, Failures& failures) {
  if (plan.world_end && !facts.primary_killed) return;
  if (!r.summary) {
    failures.push_back("no summary");
  } else if (!r.summary->completed || r.summary->steps != facts.steps) {
    failures.push_back("the run stopped at step " + std::to_string(r.summary->steps) + " of " +
                       std::to_string(facts.steps));
  }
}

// An interrupted run is reported neither completed nor successful, and its summary line says INTERRUPTED.
void checkInterruptedRunReported(const PlanFacts& facts, const SimResult& r, Failures& failures) {
  if (!facts.world_stopped || !r.summary) return;
  if (r.summary->completed || r.summary->success) {
    failures.push_back("an interrupted run is reported completed or successful");
  }
  if (summaryLine(*r.summary).find("INTERRUPTED") == std::string::npos) {
    failures.push_back("the summary line of an interrupted run lacks INTERRUPTED");
  }
}

// In lockstep a recording through a takeover has every step of the run.
void checkRecordingWholeThroughTakeover(const PlanFacts& facts, const SimResult& r, Failures& failures) {
  // The standby re-publishes what the dead primary's last states may not have brought (a repair
  // its death prevented), each one even when its own writes blocked meanwhile (Delivery::kEvery).
  if (!facts.lockstep || !facts.primary_killed || !r.summary || !r.summary->completed) return;
  for (std::int64_t k = 0; k < facts.steps; ++k) {
    if (r.recorded_steps.count(k)) continue;
    failures.push_back("a recorder lacks step " + std::to_string(k) + " of the run through the takeover");
    return;
  }
}

// The world applies each step once: its states are steps 0, 1, 2, ...
void checkEveryStepAppliedOnce(const SimResult& r, Failures& failures) {
  for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
    if (r.trajectory[i].step == static_cast<std::int64_t>(i)) continue;
    failures.push_back("the world's state " + std::to_string(i) + " is step " + std::to_string(r.trajectory[i].step));
    return;
  }
}

// When the world an agent last heard was gone: the second one where agents waited for it, or the standby.
double worldGoneAt(const SimPlan& plan, const SimResult& r) {
  if (r.second_world_exit_time) return *r.second_world_exit_time;
  if (r.killed_at.count("world") && !plan.standby) return r.killed_at.at("world");
  return r.world_exit_time.value_or(r.end_time);
}

// A process computes each step of a run at most once, in order; without a gap if `every_step`.
void checkComputedSteps(const ProcessRecord& p, const std::string& who, bool every_step, Failures& failures) {
  for (std::size_t i = 1; i < p.computed.size(); ++i) {
    const auto& [run, step] = p.computed[i];
    const auto& [previous_run, previous] = p.computed[i - 1];
    if (run != previous_run) continue;  // a new world's run starts over
    if (step <= previous) {
      failures.push_back(who + " computed step " + std::to_string(step) + " after step " + std::to_string(previous));
      return;
    }
    if (every_step && step != previous + 1) {
      failures.push_back(who + " skipped from step " + std::to_string(previous) + " to " + std::to_string(step));
      return;
    }
  }
}

// A claimant is refused (2) once the holder stayed live for the grace (a run that ends sooner ends it with 0),
// and gives up in time.
void checkClaimantExit(const SimResult& r, const ProcessRecord& p, const std::string& who, Failures& failures) {
  const int code = *p.exit_code;
  const bool had_time = r.run_ended_time && *r.run_ended_time - p.started > kClaimGrace + 0.2;
  if (had_time && code != kAgentExitBadInput) {
    failures.push_back(who + " exited " + std::to_string(code) + ", not 2 (refused)");
  }
  if (!had_time && code != kAgentExitBadInput && code != kAgentExitDone) {
    failures.push_back(who + " exited " + std::to_string(code));
  }
  if (*p.exited - p.started > kClaimGrace + 1.0) {
    failures.push_back(who + " took " + formatMillis(*p.exited - p.started) + " s to give up");
  }
}

// An agent that exited did so within `agent_bound` of `world_gone`, with the code its world's end calls for.
void checkAgentExit(const SimPlan& plan, const PlanFacts& facts, const ProcessRecord& p, const std::string& who,
                    double world_gone, double agent_bound, Failures& failures) {
  const int code = *p.exit_code;
  if (*p.exited > world_gone + agent_bound) {
    failures.push_back(who + " exited " + formatMillis(*p.exited - world_gone) + " s after the world was gone (bound " +
                       formatMillis(agent_bound) + " s)");
  }
  if (facts.world_killed && !plan.wait_for_world) {
    if (code != kAgentExitNoWorld) {
      failures.push_back(who + " exited " + std::to_string(code) + " after the world's death, not 3");
    }
  } else if (facts.world_stopped && plan.faults.loss > 0 && !plan.faults.repair) {
    if (code != kAgentExitDone && code != kAgentExitNoWorld) {
      failures.push_back(who + " exited " + std::to_string(code));
    }
  } else if (code != kAgentExitDone) {
    failures.push_back(who + " exited " + std::to_string(code) + ", not 0 at the end of the run");
  }
}

// Agents: each step computed at most once; every process not killed exits with a documented code, in time.
void checkAgentsComputeOnceAndExitInTime(const SimPlan& plan, const PlanFacts& facts, const SimResult& r,
                                         Failures& failures) {
  const double world_gone = worldGoneAt(plan, r);
  const double agent_bound = kSilenceLimit + plan.world_timeout + kPollPeriod + facts.max_delay;
  std::map<std::string, int> processes_of;
  for (const ProcessRecord& p : r.processes) processes_of[p.id] += p.claimant ? 0 : 1;
  for (const ProcessRecord& p : r.processes) {
    const std::string who = p.id + (p.claimant ? " (claimant)" : p.instance > 0 ? " (restarted)" : "");
    const bool every_step = facts.lockstep && !p.claimant && !r.lost_at.count(p.id) && processes_of[p.id] == 1;
    checkComputedSteps(p, who, every_step, failures);
    if (p.killed) continue;
    if (!p.exit_code) {
      failures.push_back(who + " never exited");
      continue;
    }
    if (!documentedAgentExit(*p.exit_code)) {
      failures.push_back(who + " exited with undocumented code " + std::to_string(*p.exit_code));
    }
    if (p.claimant) {
      checkClaimantExit(r, p, who, failures);
    } else {
      checkAgentExit(plan, facts, p, who, world_gone, agent_bound, failures);
    }
  }
}

// The new world that agents waiting for one get after the world's kill runs its run to the end.
void checkSecondWorldRunsToItsEnd(const SimPlan& plan, const PlanFacts& facts, const SimResult& r, Failures& failures) {
  if (!plan.world_end || !plan.world_end->second_world_after || !facts.world_killed) return;
  const int exit = r.second_world_exit.value_or(-1);
  if (exit != kExitSuccess && exit != kExitNotSuccess) {
    failures.push_back("the second world did not run to its end (exit " +
                       (r.second_world_exit ? std::to_string(*r.second_world_exit) : std::string("none")) + ")");
  } else if (!r.second_summary || !r.second_summary->completed) {
    failures.push_back("the second world's run did not complete");
  }
}

// The step of the state in which the summary first lists `id` lost, if it does.
std::optional<std::int64_t> lossStep(const SimPlan& plan, const RunSummary& summary, const std::string& id) {
  const auto lost = std::find_if(summary.lost_agents.begin(), summary.lost_agents.end(),
                                 [&](const AgentEvent& e) { return e.id == id; });
  if (lost == summary.lost_agents.end()) return std::nullopt;
  return std::llround(lost->time / plan.scenario.dt);
}

// After `id`'s loss, at the first step every survivor computed, neighbours aim Delta / (M - 1) apart (M survivors).
void checkArcReformed(const SimPlan& plan, const SimResult& r, const std::string& id, std::int64_t loss_step,
                      Failures& failures) {
  // Unless it rejoined or a survivor holds by then.
  std::optional<std::int64_t> rejoin_step;
  for (const AgentEvent& e : r.summary->rejoined_agents) {
    if (e.id == id && !rejoin_step) rejoin_step = std::llround(e.time / plan.scenario.dt);
  }
  std::vector<std::string> survivors;
  for (int j = 0; j < plan.scenario.defenderCount(); ++j) {
    if (defenderId(j) != id) survivors.push_back(defenderId(j));
  }
  std::map<std::int64_t, std::map<std::string, const DiagnosticsMessage*>> by_step;
  for (const std::string& survivor : survivors) {
    if (!r.diagnostics.count(survivor)) continue;
    for (const DiagnosticsMessage& d : r.diagnostics.at(survivor)) {
      if (d.step > loss_step) by_step[d.step][survivor] = &d;
    }
  }
  for (const auto& [step, goals] : by_step) {
    if (goals.size() != survivors.size() || static_cast<std::size_t>(step) >= r.trajectory.size()) continue;
    if (rejoin_step && step >= *rejoin_step) return;
    bool holding = false;
    for (const auto& [survivor, d] : goals) holding |= d->mode == "hold";
    if (holding) return;
    const Vec2 r_a = r.trajectory[static_cast<std::size_t>(step)].attackers[0].position;
    const double expected = plan.scenario.herding.spread_deg * kPi / 180.0 / static_cast<double>(survivors.size() - 1);
    for (std::size_t k = 1; k < survivors.size(); ++k) {
      const Vec2 a = goals.at(survivors[k - 1])->goal - r_a;
      const Vec2 b = goals.at(survivors[k])->goal - r_a;
      const double gap = std::abs(wrapAngle(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x())));
      if (std::abs(gap - expected) > 1e-6) {
        failures.push_back("after " + id + "'s loss, " + survivors[k - 1] + " and " + survivors[k] + " aim " +
                           formatMillis(gap * 180.0 / kPi) + " deg apart at step " + std::to_string(step) +
                           ", not the " + formatMillis(expected * 180.0 / kPi) + " deg of an arc of " +
                           std::to_string(survivors.size()));
      }
    }
    return;
  }
}

// A restarted agent, killed at `killed` and since lost, rejoins once its slot is free, if the run lasts that long.
void checkRestartedAgentRejoins(const AgentKill& kill, double killed, double max_delay, const SimResult& r,
                                Failures& failures) {
  if (!kill.restart_after || !r.summary || !r.run_ended_time) return;
  const double restarted = killed + *kill.restart_after;
  const double free_from = std::max(restarted, r.lost_at.at(kill.id));
  const bool rejoined = std::any_of(r.summary->rejoined_agents.begin(), r.summary->rejoined_agents.end(),
                                    [&](const AgentEvent& e) { return e.id == kill.id; });
  if (*r.run_ended_time > free_from + 0.3 + 2.0 * max_delay && !rejoined) {
    failures.push_back(kill.id + " restarted at t = " + formatMillis(restarted) +
                       " s but never rejoined (run ended at " + formatMillis(*r.run_ended_time) + " s)");
  }
}

// A killed agent is lost within --agent-timeout; the survivors re-form the arc; a restarted one takes its slot back.
void checkKilledAgentsLostAndReplaced(const SimPlan& plan, const PlanFacts& facts, const SimResult& r,
                                      Failures& failures) {
  const double timeout = plan.world.agent_timeout;
  for (const AgentKill& kill : plan.kills) {
    if (!r.killed_at.count(kill.id)) continue;
    const double killed = r.killed_at.at(kill.id);
    const bool time_to_notice = r.run_ended_time && *r.run_ended_time - killed > timeout + kPollPeriod;
    if (!r.lost_at.count(kill.id)) {
      if (facts.lockstep || time_to_notice) {
        failures.push_back(kill.id + " was killed at t = " + formatMillis(killed) + " s but never declared lost");
      }
      continue;
    }
    // Its last samples may still be on the way when it dies.
    const double noticed = r.lost_at.at(kill.id) - killed;
    if (noticed > timeout + facts.max_delay) {
      failures.push_back(kill.id + " declared lost " + formatMillis(noticed) + " s after its death (limit " +
                         formatMillis(timeout) + ")");
    }
    // The one arc of one attacker; with several the teams are TeamAssignment's to check.
    const bool one_arc = plan.scenario.attackerCount() == 1 && kill.id != plan.scenario.agentId(0);
    if (one_arc && plan.scenario.defenderCount() >= 3 && r.summary) {
      const std::optional<std::int64_t> loss_step = lossStep(plan, *r.summary, kill.id);
      if (!loss_step) continue;
      checkArcReformed(plan, r, kill.id, *loss_step, failures);
    }
    checkRestartedAgentRejoins(kill, killed, facts.max_delay, r, failures);
  }
}

// Every agent killed at once is lost within --agent-timeout past the world's own-stall allowance.
void checkEveryAgentKilledAtOnceIsLost(const SimPlan& plan, const PlanFacts& facts, const SimResult& r,
                                       Failures& failures) {
  // The world hears nobody, takes it for its own stall first (allowances.intake_stall), then loses
  // them all; the run goes on to its end.
  if (!plan.kill_all_at) return;
  const double bound =
      plan.world.agent_timeout + plan.world.allowances.intake_stall + 2.0 * kHeartbeatPeriod + facts.max_delay;
  for (const auto& [id, killed] : r.killed_at) {
    if (id == "world") continue;
    const auto lost = r.lost_at.find(id);
    if (lost == r.lost_at.end()) {
      if (facts.lockstep) failures.push_back(id + " was killed with the others but never declared lost");
      continue;
    }
    if (lost->second - killed > bound) {
      failures.push_back(id + " declared lost " + formatMillis(lost->second - killed) +
                         " s after every agent died (bound " + formatMillis(bound) + ")");
    }
  }
}

// The silence limit a pause stays below: that of whoever stops hearing the paused process, less its delays.
double pauseSilenceLimit(const SimPlan& plan, const PlanFacts& facts, const Pause& pause) {
  const double timeout = plan.world.agent_timeout;
  if (pause.intake_only) {
    return plan.world.allowances.intake_stall + 2.0 * kHeartbeatPeriod + timeout - facts.max_delay - 0.05;
  }
  if (pause.who == "world") return kSilenceLimit + plan.world_timeout - 0.1;
  return timeout - kHeartbeatPeriod - facts.max_delay;
}

// Pauses shorter than the silence limits lose nobody.
void checkShortPausesLoseNobody(const SimPlan& plan, const PlanFacts& facts, const SimResult& r, Failures& failures) {
  for (const Pause& pause : plan.pauses) {
    if (pause.length >= pauseSilenceLimit(plan, facts, pause)) continue;
    for (const auto& [id, when] : r.lost_at) {
      // Over a lossy network another agent may go unheard for the whole timeout (the false-loss
      // check holds the world to that): not the pause's doing. Seed 739 on
      // two_attackers_obstacles.yaml: d1 paused 0.3 s at step 20, d3 unheard 0.75 s at t = 26 s.
      if (plan.faults.loss > 0.0 && pause.who != "world" && id != pause.who) continue;
      failures.push_back("a pause of " + formatMillis(pause.length) + " s of " + pause.who + " lost " + id);
      break;
    }
  }
}

// A second claimant of a live id is refused and disturbs nobody.
void checkSecondClaimantDisturbsNobody(const SimPlan& plan, const SimResult& r, Failures& failures) {
  for (const Claimant& c : plan.claimants) {
    if (r.lost_at.count(c.id)) {
      failures.push_back("the holder of " + c.id + " was declared lost when a second process claimed it");
    }
    if (!r.summary) continue;
    for (const AgentEvent& e : r.summary->rejoined_agents) {
      if (e.id == c.id) failures.push_back("the claimant of " + c.id + " took the slot");
    }
  }
}

// Hostile commands: every NaN and the future step counted; the agent held still on NaN steps.
void checkHostileCommandsRejected(const SimPlan& plan, const PlanFacts& facts, const SimResult& r, Failures& failures) {
  if (!plan.hostile || !facts.lockstep || !r.summary || !r.lost_at.empty()) return;
  const std::int64_t expected = r.nan_commands_sent + r.future_commands_sent;
  if (r.summary->rejected_commands != expected) {
    failures.push_back("rejected_commands " + std::to_string(r.summary->rejected_commands) + ", expected " +
                       std::to_string(expected) + " (NaN steps and the future step)");
  }
  const int j = std::stoi(plan.hostile->id.substr(1)) - 1;
  for (std::int64_t s : r.nan_steps) {
    const std::size_t next = static_cast<std::size_t>(s + 1);
    if (next < r.trajectory.size() &&
        r.trajectory[next].defenders[static_cast<std::size_t>(j)].velocity != Vec2::Zero()) {
      failures.push_back(plan.hostile->id + " moved on its NaN step " + std::to_string(s));
      return;
    }
  }
}

// A loss is the network's doing only if it kept the agent silent for the whole timeout.
void checkNoFalseLoss(const SimPlan& plan, const SimResult& r, Failures& failures) {
  for (const auto& [id, silence] : r.silence_at_loss) {
    if (silence < plan.world.agent_timeout - 1e-9) {
      failures.push_back("false loss: " + id + " declared lost after " + formatMillis(silence) + " s of silence");
    }
  }
}

// With no kill, no pause as long as an agent's timeout and no packet loss, nobody is lost.
void checkNoLossWithoutAFault(const SimPlan& plan, const PlanFacts& facts, const SimResult& r, Failures& failures) {
  const bool long_pause = std::any_of(plan.pauses.begin(), plan.pauses.end(), [&](const Pause& p) {
    return p.who != "world" && p.length >= plan.world.agent_timeout - kHeartbeatPeriod - facts.max_delay;
  });
  if (plan.kills.empty() && !plan.kill_all_at && !long_pause && plan.faults.loss == 0.0 && !r.lost_at.empty()) {
    failures.push_back("loss without a fault: " + r.lost_at.begin()->first +
                       " declared lost at t = " + formatMillis(r.lost_at.begin()->second) + " s");
  }
}

// Whether the run must be herd_sim's: a lockstep run to its end, by one world or its standby, with no agent lost.
bool mustBeHerdSims(const SimPlan& plan, const PlanFacts& facts, const SimResult& r) {
  return facts.lockstep && (!plan.world_end || facts.primary_killed) && !plan.hostile && plan.kills.empty() &&
         !plan.kill_all_at && r.lost_at.empty() && r.summary;
}

// With no agent lost, the run's trajectory is herd_sim's, to the last bit, whatever the network did.
void checkTrajectoryMatchesReference(const SimPlan& plan, const PlanFacts& facts, const SimResult& r,
                                     const std::vector<WorldState>& reference, Failures& failures) {
  if (!mustBeHerdSims(plan, facts, r)) return;
  if (r.trajectory.size() != reference.size()) {
    failures.push_back("the trajectory has " + std::to_string(r.trajectory.size()) + " states, herd_sim's " +
                       std::to_string(reference.size()));
    return;
  }
  for (std::size_t i = 0; i < reference.size(); ++i) {
    if (sameState(r.trajectory[i], reference[i])) continue;
    failures.push_back("the trajectory differs from herd_sim's at step " + std::to_string(i));
    return;
  }
}

// With no agent lost, the run's summary.json is herd_sim's, less world_takeovers.
void checkSummaryMatchesReference(const SimPlan& plan, const PlanFacts& facts, const SimResult& r,
                                  const RunSummary& reference_summary, Failures& failures) {
  if (!mustBeHerdSims(plan, facts, r)) return;
  RunSummary without_takeovers = *r.summary;
  without_takeovers.world_takeovers.clear();
  const std::string ours = summaryJson(without_takeovers), theirs = summaryJson(reference_summary);
  if (ours == theirs) return;
  // The first line that differs says what.
  std::istringstream a(ours), b(theirs);
  std::string la, lb;
  while (std::getline(a, la) && std::getline(b, lb) && la == lb) {}
  failures.push_back("summary.json differs from herd_sim's: " + la + " / " + lb);
}

}  // namespace

std::vector<std::string> checkProperties(const SimPlan& plan, const SimResult& r,
                                         const std::vector<WorldState>& reference,
                                         const RunSummary& reference_summary) {
  const PlanFacts facts = factsOf(plan);
  Failures failures;  // in the order of the properties below
  checkRunEnds(r, failures);
  checkWorldExit(plan, facts, r, failures);
  checkWorldExitCodesDocumented(r, failures);
  checkOneStatePerStep(facts, r, failures);
  checkOneTakeoverPerPrimaryDeath(plan, facts, r, failures);
  checkStuckHandshakeRenewed(plan, r, failures);
  checkTwoPrimariesBecomeOne(plan, r, failures);
  checkRunCompletes(plan, facts, r, failures);
  checkInterruptedRunReported(facts, r, failures);
  checkRecordingWholeThroughTakeover(facts, r, failures);
  checkEveryStepAppliedOnce(r, failures);
  checkAgentsComputeOnceAndExitInTime(plan, facts, r, failures);
  checkSecondWorldRunsToItsEnd(plan, facts, r, failures);
  checkKilledAgentsLostAndReplaced(plan, facts, r, failures);
  checkEveryAgentKilledAtOnceIsLost(plan, facts, r, failures);
  checkShortPausesLoseNobody(plan, facts, r, failures);
  checkSecondClaimantDisturbsNobody(plan, r, failures);
  checkHostileCommandsRejected(plan, facts, r, failures);
  checkNoFalseLoss(plan, r, failures);
  checkNoLossWithoutAFault(plan, facts, r, failures);
  checkTrajectoryMatchesReference(plan, facts, r, reference, failures);
  checkSummaryMatchesReference(plan, facts, r, reference_summary, failures);
  return failures;
}

}  // namespace herding::testing
