#include "tests/protocol_sim_runner.h"

#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>

#include "common/sim/embedded_simulator.h"

namespace herding::testing {

using core::RunSummary;
using core::WorldState;

namespace {

struct Reference {
  std::vector<WorldState> trajectory;
  RunSummary summary;
};

// herd_sim's run of a scenario (the embedded simulator), once per scenario and length.
const Reference& referenceFor(const core::Scenario& scenario) {
  static std::map<std::string, Reference> cache;
  const std::string key = scenario.name + "/" + std::to_string(scenario.stepCount());
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Reference ref;
  core::EmbeddedSimulator sim(scenario);
  sim.run(scenario.stepCount(), [&](const WorldState& s) { ref.trajectory.push_back(s); });
  ref.summary = sim.summary();
  return cache.emplace(key, std::move(ref)).first->second;
}

// `seeded`: the plan is the seed's own (planForSeed, wholeRunPlan), which the replay tool remakes;
// a test's own plan is replayed by its test.
std::string describeFailure(std::uint64_t seed, bool whole, bool seeded, const SimPlan& plan,
                            const std::vector<std::string>& failures) {
  std::ostringstream out;
  out << "seed " << seed << " (" << plan.label << "):\n";
  for (const std::string& f : failures) out << "  " << f << "\n";
  if (!seeded) return out.str();
  const char* scenario = std::getenv("HERDING_SIM_SCENARIO");
  const bool well_behaved = plan.label.find(kWellBehavedLabel) != std::string::npos;
  out << "  replay: " << (scenario ? std::string("HERDING_SIM_SCENARIO=") + scenario + " " : std::string())
      << "build/tests/protocol_sim_replay " << seed << (whole ? " --whole" : "")
      << (well_behaved ? " --well-behaved" : "") << "\n";
  return out.str();
}

std::string runPlanSeeded(const SimPlan& plan, std::uint64_t seed, bool whole, bool seeded, bool verbose) {
  const SimResult result = simulate(plan, seed);
  const Reference& ref = referenceFor(plan.scenario);
  const std::vector<std::string> failures = checkProperties(plan, result, ref.trajectory, ref.summary);
  if (verbose) {
    std::cout << "seed " << seed << ": " << plan.label << "\n";
    for (const SimEvent& e : result.world_log) std::cout << "  " << e.time << "  world: " << e.text << "\n";
    for (const ProcessRecord& p : result.processes) {
      std::cout << "  " << p.id << (p.claimant ? " (claimant)" : "") << " #" << p.instance << " started " << p.started;
      if (p.killed) std::cout << ", killed " << *p.killed;
      if (p.exit_code) std::cout << ", exit " << *p.exit_code << " at " << *p.exited;
      std::cout << ", computed " << p.computed.size() << " steps\n";
      for (const std::string& line : p.log) std::cout << "      " << line << "\n";
    }
  }
  return failures.empty() ? std::string() : describeFailure(seed, whole, seeded, plan, failures);
}

}  // namespace

std::string runPlan(const SimPlan& plan, std::uint64_t seed, bool whole, bool verbose) {
  return runPlanSeeded(plan, seed, whole, false, verbose);
}

std::string runSeed(std::uint64_t seed, bool whole, bool verbose, bool well_behaved) {
  SimPlan plan = whole ? wholeRunPlan(seed) : planForSeed(seed);
  if (well_behaved) plan = withoutMiddlewareFaults(std::move(plan));
  return runPlanSeeded(plan, seed, whole, true, verbose);
}

}  // namespace herding::testing
