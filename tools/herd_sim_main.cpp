// herd_sim: the embedded simulator. All agents in one process, the same core as the agents.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "common/io/run_output.h"
#include "common/io/scenario_loader.h"
#include "common/protocol/run_protocol.h"
#include "common/sim/embedded_simulator.h"

namespace {

class ProgressBar {
 public:
  ProgressBar(std::int64_t total, bool enabled) : total_(total), enabled_(enabled) {}
  void update(std::int64_t done) {
    if (!enabled_ || total_ <= 0) return;
    const int percent = static_cast<int>(100 * done / total_);
    if (percent == last_) return;
    last_ = percent;
    const int filled = percent / 2;
    std::fprintf(stderr, "\r[%-50.*s] %3d%%", filled, "##################################################", percent);
    if (done >= total_) std::fputc('\n', stderr);
    std::fflush(stderr);
  }

 private:
  std::int64_t total_;
  bool enabled_;
  int last_ = -1;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "herd_sim: run a herding scenario with every agent in this process.\n"
      "Writes DIR/summary.json and DIR/trajectory.csv. Exit codes: 0 success, 1 the run "
      "is not a success, 2 bad input."};
  std::string scenario_path;
  std::string out_dir;
  double duration = -1.0;
  app.add_option("SCENARIO", scenario_path, "scenario YAML file")->required();
  app.add_option("--out", out_dir, "folder for summary.json and trajectory.csv");
  app.add_option("--duration", duration, "simulated seconds (default: the scenario's duration)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return e.get_exit_code() == 0 ? 0 : (code == 0 ? 0 : herding::core::kExitBadInput);
  }

  using namespace herding::core;
  Scenario scenario;
  if (!loadScenarioOrReport(scenario_path, scenario, std::cerr)) return kExitBadInput;
  if (app.count("--duration")) {
    if (!(std::isfinite(duration) && duration >= scenario.dt)) {
      std::cerr << "--duration (" << duration << ") must be a finite number of seconds >= dt (" << scenario.dt << ")\n";
      return kExitBadInput;
    }
    scenario.duration = duration;
  }

  try {
    EmbeddedSimulator sim(scenario);
    std::unique_ptr<TrajectoryWriter> trajectory;
    if (!out_dir.empty()) {
      makeDirectories(out_dir);
      trajectory =
          std::make_unique<TrajectoryWriter>(out_dir + "/trajectory.csv", agentIds(scenario), scenario.hasUnicycles());
    }
    const std::int64_t steps = scenario.stepCount();
    ProgressBar progress(steps, isatty(STDERR_FILENO) != 0);
    sim.run(steps, [&](const WorldState& state) {
      if (trajectory) trajectory->write(state);
      if ((state.step & 255) == 0 || state.step == steps) progress.update(state.step);
    });
    const RunSummary summary = sim.summary();
    if (trajectory) {
      trajectory->close();
      writeSummaryFile(out_dir + "/summary.json", summary);
    }
    std::cout << summaryLine(summary) << std::endl;
    return summary.success ? kExitSuccess : kExitNotSuccess;
  } catch (const std::exception& e) {
    std::cerr << "herd_sim: " << e.what() << "\n";
    return kExitBadInput;
  }
}
