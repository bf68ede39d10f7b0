#pragma once
// The real-time knobs of a node process: its nice value and the CPUs it may run on. Applied at the
// start of main, before the middleware makes its threads, which inherit both (on Linux a nice value
// set later would hold for the calling thread only). What they buy: docs/performance.md, "Where
// the time goes".
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace herding::agents {

struct ProcessPriority {
  std::optional<int> nice;  // -20..19, lower runs first; below the current needs root or CAP_SYS_NICE
  std::string cpus;         // "0,2-3": the CPUs it may run on; empty: any
};

// --nice N and --cpus LIST, into `priority`.
void addPriorityOptions(CLI::App& app, ProcessPriority& priority);

// "0,2-3" -> {0, 2, 3}, ascending, each once. Throws std::invalid_argument naming what is wrong.
std::vector<int> parseCpuList(const std::string& text);

// Applies `priority` to this process. Empty on success, else what failed and why.
std::string applyPriority(const ProcessPriority& priority);

// Whether this process may set nice value `nice` (root, or RLIMIT_NICE allows it).
bool mayUseNice(int nice);

}  // namespace herding::agents
