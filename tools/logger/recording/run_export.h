#pragma once
// herd_logger export's core: herd_sim's run folder rebuilt from what a recording holds of one run.
// Pure (no DDS): the main decodes the recording into a RecordedRun, this unit replays it.
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/scenario/scenario.h"
#include "common/sim/safety_metrics.h"
#include "common/sim/world.h"

namespace herding::logger {

// One run as a recorder heard it: its scenario, its states by step (the first copy of a resent
// state), and the velocity each agent commanded in answer to each step.
struct RecordedRun {
  core::Scenario scenario;
  std::map<std::int64_t, core::WorldState> states;
  std::map<std::int64_t, std::map<std::string, core::Vec2>> commands;
};

// A recording that cannot give a run folder (a state missing, none from step 0).
class ExportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ExportReport {
  core::RunSummary summary;
  // What the folder leaves out and why (an agent none of whose commands was recorded).
  std::vector<std::string> warnings;
};

// Writes out_dir/trajectory.csv and out_dir/summary.json as herd_sim writes them. The trajectory
// comes from the states alone; the commands feed the summary's command figures, observed as the
// world observed them (RunMonitor::observeCommands), an agent with none recorded for a step holding
// still. Throws ExportError for a recording with a gap, std::exception when a file cannot be written.
ExportReport exportRecordedRun(const RecordedRun& run, const std::string& out_dir);

}  // namespace herding::logger
