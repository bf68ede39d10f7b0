#pragma once
// Random feasible scenarios for batch evaluation: every one passes validateScenario.
#include <cstdint>

#include "common/scenario/scenario.h"

namespace herding::core {

// The scenario number `index` of the batch seeded with `seed`: P at the origin, S 45-70 m away,
// the attacker on a ring 45-60 m round P, 3-5 defenders near P, 4-7 rectangular obstacles placed
// where every validation still passes. The same (seed, index) always gives the same scenario,
// whatever order or thread computes it. With `attackers` M > 1: attackers a1..aM on that ring, 10 m
// apart or more except in one layout in three, where a2 starts together with a1 (3-10 m from it),
// and 3M, 4M or 5M defenders (teams of 3-5); M = 1 is the one-attacker batch.
Scenario randomScenario(std::uint64_t seed, int index, int attackers = 1);

}  // namespace herding::core
