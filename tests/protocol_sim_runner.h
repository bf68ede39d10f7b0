#pragma once
// Running simulator plans and seeds and describing what failed: shared by the seed sweeps
// (protocol_sim_test) and the replay tool (protocol_sim_replay).
#include <cstdint>
#include <string>

#include "tests/protocol_simulator.h"

namespace herding::testing {

// Runs a plan with a seed; empty when every property holds, otherwise what failed and how to
// replay it. `verbose`: prints the world's and every process's log.
std::string runPlan(const SimPlan& plan, std::uint64_t seed, bool whole, bool verbose = false);

// Seed S's plan (planForSeed, or wholeRunPlan if `whole`); `well_behaved`: without the
// middleware's faults and allowances (withoutMiddlewareFaults).
std::string runSeed(std::uint64_t seed, bool whole, bool verbose = false, bool well_behaved = false);

}  // namespace herding::testing
