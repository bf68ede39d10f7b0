// herd_launch: starts the world and one process per agent on this machine, forwards their output
// with a prefix, and returns the world's exit code. An agent that dies is the world's to handle
// (it goes on without it); --respawn starts it again with the same id, and it rejoins. Only the
// world's end ends the launch. --print shows the commands for other machines.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "agents/dds/shared_memory.h"
#include "agents/nodes/cli_options.h"
#include "agents/nodes/launch_plan.h"
#include "agents/nodes/process_priority.h"
#include "agents/nodes/process_signals.h"
#include "agents/nodes/world_node.h"
#include "common/io/scenario_loader.h"
#include "common/scenario/scenario.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Child {
  std::string name;
  std::vector<std::string> argv;
  bool agent = false;  // the attacker or a defender (what --respawn restarts)
  bool world = false;  // the world or its standby: the launch lasts until every world ended
  bool recorder() const { return !agent && !world; }
  pid_t pid = -1;
  int output = -1;      // read end of the child's stdout+stderr
  std::string pending;  // a partial line
  bool running = false;
  int exit_code = -1;
  double max_rss_mb = 0;  // from wait4: the child's peak resident memory
  double cpu_s = 0;       // and its user + system CPU time
};

Child makeChild(std::string name, std::vector<std::string> argv) {
  Child c;
  c.name = std::move(name);
  c.argv = std::move(argv);
  return c;
}

std::string binDir() {
  char buffer[4096];
  const ssize_t n = readlink("/proc/self/exe", buffer, sizeof buffer - 1);
  if (n <= 0) return ".";
  std::string path(buffer, static_cast<std::size_t>(n));
  return path.substr(0, path.find_last_of('/'));
}

bool spawn(Child& child) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return false;
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    // Die with the launcher even if it is killed with -9.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    std::vector<char*> args;
    for (std::string& a : child.argv) args.push_back(a.data());
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  child.pid = pid;
  child.output = fds[0];
  child.running = true;
  return true;
}

void forward(Child& child, bool flush_all) {
  char buffer[4096];
  while (child.output >= 0) {
    const ssize_t n = read(child.output, buffer, sizeof buffer);
    if (n > 0) {
      child.pending.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) {
      close(child.output);
      child.output = -1;
      flush_all = true;
    }
    break;
  }
  std::size_t start = 0, end;
  while ((end = child.pending.find('\n', start)) != std::string::npos) {
    std::cout << "[" << child.name << "] " << child.pending.substr(start, end - start) << "\n";
    start = end + 1;
  }
  child.pending.erase(0, start);
  if (flush_all && !child.pending.empty()) {
    std::cout << "[" << child.name << "] " << child.pending << "\n";
    child.pending.clear();
  }
  std::cout.flush();
}

void reap(std::vector<Child>& children) {
  for (Child& c : children) {
    if (!c.running) continue;
    int status = 0;
    rusage usage{};
    if (wait4(c.pid, &status, WNOHANG, &usage) == c.pid) {
      c.running = false;
      c.max_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
      c.cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
      c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
  }
}

void pump(std::vector<Child>& children, int timeout_ms) {
  std::vector<pollfd> fds;
  for (Child& c : children) {
    if (c.output >= 0) fds.push_back({c.output, POLLIN, 0});
  }
  if (!fds.empty())
    poll(fds.data(), fds.size(), timeout_ms);
  else
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
  for (Child& c : children) forward(c, false);
  reap(children);
}

// The recorder's file is the user's data: after the run it gets this long to end by itself (it
// leaves once the run's writers have, 10 s at most), and after SIGTERM this long again to write
// what it still holds and close the file, before it is killed (a recorder that falls behind the
// run on a loaded machine holds seconds of it: docs/architecture.md, "Recording").
constexpr std::chrono::seconds kRecorderEnd{30};
constexpr std::chrono::seconds kRecorderWrite{30};

enum class Which { kAll, kAllButRecorder, kRecorder };
bool selected(const Child& c, Which which) {
  return which == Which::kAll || (which == Which::kRecorder) == c.recorder();
}

bool anyRunning(const std::vector<Child>& children, Which which = Which::kAll) {
  for (const Child& c : children)
    if (c.running && selected(c, which)) return true;
  return false;
}

// SIGTERM to those of `which` still running, SIGKILL after `grace`. True if any was killed.
bool stop(std::vector<Child>& children, std::chrono::milliseconds grace, Which which) {
  for (Child& c : children)
    if (c.running && selected(c, which)) kill(c.pid, SIGTERM);
  const auto until = Clock::now() + grace;
  while (anyRunning(children, which) && Clock::now() < until) pump(children, 20);
  bool killed = false;
  for (Child& c : children) {
    if (!c.running || !selected(c, which)) continue;
    kill(c.pid, SIGKILL);
    killed = true;
    if (c.recorder()) {
      std::cerr << "herd_launch: the recorder did not finish writing in time; killed (its file ends at its last "
                   "complete chunk)"
                << std::endl;
    }
  }
  while (anyRunning(children, which)) pump(children, 20);
  return killed;
}

// Everyone stopped: the processes with a 2 s grace, then the recorder with its own.
bool stopAll(std::vector<Child>& children) {
  const bool killed = stop(children, std::chrono::milliseconds(2000), Which::kAllButRecorder);
  return stop(children, kRecorderWrite, Which::kRecorder) || killed;
}

// Forwards the children's output until every world has ended, and answers an agent's death
// (--respawn starts it again `restart_after` later). The code of the world that ended the run, or
// kExitInterrupted after SIGINT/SIGTERM (every child stopped).
int supervise(std::vector<Child>& children, bool respawn, Clock::duration restart_after) {
  using namespace herding;
  std::vector<std::optional<Clock::time_point>> restart_at(children.size());
  std::vector<bool> reported(children.size(), false);
  int code = -1;
  while (true) {
    pump(children, 50);
    if (agents::stopFlag()) {
      std::cerr << "herd_launch: interrupted; stopping every process\n";
      if (stopAll(children)) agents::cleanSharedMemory();
      return core::kExitInterrupted;
    }
    bool worlds_running = false;
    for (const Child& c : children) worlds_running |= c.world && c.running;
    // The world handles an agent's loss (it goes on without it): say so, and maybe restart it.
    for (std::size_t i = 0; i < children.size(); ++i) {
      Child& c = children[i];
      if (c.running || reported[i]) continue;
      reported[i] = true;
      if (c.world) {
        // The code of the last world that exited of itself: the one that ended the run (a killed
        // world's is 128 + the signal).
        if (c.exit_code < 128 || code < 0) code = c.exit_code;
        if (c.exit_code >= 128 && worlds_running) {
          std::cerr << "herd_launch: " << c.name << " exited with code " << c.exit_code
                    << "; the other world carries on" << std::endl;
        }
        continue;
      }
      if (c.exit_code == 0) continue;
      // Ended runs (0) and refusals (2: a duplicate id, a bad scenario) would only repeat.
      const bool again = respawn && c.agent && c.exit_code != core::kAgentExitBadInput;
      std::cerr << "herd_launch: " << c.name << " exited with code " << c.exit_code << "; the world goes on without it"
                << (again ? "; starting it again in " +
                                core::formatDouble(std::chrono::duration<double>(restart_after).count()) +
                                " s (--respawn)"
                          : "")
                << std::endl;
      if (again) restart_at[i] = Clock::now() + restart_after;
    }
    for (std::size_t i = 1; i < children.size(); ++i) {
      if (!restart_at[i] || Clock::now() < *restart_at[i]) continue;
      restart_at[i].reset();
      Child& c = children[i];
      forward(c, true);
      if (c.output >= 0) close(c.output);
      c.output = -1;
      if (!spawn(c)) {
        std::cerr << "herd_launch: cannot start " << c.argv[0] << " again: " << std::strerror(errno) << std::endl;
        continue;
      }
      reported[i] = false;
      std::cerr << "herd_launch: started " << c.name << " again (pid " << c.pid << ")" << std::endl;
    }
    // The launch ends with the run: once every world has ended.
    if (!worlds_running) break;
  }
  return code;
}

// What the command line asks of the launch.
struct LaunchCommand {
  herding::agents::LaunchOptions o;
  bool resources = false;
  bool respawn = false;
  double respawn_delay = -1.0;  // < 0: the world's agent timeout + 0.25 s
};

// The options of `cli` on `app`; returns --reliability's (whether it was given matters).
CLI::Option* addLaunchOptions(CLI::App& app, LaunchCommand& cli) {
  using namespace herding;
  app.add_option("SCENARIO", cli.o.scenario_path, "scenario YAML file")->required();
  app.add_option("--domain", cli.o.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--mode", cli.o.mode, "lockstep (default) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--rate", cli.o.rate, "realtime: steps per second (default 1/dt)")
      ->check(herding::agents::positiveNumber());
  app.add_option("--out", cli.o.out_dir, "folder for summary.json and trajectory.csv");
  app.add_option("--join-timeout", cli.o.join_timeout, "s the world waits for every agent")
      ->check(herding::agents::positiveNumber());
  app.add_option("--agent-timeout", cli.o.agent_timeout,
                 "passed to herd_world: s of silence before an agent is lost (raise it for large teams "
                 "on few cores)")
      ->check(herding::agents::positiveNumber());
  app.add_option("--world-timeout", cli.o.world_timeout,
                 "passed to every agent: s a silent world may take to come back (default 0.5, 1.5 with --standby)")
      ->check(herding::agents::positiveNumber());
  app.add_option("--record", cli.o.record_path, "also record every topic to this MCAP file (herd_logger record)");
  app.add_option(
      "--log-json", cli.o.log_json,
      "every world and agent appends its run events to FILE, one JSON object a line (herd_world --log-json)");
  app.add_option("--security", cli.o.security_dir,
                 "DDS Security keystore (tools/security/make-keys.sh): every process loads its own identity")
      ->check(CLI::ExistingDirectory);
  CLI::Option* reliability = agents::addReliabilityOption(
      app, cli.o.reliability, "the world's command reader and the agents' world-state readers",
      "best-effort; reliable with --print");
  app.add_flag("--standby", cli.o.standby,
               "start a standby world beside the primary (herd_world --standby): it takes the run over "
               "if the primary dies; the launch ends with whichever world ends the run");
  app.add_flag("--respawn", cli.respawn,
               "start an agent that dies (killed, crashed; not one that ended or was refused) again with "
               "the same id; it rejoins the run");
  app.add_option("--respawn-delay", cli.respawn_delay,
                 "s before a dead agent is started again (default: the world's --agent-timeout + 0.25 s, "
                 "by when the world has declared it lost)")
      ->check(herding::agents::nonNegativeNumber());
  app.add_flag("--resources", cli.resources,
               "at the end, print each process's peak resident memory and CPU time "
               "(\"herd_launch: resources NAME RSS MB CPU s\")");
  app.add_flag("--print", cli.o.print_only,
               "print the command of each process (to start them on other machines) and exit");
  app.add_option("--world-nice", cli.o.world_nice,
                 "the worlds' nice value, -20..19 (herd_world --nice; default with --mode realtime: " +
                     std::to_string(agents::kRealtimeWorldNice) + " where this user may, else unchanged)")
      ->check(CLI::Range(-20, 19));
  app.add_option("--agent-nice", cli.o.agent_nice, "every agent's nice value, -20..19 (herd_defender --nice)")
      ->check(CLI::Range(-20, 19));
  app.add_option("--world-cpus", cli.o.world_cpus, "the CPUs the worlds may run on, as \"0,2-3\" (herd_world --cpus)");
  app.add_option("--agent-cpus", cli.o.agent_cpus, "the CPUs every agent may run on (herd_defender --cpus)");
  return reliability;
}

// Starts the plan's processes and supervises them until the run ends; returns the world's code.
int runLaunch(const std::vector<herding::agents::PlannedProcess>& plan, const LaunchCommand& cli) {
  using namespace herding;
  const agents::LaunchOptions& o = cli.o;
  std::vector<Child> children;
  for (const agents::PlannedProcess& p : plan) {
    children.push_back(makeChild(p.name, p.argv));
    children.back().world = p.world;
    children.back().agent = p.agent;
  }

  agents::installStopHandlers();
  signal(SIGPIPE, SIG_IGN);
  agents::cleanSharedMemory();  // leftovers of killed runs; the world is told not to clean again
  for (Child& c : children) {
    if (!spawn(c)) {
      std::cerr << "herd_launch: cannot start " << c.argv[0] << ": " << std::strerror(errno) << "\n";
      stopAll(children);
      return core::kExitBadInput;
    }
  }
  // A dead agent is started again this long after it died (--respawn): by then the world has
  // declared it lost and gives its slot to the new process.
  const double agent_limit = o.agent_timeout > 0.0 ? o.agent_timeout : core::kSilenceLimit;
  const auto restart_after = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(cli.respawn_delay >= 0.0 ? cli.respawn_delay : agent_limit + 0.25));
  const int code = supervise(children, cli.respawn, restart_after);
  if (code == core::kExitInterrupted && agents::stopFlag()) return code;
  // The world is done; the agents saw the end of the run and are leaving.
  const auto until = Clock::now() + std::chrono::seconds(3);
  while (anyRunning(children, Which::kAllButRecorder) && Clock::now() < until) pump(children, 20);
  bool killed = stop(children, std::chrono::milliseconds(2000), Which::kAllButRecorder);
  if (anyRunning(children, Which::kRecorder)) {
    const auto recorder_until = Clock::now() + kRecorderEnd;
    while (anyRunning(children, Which::kRecorder) && Clock::now() < recorder_until) pump(children, 20);
    killed = stop(children, kRecorderWrite, Which::kRecorder) || killed;
  }
  if (killed) agents::cleanSharedMemory();
  for (Child& c : children) forward(c, true);
  if (cli.resources) {
    for (const Child& c : children) {
      std::printf("herd_launch: resources %s %.1f MB %.2f s\n", c.name.c_str(), c.max_rss_mb, c.cpu_s);
    }
    std::fflush(stdout);
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace herding;
  CLI::App app{
      "herd_launch: run a scenario as separate processes on this machine: herd_world, "
      "one herd_attacker per attacker and one herd_defender per defender, over DDS. Forwards their output "
      "with a [name] prefix and returns the world's exit code. An agent that dies is the "
      "world's to handle (it goes on without it); only the world's end ends the launch."};
  LaunchCommand cli;
  CLI::Option* reliability_option = addLaunchOptions(app, cli);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : core::kExitBadInput;
  }
  core::Scenario scenario;
  if (!core::loadScenarioOrReport(cli.o.scenario_path, scenario, std::cerr)) return core::kExitBadInput;
  cli.o.reliability_given = reliability_option->count() > 0;
  for (const auto& [option, cpus] : {std::pair{"--world-cpus", cli.o.world_cpus}, {"--agent-cpus", cli.o.agent_cpus}}) {
    try {
      if (!cpus.empty()) agents::parseCpuList(cpus);
    } catch (const std::invalid_argument& e) {
      std::cerr << "herd_launch: " << option << std::string(e.what()).substr(6) << "\n";  // "--cpus" named it
      return core::kExitBadInput;
    }
  }
  // Real time on this host: the hub first, where this user may raise it (not for --print: the
  // commands are for other machines).
  if (cli.o.mode == "realtime" && !cli.o.world_nice && !cli.o.print_only) {
    if (agents::mayUseNice(agents::kRealtimeWorldNice)) {
      cli.o.world_nice = agents::kRealtimeWorldNice;
    } else {
      std::cerr << "herd_launch: real time: cannot raise the world's priority (nice " << agents::kRealtimeWorldNice
                << " needs root or CAP_SYS_NICE); it runs at this launch's\n";
    }
  }
  const std::vector<agents::PlannedProcess> plan = agents::planLaunch(cli.o, scenario, binDir());
  if (cli.o.print_only) {
    std::cout << "# one process per line; each may run on its own machine of the same DDS domain\n";
    for (const agents::PlannedProcess& p : plan) std::cout << agents::commandLine(p) << "\n";
    return 0;
  }
  return runLaunch(plan, cli);
}
