// herd_metrics: the critical relative distances of Sec. VII at every state of a trajectory.csv.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "common/herding/herding_model.h"
#include "common/io/scenario_loader.h"
#include "common/sim/safety_metrics.h"

int main(int argc, char** argv) {
  CLI::App app{
      "herd_metrics: read a run's trajectory.csv and print, per state, CSV "
      "`t,E_ao,E_do,R_dd,R_ad,speed_ratio` (the ratios of Sec. VII and the fastest "
      "defender's applied speed over v_max)."};
  std::string scenario_path, trajectory_path;
  app.add_option("SCENARIO", scenario_path, "scenario YAML file")->required();
  app.add_option("TRAJECTORY", trajectory_path, "trajectory.csv of a run of that scenario")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  using namespace herding::core;
  Scenario scenario;
  if (!loadScenarioOrReport(scenario_path, scenario, std::cerr)) return 2;
  const HerdingModel model = buildHerdingModel(scenario);
  std::ifstream in(trajectory_path);
  std::string line;
  // Runs with unicycles add the column heading (common/io/run_output.h); a recording exported from
  // the wire has none (the wire does not carry it).
  if (!in || !std::getline(in, line) || (line != "t,id,x,y,vx,vy" && line != "t,id,x,y,vx,vy,heading")) {
    std::cerr << trajectory_path << ": not a trajectory.csv (header t,id,x,y,vx,vy[,heading])\n";
    return 2;
  }
  const bool with_heading = line.size() > std::string("t,id,x,y,vx,vy").size();
  WorldState state = initialState(scenario);
  const std::size_t agents = state.slotCount();
  std::size_t seen = 0;
  long line_number = 1;
  std::printf("t,E_ao,E_do,R_dd,R_ad,speed_ratio\n");
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream row(line);
    std::string t, id, x, y, vx, vy, heading = "0";
    if (!std::getline(row, t, ',') || !std::getline(row, id, ',') || !std::getline(row, x, ',') ||
        !std::getline(row, y, ',') || !std::getline(row, vx, ',') ||
        !std::getline(row, vy, with_heading ? ',' : '\n') || (with_heading && !std::getline(row, heading)) ||
        !scenario.slotOf(id)) {
      std::cerr << trajectory_path << ":" << line_number << ": malformed row\n";
      return 2;
    }
    AgentState agent;
    try {
      agent.position = {std::stod(x), std::stod(y)};
      agent.velocity = {std::stod(vx), std::stod(vy)};
      agent.heading = std::stod(heading);
      state.time = std::stod(t);
    } catch (const std::exception&) {
      std::cerr << trajectory_path << ":" << line_number << ": malformed number\n";
      return 2;
    }
    state.agent(*scenario.slotOf(id)) = agent;
    if (++seen % agents != 0) continue;
    const SafetyRatios r = safetyRatios(model, state);
    double fastest = 0.0;
    for (const AgentState& d : state.defenders) fastest = std::max(fastest, d.velocity.norm());
    std::printf("%s,%.6g,%.6g,%.6g,%.6g,%.6g\n", formatDouble(state.time).c_str(), r.e_ao, r.e_do, r.r_dd, r.r_ad,
                fastest / scenario.defenders.max_speed);
  }
  return 0;
}
