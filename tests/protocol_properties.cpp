// The fault mix of each seed and the properties every simulated run must have.
#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "common/io/run_output.h"
#include "common/io/scenario_loader.h"
#include "tests/protocol_simulator.h"

namespace herding::testing {

using namespace herding::core;

namespace {

const Scenario& shipped(const std::string& name) {
  static std::map<std::string, Scenario> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, loadShippedScenario(name)).first;
  return it->second;
}

std::string format(double v) { return formatDouble(std::round(v * 1000.0) / 1000.0); }

LinkFaults randomFaults(std::mt19937_64& rng, std::ostringstream& label) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LinkFaults f;
  const double kind = u(rng);
  if (kind < 0.3) {
    label << "no loss";
  } else if (kind < 0.65) {
    f.loss = 0.1 * u(rng);  // best effort: the lockstep repairs
    label << "best-effort loss " << format(f.loss);
  } else {
    f.repair = true;  // reliable readers: the middleware repairs
    f.loss = 0.3 * u(rng);
    f.repair_delay = 0.005 + 0.03 * u(rng);
    label << "reliable loss " << format(f.loss);
  }
  if (u(rng) < 0.5) {
    f.duplicate = 0.05 * u(rng);
    label << ", duplicates " << format(f.duplicate);
  }
  f.delay_min = 0.00005 + 0.0005 * u(rng);
  f.delay_max = f.delay_min + 0.004 * u(rng);
  if (u(rng) < 0.3) {
    f.spike = 0.02 * u(rng);
    f.spike_delay = 0.05 + 0.25 * u(rng);
    label << ", delay spikes " << format(f.spike) << " up to " << format(f.spike_delay) << " s";
  }
  return f;
}

}  // namespace

SimPlan planForSeed(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + 0x5DEECE66DULL);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto pick = [&](std::int64_t lo, std::int64_t hi) {
    return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng);
  };
  SimPlan p;
  std::ostringstream label;
  const double which = u(rng);
  // Seeds from kSeveralAttackersSeeds on run two_attackers.yaml (a1, a2, six defenders): the same
  // faults on other slots. The others keep the mix they always had.
  const std::string file = seed >= kSeveralAttackersSeeds ? "two_attackers.yaml"
                           : which < 0.7                  ? "paper.yaml"
                           : which < 0.85                 ? "four_defenders.yaml"
                                                          : "five_defenders.yaml";
  // HERDING_SIM_SCENARIO=FILE puts every seed's faults on another shipped scenario: a new mix
  // to explore with (it found the deaf standby's loss, ProtocolSim.AStandbyDeaf...).
  const char* other = std::getenv("HERDING_SIM_SCENARIO");
  const std::string used = other ? other : file;
  p.scenario = shipped(used);
  p.scenario.duration = static_cast<double>(pick(2, 4));
  const int n = p.scenario.defenderCount();
  const std::int64_t steps = p.scenario.stepCount();
  label << used << " " << steps << " steps";
  if (u(rng) < 0.15) {
    p.world.mode = ClockMode::kRealtime;
    label << ", real time";
  }
  label << ", ";
  p.faults = randomFaults(rng, label);
  p.start_spread = 0.5 * u(rng);
  p.standby = u(rng) < 0.25;
  if (p.standby) {
    label << "; a standby world";
    p.world_timeout = std::max(p.world_timeout, kFastDds29Allowances.standby_world_timeout);  // as herd_launch --standby gives
  }
  const std::string last = defenderId(n - 1);
  const double fault = u(rng);
  if (fault < 0.28) {
    label << "; no process fault";
  } else if (fault < 0.46) {
    AgentKill kill;
    const double who = u(rng);
    kill.id = who < 0.2 ? p.scenario.agentId(0) : who < 0.6 ? std::string("d1") : last;
    kill.at_step = pick(1, steps - 20);
    if (u(rng) < 0.5) kill.restart_after = 0.1 + 1.9 * u(rng);
    label << "; kill -9 " << kill.id << " at step " << kill.at_step;
    if (kill.restart_after) label << ", restarted " << format(*kill.restart_after) << " s later";
    p.kills.push_back(kill);
  } else if (fault < 0.55) {
    Claimant c;
    c.id = slotId(static_cast<std::size_t>(pick(0, n)), p.scenario);
    c.at_step = pick(0, steps / 2);
    // Long enough that the holder outlives the claimant's grace: it must give up with 2.
    p.scenario.duration = 10.0;
    label << " (" << p.scenario.stepCount() << " steps)";
    label << "; a second process claims " << c.id << " at step " << c.at_step;
    p.claimants.push_back(c);
  } else if (fault < 0.62) {
    Hostile h;
    h.id = defenderId(static_cast<int>(pick(0, n - 1)));
    h.nan_every = static_cast<int>(pick(2, 5));
    h.future_at = pick(5, 20);
    label << "; " << h.id << " sends NaN every " << h.nan_every << " steps and one future step";
    p.hostile = h;
  } else if (fault < 0.69) {
    Pause pause;
    pause.who = u(rng) < 0.2 ? p.scenario.agentId(0) : defenderId(static_cast<int>(pick(0, n - 1)));
    pause.at_step = pick(1, steps - 20);
    // Short: within its silence limit (no loss); long: lost, and back when it goes on.
    pause.length = u(rng) < 0.6 ? 0.05 + 0.4 * u(rng) : 1.0 + u(rng);
    label << "; " << pause.who << " paused " << format(pause.length) << " s at step " << pause.at_step;
    p.pauses.push_back(pause);
  } else if (fault < 0.75) {
    Pause pause;
    pause.who = "world";
    pause.at_step = pick(1, steps - 20);
    if (u(rng) < 0.6) {
      pause.length = 0.1 + 0.8 * u(rng);  // below the agents' 1.25 s limit
    } else {
      // Longer than its intake-stall limit, with agents that wait for it (--world-timeout 5).
      pause.length = 2.5 + 1.5 * u(rng);
      p.world_timeout = 5.0;
    }
    label << "; the world paused " << format(pause.length) << " s at step " << pause.at_step;
    p.pauses.push_back(pause);
  } else if (fault < 0.81) {
    // What a process killed while it held the lock of the world's port does: nothing reaches the
    // world for up to a second or two, while the world itself runs on.
    Pause pause;
    pause.who = "world";
    pause.intake_only = true;
    pause.at_step = pick(1, steps - 20);
    pause.length = 0.3 + 1.5 * u(rng);
    label << "; the world hears nothing for " << format(pause.length) << " s from step " << pause.at_step;
    p.pauses.push_back(pause);
  } else if (fault < 0.85) {
    p.kill_all_at = pick(1, steps - 20);
    label << "; kill -9 every agent at step " << *p.kill_all_at;
  } else if (fault < 0.93) {
    WorldEnd end;
    end.at_step = pick(1, steps - 1);
    if (!p.standby && u(rng) < 0.5) {  // with a standby, the agents never see the world go
      p.wait_for_world = true;
      end.second_world_after = 0.5 + 2.5 * u(rng);
    }
    label << "; kill -9 the world at step " << end.at_step;
    if (p.standby && u(rng) < 0.4) {
      end.standby_deaf = 0.8 + 0.2 * u(rng);
      label << ", holding the lock of the standby's port (it hears nothing for " << format(end.standby_deaf) << " s)";
    }
    if (end.second_world_after) label << ", agents wait for a new one (" << format(*end.second_world_after) << " s later)";
    p.world_end = end;
  } else {
    WorldEnd end;
    end.kill = false;
    end.at_step = pick(1, steps - 1);
    label << "; SIGINT to the world at step " << end.at_step;
    p.world_end = end;
  }
  if (p.standby && u(rng) < 0.3) {
    WorldPartition partition;
    partition.at_step = pick(1, steps - 20);
    partition.length = 0.2 + 1.8 * u(rng);
    label << "; the two worlds cannot reach each other for " << format(partition.length) << " s from step "
          << partition.at_step;
    p.world_partition = partition;
  }
  if (u(rng) < 0.15) {
    p.ghost = true;
    label << "; samples of an earlier run";
  }
  // Drawn last, so every seed keeps the mix it had before these faults existed.
  if (p.world_end && p.world_end->kill && p.standby && u(rng) < 0.5) {
    p.world_end->standby_write_stall = 0.1 + 1.4 * u(rng);
    label << "; the standby's writes block for " << format(p.world_end->standby_write_stall) << " s from the kill";
  }
  if (p.standby) {
    // As herd_launch --standby starts it: the primary waits for every agent's and the standby's
    // state reader.
    p.world.wait_readers = static_cast<int>(p.scenario.agentCount()) + 1;
    if (u(rng) < 0.3) {
      p.standby_late_match = 0.1 + 1.9 * u(rng);
      label << "; the standby's state reader matches " << format(p.standby_late_match) << " s after its start";
    }
  }
  // The primary stopped inside a partition comes back behind the standby that took over: in real
  // time only the rule "step down for a world ahead" makes the two one again. Alone with the
  // partition: the properties of agents' losses and rejected commands read one world's account.
  const bool partition_alone = p.kills.empty() && p.claimants.empty() && p.pauses.empty() && !p.hostile &&
                               !p.kill_all_at && !p.world_end;
  if (p.standby && p.world_partition && partition_alone && u(rng) < 0.5) {
    Pause pause;
    pause.who = "world";
    pause.at_step = std::min<std::int64_t>(p.world_partition->at_step + pick(0, 10), steps - 1);
    pause.length = p.world_partition->length * (0.4 + 0.5 * u(rng));
    label << "; the primary stops for " << format(pause.length) << " s at step " << pause.at_step << " (inside the partition)";
    p.pauses.push_back(pause);
  }
  if (u(rng) < 0.1) {
    p.stuck_handshake = p.scenario.agentId(static_cast<std::size_t>(pick(0, static_cast<std::int64_t>(p.scenario.agentCount()) - 1)));
    label << "; secured, " << *p.stuck_handshake << "'s handshake with the world stuck";
  }
  if (p.world_end && p.world_end->standby_write_stall > 0.0 && u(rng) < 0.7) {
    // The port the killed world held kept a copy of its last state, as it keeps the standby's
    // writes: the copy comes while the new primary cannot yet go on, within the allowance
    // late_state (0.4 s; a copy later still is one the protocol may take for a live world's).
    p.world_end->last_state_again_after = (0.02 + 0.33 * u(rng)) * std::min(1.0, p.world_end->standby_write_stall / 0.35);
    label << "; the dead primary's last state reaches the standby again " << format(p.world_end->last_state_again_after)
          << " s after its takeover";
  }
  p.label = label.str();
  return p;
}

SimPlan withoutMiddlewareFaults(SimPlan p) {
  p.stuck_handshake.reset();
  p.world.allowances = kNoAllowances;
  // The agents' world timeout beside a standby was the allowance; a long world pause's 5 s is not.
  if (p.world_timeout == kFastDds29Allowances.standby_world_timeout) p.world_timeout = SimPlan{}.world_timeout;
  p.pauses.erase(std::remove_if(p.pauses.begin(), p.pauses.end(), [](const Pause& pause) { return pause.intake_only; }),
                 p.pauses.end());
  if (p.world_end) {
    p.world_end->standby_deaf = 0.0;
    p.world_end->standby_write_stall = 0.0;
    p.world_end->last_state_again_after = 0.0;
  }
  p.standby_late_match = 0.0;
  p.label += kWellBehavedLabel;
  return p;
}

SimPlan plainPlan(const std::string& scenario_file, double duration, const std::string& label) {
  SimPlan p;
  p.scenario = shipped(scenario_file);
  p.scenario.duration = duration;
  p.label = label;
  return p;
}

SimPlan wholeRunPlan(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ULL + 7);
  SimPlan p;
  std::ostringstream label;
  p.scenario = shipped("paper.yaml");
  label << "paper.yaml whole run (" << p.scenario.stepCount() << " steps), ";
  p.faults = randomFaults(rng, label);
  p.ghost = std::uniform_real_distribution<double>(0.0, 1.0)(rng) < 0.3;
  if (p.ghost) label << "; samples of an earlier run";
  p.label = label.str();
  return p;
}

namespace {

// How long two primaries may both write after they reach each other again: the lagging one hears
// a state ahead (or answers past its next step) within a heartbeat or two, a few more under loss.
constexpr double kTwoWritersGrace = 1.0;
// From an agent's renewal to the world's hearing its join: discovery, the scenario, the join.
constexpr double kRenewedJoinGrace = 1.0;

bool sameState(const WorldState& a, const WorldState& b) {
  const auto same = [](const AgentState& x, const AgentState& y) {
    return x.position == y.position && x.velocity == y.velocity && x.alive == y.alive;
  };
  if (a.step != b.step || a.time != b.time || !same(a.attackers[0], b.attackers[0]) || a.defenders.size() != b.defenders.size()) {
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

}  // namespace

std::vector<std::string> checkProperties(const SimPlan& plan, const SimResult& r,
                                         const std::vector<WorldState>& reference, const RunSummary& reference_summary) {
  std::vector<std::string> failures;
  const auto fail = [&](const std::string& text) { failures.push_back(text); };
  const std::int64_t steps = plan.scenario.stepCount();
  const bool lockstep = plan.world.mode == ClockMode::kLockstep;
  // With a standby, the run survives its primary's death: the standby ends it.
  const bool world_killed = plan.world_end && plan.world_end->kill && !plan.standby;
  const bool primary_killed = plan.world_end && plan.world_end->kill && plan.standby;
  const bool world_stopped = plan.world_end && !plan.world_end->kill;
  const double max_delay = plan.faults.delay_max + (plan.faults.spike > 0 ? plan.faults.spike_delay : 0.0) +
                           std::max(0.03, plan.faults.repair_delay) + 0.002;
  const std::set<int> world_codes = {kExitSuccess, kExitNotSuccess, kExitBadInput, kExitAgentsSilent, kExitInterrupted};
  const std::set<int> agent_codes = {kAgentExitDone, kAgentExitBadInput, kAgentExitNoWorld, kAgentExitInterrupted};

  // Every run ends: nothing is left running at the time limit.
  if (r.hung) fail("the run did not end: processes still running at t = " + format(r.end_time) + " s");

  // The world: a documented exit code, at most kEndWaitLimit after it ended the run.
  if (!world_killed) {
    if (!r.world_exit) {
      fail("the world never exited");
    } else {
      if (!world_codes.count(*r.world_exit)) fail("the world exited with undocumented code " + std::to_string(*r.world_exit));
      if (world_stopped && *r.world_exit != kExitInterrupted) {
        fail("the world exited " + std::to_string(*r.world_exit) + " after SIGINT, not 130");
      }
      if ((!plan.world_end || primary_killed) && *r.world_exit != kExitSuccess && *r.world_exit != kExitNotSuccess) {
        fail("the run did not end normally: world exit " + std::to_string(*r.world_exit));
      }
      if (r.run_ended_time && *r.world_exit_time - *r.run_ended_time > kEndWaitLimit + kPollPeriod + 1e-6) {
        fail("the world took " + format(*r.world_exit_time - *r.run_ended_time) + " s to exit after the run ended");
      }
    }
  }
  for (const auto& [name, code] : r.world_exits) {
    if (!world_codes.count(code)) fail(name + " exited with undocumented code " + std::to_string(code));
  }
  // (In real time a standby that missed the primary's newest state decides that step anew: the
  // commands a real-time step applies depend on when they arrived.)
  if (lockstep) {
    for (const std::string& conflict : r.conflicting_states) fail("two different states for one step: " + conflict);
  }
  if (plan.standby && r.summary) {
    const std::size_t takeovers = r.summary->world_takeovers.size();
    // Cut off from the primary while the run stalls, a standby cannot tell a dead primary from a
    // live one: it takes over, and once they reach each other again one of them steps down.
    const bool cut_off = plan.world_partition.has_value();
    if (primary_killed && (cut_off ? takeovers < 1 : takeovers != 1)) {
      fail(std::to_string(takeovers) + " takeovers after the primary's death, not 1");
    }
    if (primary_killed && r.ended_by != "standby") fail("the run was ended by " + r.ended_by + ", not the standby");
    const bool world_paused = std::any_of(plan.pauses.begin(), plan.pauses.end(), [](const Pause& p) {
      return p.who == "world" && !p.intake_only;
    });
    if (!primary_killed && !world_paused && !cut_off && takeovers != 0) {
      fail(std::to_string(takeovers) + " takeovers with a primary that never stopped");
    }
  }
  // A stuck handshake is noticed within its allowance, and the fresh participant joins at once.
  if (plan.stuck_handshake) {
    const double bound = plan.world.allowances.world_handshake_stuck_after + kRenewedJoinGrace;
    if (!r.stuck_agent_join_delay) {
      fail(*plan.stuck_handshake + ", its handshake with the world stuck, never joined");
    } else if (*r.stuck_agent_join_delay > bound) {
      fail(*plan.stuck_handshake + ", its handshake with the world stuck, joined " + format(*r.stuck_agent_join_delay) +
           " s after they discovered each other, not within " + format(bound) + " s");
    }
  }
  // Once the two worlds reach each other again, one steps down: the other's states (or the agents'
  // answers) show it which is ahead, within a few heartbeats over a lossy link.
  if (plan.standby && r.both_writing_at) {
    const double reunited = r.worlds_reunited_at.value_or(0.0);
    if (*r.both_writing_at > reunited + kTwoWritersGrace) {
      fail("two worlds wrote the run " + format(*r.both_writing_at - reunited) + " s after they reached each other again");
    }
  }
  if (!plan.world_end || primary_killed) {
    if (!r.summary) {
      fail("no summary");
    } else {
      if (!r.summary->completed || r.summary->steps != steps) {
        fail("the run stopped at step " + std::to_string(r.summary->steps) + " of " + std::to_string(steps));
      }
    }
  }
  if (world_stopped && r.summary) {
    if (r.summary->completed || r.summary->success) fail("an interrupted run is reported completed or successful");
    if (summaryLine(*r.summary).find("INTERRUPTED") == std::string::npos) fail("the summary line of an interrupted run lacks INTERRUPTED");
  }

  // A recording through a takeover is whole: the standby re-publishes what the dead primary's
  // last states may not have brought (a repair its death prevented), each one even when its own
  // writes blocked meanwhile (Delivery::kEvery).
  if (lockstep && primary_killed && r.summary && r.summary->completed) {
    for (std::int64_t k = 0; k < steps; ++k) {
      if (!r.recorded_steps.count(k)) {
        fail("a recorder lacks step " + std::to_string(k) + " of the run through the takeover");
        break;
      }
    }
  }

  // No step applied twice or skipped.
  for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
    if (r.trajectory[i].step != static_cast<std::int64_t>(i)) {
      fail("the world's state " + std::to_string(i) + " is step " + std::to_string(r.trajectory[i].step));
      break;
    }
  }

  // Agents: documented exit codes, in time; each step computed at most once.
  // The world an agent last heard: the second one where agents waited for it, or the standby.
  const double world_gone = r.second_world_exit_time ? *r.second_world_exit_time
                            : (r.killed_at.count("world") && !plan.standby) ? r.killed_at.at("world")
                                                                             : r.world_exit_time.value_or(r.end_time);
  const double agent_bound = kSilenceLimit + plan.world_timeout + kPollPeriod + max_delay;
  std::map<std::string, int> processes_of;
  for (const ProcessRecord& p : r.processes) processes_of[p.id] += p.claimant ? 0 : 1;
  for (const ProcessRecord& p : r.processes) {
    const std::string who = p.id + (p.claimant ? " (claimant)" : p.instance > 0 ? " (restarted)" : "");
    for (std::size_t i = 1; i < p.computed.size(); ++i) {
      const auto& [run, step] = p.computed[i];
      const auto& [previous_run, previous] = p.computed[i - 1];
      if (run != previous_run) continue;  // a new world's run starts over
      if (step <= previous) {
        fail(who + " computed step " + std::to_string(step) + " after step " + std::to_string(previous));
        break;
      }
      if (lockstep && !p.claimant && !r.lost_at.count(p.id) && processes_of[p.id] == 1 && step != previous + 1) {
        fail(who + " skipped from step " + std::to_string(previous) + " to " + std::to_string(step));
        break;
      }
    }
    if (p.killed) continue;
    if (!p.exit_code) {
      fail(who + " never exited");
      continue;
    }
    if (!agent_codes.count(*p.exit_code)) fail(who + " exited with undocumented code " + std::to_string(*p.exit_code));
    if (p.claimant) {
      // Refused once the holder stayed live for the grace; a run that ends sooner ends it with 0.
      const bool had_time = r.run_ended_time && *r.run_ended_time - p.started > kClaimGrace + 0.2;
      if (had_time && *p.exit_code != kAgentExitBadInput) fail(who + " exited " + std::to_string(*p.exit_code) + ", not 2 (refused)");
      if (!had_time && *p.exit_code != kAgentExitBadInput && *p.exit_code != kAgentExitDone) {
        fail(who + " exited " + std::to_string(*p.exit_code));
      }
      if (*p.exited - p.started > kClaimGrace + 1.0) fail(who + " took " + format(*p.exited - p.started) + " s to give up");
      continue;
    }
    if (*p.exited > world_gone + agent_bound) {
      fail(who + " exited " + format(*p.exited - world_gone) + " s after the world was gone (bound " + format(agent_bound) + " s)");
    }
    if (world_killed && !plan.wait_for_world) {
      if (*p.exit_code != kAgentExitNoWorld) fail(who + " exited " + std::to_string(*p.exit_code) + " after the world's death, not 3");
    } else if (world_stopped && plan.faults.loss > 0 && !plan.faults.repair) {
      if (*p.exit_code != kAgentExitDone && *p.exit_code != kAgentExitNoWorld) fail(who + " exited " + std::to_string(*p.exit_code));
    } else if (*p.exit_code != kAgentExitDone) {
      fail(who + " exited " + std::to_string(*p.exit_code) + ", not 0 at the end of the run");
    }
  }
  if (plan.world_end && plan.world_end->second_world_after && world_killed) {
    if (r.second_world_exit != kExitSuccess && r.second_world_exit != kExitNotSuccess) {
      fail("the second world did not run to its end (exit " +
           (r.second_world_exit ? std::to_string(*r.second_world_exit) : std::string("none")) + ")");
    } else if (!r.second_summary || !r.second_summary->completed) {
      fail("the second world's run did not complete");
    }
  }

  // A killed agent is lost within --agent-timeout; the survivors re-form the arc; a restarted one
  // takes its slot back.
  const double timeout = plan.world.agent_timeout;
  for (const AgentKill& kill : plan.kills) {
    if (!r.killed_at.count(kill.id)) continue;
    const double killed = r.killed_at.at(kill.id);
    const bool time_to_notice = r.run_ended_time && *r.run_ended_time - killed > timeout + kPollPeriod;
    if (!r.lost_at.count(kill.id)) {
      if (lockstep || time_to_notice) fail(kill.id + " was killed at t = " + format(killed) + " s but never declared lost");
      continue;
    }
    // Its last samples may still be on the way when it dies.
    const double noticed = r.lost_at.at(kill.id) - killed;
    if (noticed > timeout + max_delay) fail(kill.id + " declared lost " + format(noticed) + " s after its death (limit " + format(timeout) + ")");
    // Re-forming: the first step both neighbours of the gap computed after the loss.
    // The one arc of one attacker; with several the teams are TeamAssignment's to check.
    const bool one_arc = plan.scenario.attackerCount() == 1 && kill.id != plan.scenario.agentId(0);
    if (one_arc && plan.scenario.defenderCount() >= 3 && r.summary) {
      const auto lost = std::find_if(r.summary->lost_agents.begin(), r.summary->lost_agents.end(),
                                     [&](const AgentEvent& e) { return e.id == kill.id; });
      if (lost == r.summary->lost_agents.end()) continue;
      const std::int64_t loss_step = std::llround(lost->time / plan.scenario.dt);
      std::optional<std::int64_t> rejoin_step;
      for (const AgentEvent& e : r.summary->rejoined_agents) {
        if (e.id == kill.id && !rejoin_step) rejoin_step = std::llround(e.time / plan.scenario.dt);
      }
      std::vector<std::string> survivors;
      for (int j = 0; j < plan.scenario.defenderCount(); ++j) {
        if (defenderId(j) != kill.id) survivors.push_back(defenderId(j));
      }
      std::map<std::int64_t, std::map<std::string, const DiagnosticsMessage*>> by_step;
      for (const std::string& id : survivors) {
        if (!r.diagnostics.count(id)) continue;
        for (const DiagnosticsMessage& d : r.diagnostics.at(id)) {
          if (d.step > loss_step) by_step[d.step][id] = &d;
        }
      }
      for (const auto& [step, goals] : by_step) {
        if (goals.size() != survivors.size() || static_cast<std::size_t>(step) >= r.trajectory.size()) continue;
        if (rejoin_step && step >= *rejoin_step) break;
        bool holding = false;
        for (const auto& [id, d] : goals) holding |= d->mode == "hold";
        if (holding) break;
        const Vec2 r_a = r.trajectory[static_cast<std::size_t>(step)].attackers[0].position;
        const double expected = plan.scenario.herding.spread_deg * kPi / 180.0 / static_cast<double>(survivors.size() - 1);
        for (std::size_t k = 1; k < survivors.size(); ++k) {
          const Vec2 a = goals.at(survivors[k - 1])->goal - r_a;
          const Vec2 b = goals.at(survivors[k])->goal - r_a;
          const double gap = std::abs(wrapAngle(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x())));
          if (std::abs(gap - expected) > 1e-6) {
            fail("after " + kill.id + "'s loss, " + survivors[k - 1] + " and " + survivors[k] + " aim " +
                 format(gap * 180.0 / kPi) + " deg apart at step " + std::to_string(step) + ", not the " +
                 format(expected * 180.0 / kPi) + " deg of an arc of " + std::to_string(survivors.size()));
          }
        }
        break;
      }
    }
    if (kill.restart_after && r.summary && r.run_ended_time) {
      const double restarted = killed + *kill.restart_after;
      const double free_from = std::max(restarted, r.lost_at.at(kill.id));
      const bool rejoined = std::any_of(r.summary->rejoined_agents.begin(), r.summary->rejoined_agents.end(),
                                        [&](const AgentEvent& e) { return e.id == kill.id; });
      if (*r.run_ended_time > free_from + 0.3 + 2.0 * max_delay && !rejoined) {
        fail(kill.id + " restarted at t = " + format(restarted) + " s but never rejoined (run ended at " +
             format(*r.run_ended_time) + " s)");
      }
    }
  }

  // Every agent killed at once: the world hears nobody, takes it for its own stall first
  // (allowances.intake_stall), then loses them all; the run goes on to its end.
  if (plan.kill_all_at) {
    for (const auto& [id, killed] : r.killed_at) {
      if (id == "world") continue;
      const auto lost = r.lost_at.find(id);
      if (lost == r.lost_at.end()) {
        if (lockstep) fail(id + " was killed with the others but never declared lost");
        continue;
      }
      const double bound = timeout + plan.world.allowances.intake_stall + 2.0 * kHeartbeatPeriod + max_delay;
      if (lost->second - killed > bound) {
        fail(id + " declared lost " + format(lost->second - killed) + " s after every agent died (bound " + format(bound) + ")");
      }
    }
  }

  // Pauses shorter than the silence limits lose nobody.
  for (const Pause& pause : plan.pauses) {
    const double limit = pause.intake_only     ? plan.world.allowances.intake_stall + 2.0 * kHeartbeatPeriod + timeout - max_delay - 0.05
                         : pause.who == "world" ? kSilenceLimit + plan.world_timeout - 0.1
                                                : timeout - kHeartbeatPeriod - max_delay;
    if (pause.length >= limit) continue;
    for (const auto& [id, when] : r.lost_at) {
      // Over a lossy network another agent may go unheard for the whole timeout (the false-loss
      // check below holds the world to that): not the pause's doing. Seed 739 on
      // two_attackers_obstacles.yaml: d1 paused 0.3 s at step 20, d3 unheard 0.75 s at t = 26 s.
      if (plan.faults.loss > 0.0 && pause.who != "world" && id != pause.who) continue;
      fail("a pause of " + format(pause.length) + " s of " + pause.who + " lost " + id);
      break;
    }
  }

  // A second claimant of a live id is refused and disturbs nobody.
  for (const Claimant& c : plan.claimants) {
    if (r.lost_at.count(c.id)) fail("the holder of " + c.id + " was declared lost when a second process claimed it");
    if (r.summary) {
      for (const AgentEvent& e : r.summary->rejoined_agents) {
        if (e.id == c.id) fail("the claimant of " + c.id + " took the slot");
      }
    }
  }

  // Hostile commands: every NaN and the future step counted; the agent held still on NaN steps.
  if (plan.hostile && lockstep && r.summary && r.lost_at.empty()) {
    const std::int64_t expected = r.nan_commands_sent + r.future_commands_sent;
    if (r.summary->rejected_commands != expected) {
      fail("rejected_commands " + std::to_string(r.summary->rejected_commands) + ", expected " + std::to_string(expected) +
           " (NaN steps and the future step)");
    }
    const int j = std::stoi(plan.hostile->id.substr(1)) - 1;
    for (std::int64_t s : r.nan_steps) {
      const std::size_t next = static_cast<std::size_t>(s + 1);
      if (next < r.trajectory.size() && r.trajectory[next].defenders[static_cast<std::size_t>(j)].velocity != Vec2::Zero()) {
        fail(plan.hostile->id + " moved on its NaN step " + std::to_string(s));
        break;
      }
    }
  }

  // With no agent lost, the run is herd_sim's, whatever the network did.
  const bool long_pause = std::any_of(plan.pauses.begin(), plan.pauses.end(), [&](const Pause& p) {
    return p.who != "world" && p.length >= timeout - kHeartbeatPeriod - max_delay;
  });
  // A loss is the network's doing only if it kept the agent silent for the whole timeout.
  for (const auto& [id, silence] : r.silence_at_loss) {
    if (silence < timeout - 1e-9) fail("false loss: " + id + " declared lost after " + format(silence) + " s of silence");
  }
  if (plan.kills.empty() && !plan.kill_all_at && !long_pause && plan.faults.loss == 0.0 && !r.lost_at.empty()) {
    fail("loss without a fault: " + r.lost_at.begin()->first + " declared lost at t = " + format(r.lost_at.begin()->second) + " s");
  }
  if (lockstep && (!plan.world_end || primary_killed) && !plan.hostile && plan.kills.empty() && !plan.kill_all_at &&
      r.lost_at.empty() && r.summary) {
    if (r.trajectory.size() != reference.size()) {
      fail("the trajectory has " + std::to_string(r.trajectory.size()) + " states, herd_sim's " + std::to_string(reference.size()));
    } else {
      for (std::size_t i = 0; i < reference.size(); ++i) {
        if (!sameState(r.trajectory[i], reference[i])) {
          fail("the trajectory differs from herd_sim's at step " + std::to_string(i));
          break;
        }
      }
    }
    RunSummary without_takeovers = *r.summary;  // summary.json less world_takeovers
    without_takeovers.world_takeovers.clear();
    const std::string ours = summaryJson(without_takeovers), theirs = summaryJson(reference_summary);
    if (ours != theirs) {
      // The first line that differs says what.
      std::istringstream a(ours), b(theirs);
      std::string la, lb;
      while (std::getline(a, la) && std::getline(b, lb) && la == lb) {
      }
      fail("summary.json differs from herd_sim's: " + la + " / " + lb);
    }
  }
  return failures;
}

}  // namespace herding::testing
