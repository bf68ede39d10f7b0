#include "tools/logger/recording/run_export.h"

#include <set>

#include "common/herding/herding_model.h"
#include "common/io/run_output.h"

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
  std::int64_t expected = 0;
  for (const auto& entry : run.states) {
    if (entry.first != expected) {
      throw ExportError("world state " + std::to_string(expected) + " is missing from the recording");
    }
    ++expected;
  }
  const core::HerdingModel model = core::buildHerdingModel(run.scenario);
  core::RunMonitor monitor(run.scenario, model);
  core::makeDirectories(out_dir);
  core::TrajectoryWriter trajectory(out_dir + "/trajectory.csv", core::agentIds(run.scenario));
  std::map<std::string, std::int64_t> unanswered;  // steps an agent was alive with no command recorded
  std::set<std::string> answering;
  static const std::map<std::string, core::Vec2> kNone;
  for (const auto& [step, state] : run.states) {
    if (step > 0) {
      const core::WorldState& before = run.states.at(step - 1);
      const auto recorded = run.commands.find(step - 1);
      monitor.observeCommands(
          before, appliedCommands(run.scenario, before, recorded == run.commands.end() ? kNone : recorded->second,
                                  unanswered, answering));
    }
    monitor.observeState(state);
    trajectory.write(state);
  }
  trajectory.close();
  ExportReport report{monitor.summary(), {}};
  core::writeSummaryFile(out_dir + "/summary.json", report.summary);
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
