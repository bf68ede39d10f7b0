#pragma once
// The run folder: trajectory.csv and summary.json, written the same way by every tool.
#include <cstdio>
#include <string>
#include <vector>

#include "common/sim/safety_metrics.h"
#include "common/sim/world.h"

namespace herding::core {

// trajectory.csv: header `t,id,x,y,vx,vy`; one row per agent per state in slot order (the
// attackers, then d1..dN), from t = 0 on; v is the velocity applied over the step that ended at t
// (AgentState::velocity). A scenario with unicycles adds the column `heading` (rad; 0 for the
// agents of other models). Numbers in shortest round-trip form, so equal runs give equal bytes.
class TrajectoryWriter {
 public:
  // `ids`: the agents by slot (Scenario::agentId). Throws std::runtime_error.
  TrajectoryWriter(const std::string& path, std::vector<std::string> ids, bool with_heading = false);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  void write(const WorldState& state);
  void close();  // flushes; throws on a write error

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::vector<std::string> ids_;
  bool with_heading_;
  std::string line_;
  std::vector<char> buffer_;
};

// summary.json of a run.
std::string summaryJson(const RunSummary& summary);
void writeSummaryFile(const std::string& path, const RunSummary& summary);

// The agents of a scenario by slot, for TrajectoryWriter.
std::vector<std::string> agentIds(const Scenario& scenario);

// The one-line human summary printed by the tools.
std::string summaryLine(const RunSummary& summary);

// Creates the folder (and its parents) if missing; throws std::runtime_error on failure.
void makeDirectories(const std::string& path);

}  // namespace herding::core
