#include "tools/logger/recording/run_export.h"

#include <set>

#include "common/herding/herding_model.h"
#include "common/io/run_output.h"
#include "tools/logger/recording/step_coverage.h"

namespace herding::logger {
namespace {

// The commands answering `before`, in the world's slots; records in `unanswered` the live agents
// with none and in `answering` those with one.
core::StepCommands appliedCommands(const core::Scenario& scenario, const core::WorldState& before,
                                   const std::map<std::string, core::Vec2>& recorded,
                                   std::map<std::string, std::int64_t>& unanswered, std::set<std::string>& answering) {
  core::StepCommands applied;
  applied.attackers.assign(before.attackers.size(), core::Vec2::Zero());
  applied.defenders.assign(before.defenders.size(), core::Vec2::Zero());
  for (std::size_t slot = 0; slot < before.slotCount(); ++slot) {
    const std::string& id = scenario.agentId(slot);
    const auto it = recorded.find(id);
    if (it == recorded.end()) {
      if (before.agent(slot).alive) ++unanswered[id];
      continue;
    }
    applied.setSlot(slot, it->second);
    answering.insert(id);
  }
  return applied;
}

}  // namespace

ExportReport exportRecordedRun(const RecordedRun& run, const std::string& out_dir) {
  if (run.states.empty() || run.states.begin()->first != 0) {
    throw ExportError("the recording has no world state from step 0");
  }
  StepCoverage coverage;
  for (const auto& entry : run.states) coverage.add(entry.first);
  if (const std::string missing = coverage.missingSentence("the recording"); !missing.empty()) {
    throw ExportError(missing);
  }
  const core::HerdingModel model = core::buildHerdingModel(run.scenario);
  core::RunMonitor monitor(run.scenario, model);
  core::makeDirectories(out_dir);
  core::TrajectoryWriter trajectory(out_dir + "/trajectory.csv", core::agentIds(run.scenario),
                                    run.scenario.hasUnicycles());
  std::map<std::string, std::int64_t> unanswered;  // steps an agent was alive with no command recorded
  std::set<std::string> answering;
  static const std::map<std::string, core::Vec2> kNone;
  // With dynamics, what the wire does not carry (a unicycle's heading, the inputs the world
  // bounded) is the world's own step of the recorded state with the recorded commands, replayed.
  const bool replay = run.scenario.hasDynamics();
  core::WorldState previous;                     // replay: the last state written, its headings included
  std::map<std::string, std::int64_t> diverged;  // replay: the first step it missed an agent's command
  core::WorldState with_heading;
  for (const auto& [step, state] : run.states) {
    const core::WorldState* written = &state;
    if (replay) {
      with_heading = state;
      written = &with_heading;
    }
    if (step > 0) {
      const core::WorldState& before = replay ? previous : run.states.at(step - 1);
      const auto recorded = run.commands.find(step - 1);
      const core::StepCommands applied = appliedCommands(
          run.scenario, before, recorded == run.commands.end() ? kNone : recorded->second, unanswered, answering);
      monitor.observeCommands(before, applied);
      if (replay) {
        core::WorldState next = before;
        core::advanceWorld(next, applied, run.scenario, &monitor.clamps());
        for (std::size_t slot = 0; slot < next.slotCount(); ++slot) {
          with_heading.agent(slot).heading = next.agent(slot).heading;
          // The world's step lands where the world said, unless a command it applied is not in
          // the recording (a recorder that matched an agent's writer late).
          const std::string& id = run.scenario.agentId(slot);
          if (next.agent(slot).position != state.agent(slot).position && !diverged.count(id)) diverged[id] = step;
        }
      }
    } else if (replay) {
      const core::WorldState start = core::initialState(run.scenario);
      for (std::size_t slot = 0; slot < start.slotCount(); ++slot) {
        with_heading.agent(slot).heading = start.agent(slot).heading;
      }
    }
    monitor.observeState(*written);
    trajectory.write(*written);
    if (replay) previous = with_heading;
  }
  trajectory.close();
  ExportReport report{monitor.summary(), {}};
  core::writeSummaryFile(out_dir + "/summary.json", report.summary);
  for (const auto& [id, step] : diverged) {
    report.warnings.push_back("a command of " + id + " for step " + std::to_string(step - 1) +
                              " is not in the recording: its heading and summary.json's clamped_inputs are not "
                              "the world's from step " +
                              std::to_string(step) + " on");
  }
  // An agent with no command at all was never heard by the recorder: say so, not silently.
  for (const auto& [id, steps] : unanswered) {
    if (answering.count(id)) continue;
    report.warnings.push_back("no command of " + id + " is in the recording (" + std::to_string(steps) +
                              " steps alive; the recorder never matched its writer): summary.json's "
                              "max_defender_speed_ratio and rejected_commands leave it out");
  }
  return report;
}

}  // namespace herding::logger
