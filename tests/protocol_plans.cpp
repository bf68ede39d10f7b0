// The fault mix of each seed (planForSeed, wholeRunPlan) and the plans the regression tests start from.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <sstream>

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

LinkFaults randomFaults(std::mt19937_64& rng, std::ostringstream& label) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LinkFaults f;
  const double kind = u(rng);
  if (kind < 0.3) {
    label << "no loss";
  } else if (kind < 0.65) {
    f.loss = 0.1 * u(rng);  // best effort: the lockstep repairs
    label << "best-effort loss " << formatMillis(f.loss);
  } else {
    f.repair = true;  // reliable readers: the middleware repairs
    f.loss = 0.3 * u(rng);
    f.repair_delay = 0.005 + 0.03 * u(rng);
    label << "reliable loss " << formatMillis(f.loss);
  }
  if (u(rng) < 0.5) {
    f.duplicate = 0.05 * u(rng);
    label << ", duplicates " << formatMillis(f.duplicate);
  }
  f.delay_min = 0.00005 + 0.0005 * u(rng);
  f.delay_max = f.delay_min + 0.004 * u(rng);
  if (u(rng) < 0.3) {
    f.spike = 0.02 * u(rng);
    f.spike_delay = 0.05 + 0.25 * u(rng);
    label << ", delay spikes " << formatMillis(f.spike) << " up to " << formatMillis(f.spike_delay) << " s";
  }
  return f;
}

// A seed's random draws: every step of its plan draws from the one engine, in the order of the steps.
struct Draws {
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> unit_interval{0.0, 1.0};

  double unit() { return unit_interval(rng); }           // uniform in [0, 1)
  std::int64_t pick(std::int64_t lo, std::int64_t hi) {  // uniform in [lo, hi]
    return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng);
  }
};

// A seed's plan while its steps draw it, and the label that says what they drew.
struct PlanDraft {
  explicit PlanDraft(std::uint64_t engine_seed) : draw{std::mt19937_64(engine_seed)} {}

  Draws draw;
  SimPlan plan;
  std::ostringstream label;
  std::int64_t steps = 0;  // of the drawn duration: every drawn step is within these (a claimant's longer run too)
};

// The scenario, cut to 2-4 s, and its clock mode.
void drawScenarioAndClock(std::uint64_t seed, PlanDraft& d) {
  const double which = d.draw.unit();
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
  d.plan.scenario = shipped(used);
  d.plan.scenario.duration = static_cast<double>(d.draw.pick(2, 4));
  d.steps = d.plan.scenario.stepCount();
  d.label << used << " " << d.steps << " steps";
  if (d.draw.unit() < 0.15) {
    d.plan.world.mode = ClockMode::kRealtime;
    d.label << ", real time";
  }
}

// The network's faults, the spread of the processes' starts and whether a standby world follows the primary.
void drawNetworkAndStandby(PlanDraft& d) {
  d.label << ", ";
  d.plan.faults = randomFaults(d.draw.rng, d.label);
  d.plan.start_spread = 0.5 * d.draw.unit();
  d.plan.standby = d.draw.unit() < 0.25;
  if (d.plan.standby) {
    d.label << "; a standby world";
    // As herd_launch --standby gives it.
    d.plan.world_timeout = std::max(d.plan.world_timeout, kFastDds29Allowances.standby_world_timeout);
  }
}

// kill -9 of the attacker, d1 or the last defender at a step, maybe restarted 0.1-2 s later.
void drawAgentKill(PlanDraft& d) {
  AgentKill kill;
  const double who = d.draw.unit();
  const std::string last = defenderId(d.plan.scenario.defenderCount() - 1);
  kill.id = who < 0.2 ? d.plan.scenario.agentId(0) : who < 0.6 ? std::string("d1") : last;
  kill.at_step = d.draw.pick(1, d.steps - 20);
  if (d.draw.unit() < 0.5) kill.restart_after = 0.1 + 1.9 * d.draw.unit();
  d.label << "; kill -9 " << kill.id << " at step " << kill.at_step;
  if (kill.restart_after) d.label << ", restarted " << formatMillis(*kill.restart_after) << " s later";
  d.plan.kills.push_back(kill);
}

// A second process with the id of a live agent, in a 10 s run.
void drawClaimant(PlanDraft& d) {
  Claimant c;
  c.id = slotId(static_cast<std::size_t>(d.draw.pick(0, d.plan.scenario.defenderCount())), d.plan.scenario);
  c.at_step = d.draw.pick(0, d.steps / 2);
  // Long enough that the holder outlives the claimant's grace: it must give up with 2.
  d.plan.scenario.duration = 10.0;
  d.label << " (" << d.plan.scenario.stepCount() << " steps)";
  d.label << "; a second process claims " << c.id << " at step " << c.at_step;
  d.plan.claimants.push_back(c);
}

// A defender that sends NaN velocities every few steps and one answer to a step far ahead.
void drawHostile(PlanDraft& d) {
  Hostile h;
  h.id = defenderId(static_cast<int>(d.draw.pick(0, d.plan.scenario.defenderCount() - 1)));
  h.nan_every = static_cast<int>(d.draw.pick(2, 5));
  h.future_at = d.draw.pick(5, 20);
  d.label << "; " << h.id << " sends NaN every " << h.nan_every << " steps and one future step";
  d.plan.hostile = h;
}

// The attacker or a defender stops running for a while.
void drawAgentPause(PlanDraft& d) {
  Pause pause;
  pause.who = d.draw.unit() < 0.2 ? d.plan.scenario.agentId(0)
                                  : defenderId(static_cast<int>(d.draw.pick(0, d.plan.scenario.defenderCount() - 1)));
  pause.at_step = d.draw.pick(1, d.steps - 20);
  // Short: within its silence limit (no loss); long: lost, and back when it goes on.
  pause.length = d.draw.unit() < 0.6 ? 0.05 + 0.4 * d.draw.unit() : 1.0 + d.draw.unit();
  d.label << "; " << pause.who << " paused " << formatMillis(pause.length) << " s at step " << pause.at_step;
  d.plan.pauses.push_back(pause);
}

// The world stops running for a while: below the agents' limit, or well beyond it with agents that wait.
void drawWorldPause(PlanDraft& d) {
  Pause pause;
  pause.who = "world";
  pause.at_step = d.draw.pick(1, d.steps - 20);
  if (d.draw.unit() < 0.6) {
    pause.length = 0.1 + 0.8 * d.draw.unit();  // below the agents' 1.25 s limit
  } else {
    // Longer than its intake-stall limit, with agents that wait for it (--world-timeout 5).
    pause.length = 2.5 + 1.5 * d.draw.unit();
    d.plan.world_timeout = 5.0;
  }
  d.label << "; the world paused " << formatMillis(pause.length) << " s at step " << pause.at_step;
  d.plan.pauses.push_back(pause);
}

// What a process killed while it held the lock of the world's port does: nothing reaches the
// world for up to a second or two, while the world itself runs on.
void drawWorldDeafSpell(PlanDraft& d) {
  Pause pause;
  pause.who = "world";
  pause.intake_only = true;
  pause.at_step = d.draw.pick(1, d.steps - 20);
  pause.length = 0.3 + 1.5 * d.draw.unit();
  d.label << "; the world hears nothing for " << formatMillis(pause.length) << " s from step " << pause.at_step;
  d.plan.pauses.push_back(pause);
}

// kill -9 of the world at a step; alone, maybe a new world the agents wait for; beside a standby, maybe holding
// the lock of the standby's port.
void drawWorldKill(PlanDraft& d) {
  WorldEnd end;
  end.at_step = d.draw.pick(1, d.steps - 1);
  if (!d.plan.standby && d.draw.unit() < 0.5) {  // with a standby, the agents never see the world go
    d.plan.wait_for_world = true;
    end.second_world_after = 0.5 + 2.5 * d.draw.unit();
  }
  d.label << "; kill -9 the world at step " << end.at_step;
  if (d.plan.standby && d.draw.unit() < 0.4) {
    end.standby_deaf = 0.8 + 0.2 * d.draw.unit();
    d.label << ", holding the lock of the standby's port (it hears nothing for " << formatMillis(end.standby_deaf)
            << " s)";
  }
  if (end.second_world_after) {
    d.label << ", agents wait for a new one (" << formatMillis(*end.second_world_after) << " s later)";
  }
  d.plan.world_end = end;
}

// SIGINT to the world at a step: it ends the run itself.
void drawWorldInterrupt(PlanDraft& d) {
  WorldEnd end;
  end.kill = false;
  end.at_step = d.draw.pick(1, d.steps - 1);
  d.label << "; SIGINT to the world at step " << end.at_step;
  d.plan.world_end = end;
}

// At most one process fault, each with its share of the seeds.
void drawProcessFault(PlanDraft& d) {
  const double fault = d.draw.unit();
  if (fault < 0.28) {
    d.label << "; no process fault";
  } else if (fault < 0.46) {
    drawAgentKill(d);
  } else if (fault < 0.55) {
    drawClaimant(d);
  } else if (fault < 0.62) {
    drawHostile(d);
  } else if (fault < 0.69) {
    drawAgentPause(d);
  } else if (fault < 0.75) {
    drawWorldPause(d);
  } else if (fault < 0.81) {
    drawWorldDeafSpell(d);
  } else if (fault < 0.85) {
    d.plan.kill_all_at = d.draw.pick(1, d.steps - 20);
    d.label << "; kill -9 every agent at step " << *d.plan.kill_all_at;
  } else if (fault < 0.93) {
    drawWorldKill(d);
  } else {
    drawWorldInterrupt(d);
  }
}

// Beside a standby, maybe a spell in which the primary and the standby cannot reach each other.
void drawWorldPartition(PlanDraft& d) {
  if (!d.plan.standby || d.draw.unit() >= 0.3) return;
  WorldPartition partition;
  partition.at_step = d.draw.pick(1, d.steps - 20);
  partition.length = 0.2 + 1.8 * d.draw.unit();
  d.label << "; the two worlds cannot reach each other for " << formatMillis(partition.length) << " s from step "
          << partition.at_step;
  d.plan.world_partition = partition;
}

// Maybe samples of an earlier run arrive at every process.
void drawGhost(PlanDraft& d) {
  if (d.draw.unit() >= 0.15) return;
  d.plan.ghost = true;
  d.label << "; samples of an earlier run";
}

// The primary killed beside a standby: maybe the standby's writes block for a while from the kill.
void drawStandbyWriteStall(PlanDraft& d) {
  if (!d.plan.world_end || !d.plan.world_end->kill || !d.plan.standby || d.draw.unit() >= 0.5) return;
  d.plan.world_end->standby_write_stall = 0.1 + 1.4 * d.draw.unit();
  d.label << "; the standby's writes block for " << formatMillis(d.plan.world_end->standby_write_stall)
          << " s from the kill";
}

// Beside a standby the primary waits for every agent's and the standby's state reader, as herd_launch --standby
// starts it; maybe the standby's reader matches late.
void drawStandbyReaderMatch(PlanDraft& d) {
  if (!d.plan.standby) return;
  d.plan.world.wait_readers = static_cast<int>(d.plan.scenario.agentCount()) + 1;
  if (d.draw.unit() >= 0.3) return;
  d.plan.standby_late_match = 0.1 + 1.9 * d.draw.unit();
  d.label << "; the standby's state reader matches " << formatMillis(d.plan.standby_late_match) << " s after its start";
}

// A partition the only fault beside a standby: maybe the primary also stops inside it.
void drawPrimaryStopInsidePartition(PlanDraft& d) {
  // The primary stopped inside a partition comes back behind the standby that took over: in real
  // time only the rule "step down for a world ahead" makes the two one again. Alone with the
  // partition: the properties of agents' losses and rejected commands read one world's account.
  const SimPlan& p = d.plan;
  const bool partition_alone =
      p.kills.empty() && p.claimants.empty() && p.pauses.empty() && !p.hostile && !p.kill_all_at && !p.world_end;
  if (!p.standby || !p.world_partition || !partition_alone || d.draw.unit() >= 0.5) return;
  Pause pause;
  pause.who = "world";
  pause.at_step = std::min<std::int64_t>(p.world_partition->at_step + d.draw.pick(0, 10), d.steps - 1);
  pause.length = p.world_partition->length * (0.4 + 0.5 * d.draw.unit());
  d.label << "; the primary stops for " << formatMillis(pause.length) << " s at step " << pause.at_step
          << " (inside the partition)";
  d.plan.pauses.push_back(pause);
}

// Maybe a secured run in which one agent's first handshake with the world never completes.
void drawStuckHandshake(PlanDraft& d) {
  if (d.draw.unit() >= 0.1) return;
  const std::int64_t last_slot = static_cast<std::int64_t>(d.plan.scenario.agentCount()) - 1;
  d.plan.stuck_handshake = d.plan.scenario.agentId(static_cast<std::size_t>(d.draw.pick(0, last_slot)));
  d.label << "; secured, " << *d.plan.stuck_handshake << "'s handshake with the world stuck";
}

// The standby's writes blocked: maybe the dead primary's last state reaches it again after its takeover.
void drawLastStateAgain(PlanDraft& d) {
  std::optional<WorldEnd>& end = d.plan.world_end;
  if (!end || end->standby_write_stall <= 0.0 || d.draw.unit() >= 0.7) return;
  // The port the killed world held kept a copy of its last state, as it keeps the standby's
  // writes: the copy comes while the new primary cannot yet go on, within the allowance
  // late_state (0.4 s; a copy later still is one the protocol may take for a live world's).
  end->last_state_again_after = (0.02 + 0.33 * d.draw.unit()) * std::min(1.0, end->standby_write_stall / 0.35);
  d.label << "; the dead primary's last state reaches the standby again " << formatMillis(end->last_state_again_after)
          << " s after its takeover";
}

}  // namespace

SimPlan planForSeed(std::uint64_t seed) {
  // The steps draw in this order: a new draw goes last, or every seed's plan changes.
  PlanDraft d(seed * 0x9E3779B97F4A7C15ULL + 0x5DEECE66DULL);
  drawScenarioAndClock(seed, d);
  drawNetworkAndStandby(d);
  drawProcessFault(d);
  drawWorldPartition(d);
  drawGhost(d);
  drawStandbyWriteStall(d);
  drawStandbyReaderMatch(d);
  drawPrimaryStopInsidePartition(d);
  drawStuckHandshake(d);
  drawLastStateAgain(d);
  d.plan.label = d.label.str();
  return std::move(d.plan);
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

}  // namespace herding::testing
