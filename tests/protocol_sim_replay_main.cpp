// One simulator seed again, with the world's and every process's log (not a CTest test):
//   protocol_sim_replay SEED [--whole] [--well-behaved]
// HERDING_SIM_SCENARIO=FILE as for the sweeps. Exit 0 when every property holds, 1 otherwise.
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "tests/protocol_sim_runner.h"

int main(int argc, char** argv) {
  bool whole = false, well_behaved = false;
  const char* seed = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--whole") == 0)
      whole = true;
    else if (std::strcmp(argv[i], "--well-behaved") == 0)
      well_behaved = true;
    else if (!seed && argv[i][0] != '-')
      seed = argv[i];
    else {
      std::cerr << "usage: protocol_sim_replay SEED [--whole] [--well-behaved]\n";
      return 2;
    }
  }
  if (!seed) {
    std::cerr << "usage: protocol_sim_replay SEED [--whole] [--well-behaved]\n";
    return 2;
  }
  const std::string failure = herding::testing::runSeed(std::strtoull(seed, nullptr, 10), whole, true, well_behaved);
  std::cout << (failure.empty() ? "every property holds\n" : failure);
  return failure.empty() ? 0 : 1;
}
