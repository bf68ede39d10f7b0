#include "agents/nodes/process_priority.h"

#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>
#include <stdexcept>

namespace herding::agents {

void addPriorityOptions(CLI::App& app, ProcessPriority& priority) {
  app.add_option("--nice", priority.nice,
                 "run at this nice value, -20..19 (lower runs first; below 0 needs root or CAP_SYS_NICE)")
      ->check(CLI::Range(-20, 19));
  app.add_option("--cpus", priority.cpus, "run only on these CPUs, as \"0,2-3\"")->check([](const std::string& text) {
    try {
      parseCpuList(text);
      return std::string();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
  });
}

namespace {
int cpuNumber(const std::string& text, const std::string& list) {
  if (text.empty() || text.size() > 4 || text.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument("--cpus '" + list + "': '" + text + "' is not a CPU number");
  }
  const int cpu = std::stoi(text);
  if (cpu >= CPU_SETSIZE) {
    throw std::invalid_argument("--cpus '" + list + "': CPU " + text + " is past the last one (" +
                                std::to_string(CPU_SETSIZE - 1) + ")");
  }
  return cpu;
}
}  // namespace

std::vector<int> parseCpuList(const std::string& text) {
  std::set<int> cpus;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    const std::size_t dash = item.find('-');
    if (dash == std::string::npos) {
      cpus.insert(cpuNumber(item, text));
    } else {
      const int first = cpuNumber(item.substr(0, dash), text);
      const int last = cpuNumber(item.substr(dash + 1), text);
      if (last < first) throw std::invalid_argument("--cpus '" + text + "': the range '" + item + "' runs backwards");
      for (int c = first; c <= last; ++c) cpus.insert(c);
    }
    start = end + 1;
  }
  return {cpus.begin(), cpus.end()};
}

std::string applyPriority(const ProcessPriority& priority) {
  if (priority.nice && setpriority(PRIO_PROCESS, 0, *priority.nice) != 0) {
    const int error = errno;
    return "--nice " + std::to_string(*priority.nice) + ": " + std::strerror(error) +
           (error == EACCES || error == EPERM ? " (a nice value below the current one needs root or CAP_SYS_NICE)"
                                              : "");
  }
  if (!priority.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu : parseCpuList(priority.cpus)) CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
      const int error = errno;
      return "--cpus " + priority.cpus + ": " + std::strerror(error) +
             (error == EINVAL ? " (none of these CPUs is online or allowed here)" : "");
    }
  }
  return {};
}

bool mayUseNice(int nice) {
  if (geteuid() == 0) return true;
  rlimit limit{};
  if (getrlimit(RLIMIT_NICE, &limit) != 0) return false;
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, 0);
  if (errno != 0) return false;
  if (nice >= current || limit.rlim_cur == RLIM_INFINITY) return true;
  // Below the current value the kernel allows down to 20 - RLIMIT_NICE.
  return 20 - static_cast<long>(limit.rlim_cur) <= nice;
}

}  // namespace herding::agents
