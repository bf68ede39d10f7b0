// bench_core: steps per second of the embedded simulator (one step = every agent's control and
// the world's integration and metrics), without file output.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <vector>

#include "common/io/scenario_loader.h"
#include "common/sim/embedded_simulator.h"

int main(int argc, char** argv) {
  CLI::App app{"bench_core: time the embedded simulator on a scenario and print steps/s."};
  std::string scenario_path = "scenarios/paper.yaml";
  int repeats = 5;
  app.add_option("SCENARIO", scenario_path, "scenario YAML file");
  app.add_option("--repeats", repeats, "whole runs to time (the best is reported)")->check(CLI::Range(1, 1000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  using namespace herding::core;
  Scenario scenario;
  if (!loadScenarioOrReport(scenario_path, scenario, std::cerr)) return 2;
  const std::int64_t steps = scenario.stepCount();
  std::vector<double> rates;
  for (int r = 0; r < repeats; ++r) {
    EmbeddedSimulator sim(scenario);
    const auto start = std::chrono::steady_clock::now();
    sim.run(steps);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rates.push_back(static_cast<double>(steps) / seconds);
    if (r == 0 && !sim.summary().success) std::fprintf(stderr, "warning: the run is not a success\n");
  }
  std::sort(rates.begin(), rates.end());
  std::printf("scenario %s: %lld steps, %d agents\n", scenario.name.c_str(), static_cast<long long>(steps),
              1 + scenario.defenderCount());
  std::printf("embedded steps/s: best %.0f, median %.0f (%d runs); %.3f s per whole run\n", rates.back(),
              rates[rates.size() / 2], repeats, static_cast<double>(steps) / rates.back());
  return 0;
}
