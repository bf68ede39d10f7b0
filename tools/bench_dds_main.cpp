// bench_dds: the distributed lockstep run of a scenario beside the bare DDS floor, measured in the
// same run: one world state of the scenario's size out to one echo process per agent, and every
// agent's command back, with the project's own types, QoS and transports; then herd_launch's
// lockstep rate, latency, discovery time and each process's memory and CPU.
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "agents/dds/dds_entities.h"
#include "agents/dds/roster.h"
#include "agents/dds/translators.h"
#include "agents/nodes/cli_options.h"
#include "common/io/run_output.h"
#include "common/io/scenario_loader.h"
#include "common/sim/world.h"
#include "herding.h"

namespace {

namespace dds = herding::dds;
namespace msg = herding::msg;
using Clock = std::chrono::steady_clock;

// Both sides take samples in a listener, on the middleware's receive thread, as the world and the
// agents do: a WaitSet wake-up costs Fast DDS 2.9 a second context switch per sample.

// The echo side: answers every world state with a command for its step, as agent `id`.
class Echo : public eprosima::fastdds::dds::DataReaderListener {
 public:
  Echo(eprosima::fastdds::dds::DataWriter* writer, const std::string& id) : writer_(writer) { command_.agent_id(id); }
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&state_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (state_.phase() == msg::PHASE_FINISHED) finished = true;
      command_.step(state_.step());
      writer_->write(&command_);
    }
  }
  std::atomic<bool> finished{false};

 private:
  eprosima::fastdds::dds::DataWriter* writer_;
  msg::WorldState state_;
  msg::Command command_;
};

int echo(int domain, const std::string& id, const std::string& security_dir, dds::Reliability reliability) {
  // Announced like an agent, so the floor's discovery is the real run's.
  // Secured, with the agent's names on the wire (its roster token), as in a real run.
  const dds::Roster roster(security_dir);
  dds::Participant participant(domain, roster.secured() ? roster.participantNameOf(id) : "bench_echo_" + id,
                               roster.securityFilesOf(id), nullptr, dds::Announce::kToThoseHeard);
  auto* reader = participant.createReader(dds::TopicKind::kWorldState, {}, 1, false, reliability);
  auto* writer = participant.createWriter(dds::TopicKind::kCommand, roster.partitionOf(id));
  Echo echo(writer, id);
  reader->set_listener(&echo);
  const auto give_up = Clock::now() + std::chrono::seconds(600);
  while (!echo.finished && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  reader->set_listener(nullptr);
  return echo.finished ? 0 : 1;
}

// The ping side's ear: counts the answers to the step it waits for.
class Answers : public eprosima::fastdds::dds::DataReaderListener {
 public:
  void expect(std::int64_t step) {
    std::lock_guard<std::mutex> lock(mutex_);
    step_ = step;
    count_ = 0;
  }
  // True once `needed` answers to the expected step came, false after `timeout`.
  bool wait(std::size_t needed, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return done_.wait_for(lock, timeout, [&] { return count_ >= needed; });
  }
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    std::size_t fresh = 0;
    std::int64_t step;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      step = step_;
    }
    while (reader->take_next_sample(&command_, &info) == ReturnCode_t::RETCODE_OK) {
      fresh += info.valid_data && command_.step() == step;
    }
    if (fresh == 0) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (step != step_) return;
    count_ += fresh;
    done_.notify_one();
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_;
  std::int64_t step_ = -1;
  std::size_t count_ = 0;
  msg::Command command_;
};

struct Stats {
  double median_us = 0, p99_us = 0, per_second = 0;
};

Stats stats(std::vector<double> seconds) {
  std::sort(seconds.begin(), seconds.end());
  Stats s;
  s.median_us = seconds[seconds.size() / 2] * 1e6;
  s.p99_us = seconds[std::min(seconds.size() - 1, seconds.size() * 99 / 100)] * 1e6;
  double total = 0;
  for (double v : seconds) total += v;
  s.per_second = static_cast<double>(seconds.size()) / total;
  return s;
}

// The ping side: one world state of the scenario's size out, wait for the command back.
// One echo process per agent of the scenario (attackers, d1..dN), like the real run. With a
// keystore, ping holds the world's identity and each echo its agent's: the rights they need.
Stats floorRoundTrip(int domain, const herding::core::Scenario& scenario, int iterations, const std::string& self,
                     const std::string& security_dir, dds::Reliability reliability) {
  const std::vector<std::string> ids = herding::core::agentIds(scenario);
  std::vector<pid_t> children;
  for (const std::string& id : ids) {
    const pid_t child = fork();
    if (child == 0) {
      std::vector<std::string> args{
          self, "--echo", id, "--domain", std::to_string(domain), "--reliability", dds::toString(reliability)};
      if (!security_dir.empty()) args.insert(args.end(), {"--security", security_dir});
      std::vector<char*> argv;
      argv.reserve(args.size() + 1);
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(self.c_str(), argv.data());
      _exit(127);
    }
    children.push_back(child);
  }
  std::vector<double> rtt;
  {
    const dds::Roster roster(security_dir);
    // UDP only, as every herd_world (docs/architecture.md, "Topics and QoS"): a floor over shared
    // memory would time a path the world never takes.
    dds::Participant participant(domain, roster.secured() ? roster.participantNameOf("world") : "bench_ping",
                                 roster.securityFilesOf("world"), nullptr, dds::Announce::kToEveryone,
                                 dds::Participant::Transport::kUdpOnly);
    auto* writer = participant.createWriter(dds::TopicKind::kWorldState);
    std::vector<std::string> partitions;
    partitions.reserve(ids.size());
    for (const std::string& id : ids) partitions.push_back(roster.partitionOf(id));
    auto* reader = participant.createReader(dds::TopicKind::kCommand, partitions, static_cast<int>(ids.size()), false,
                                            reliability);
    Answers answers;
    reader->set_listener(&answers);
    herding::core::WorldState world = herding::core::initialState(scenario);
    msg::WorldState state;
    herding::core::WorldStateMessage plain;
    const auto describe = [&](herding::core::RunPhase phase) {
      herding::core::describeWorldState(scenario, world, 0, phase, -1, {}, plain);
      dds::toWire(plain, state);
    };
    const int warm_up = 200;
    for (int k = 0; k < iterations + warm_up; ++k) {
      world.step = k;
      describe(herding::core::RunPhase::kRunning);
      answers.expect(k);
      const auto start = Clock::now();
      writer->write(&state);
      // Echoes still discovering us may miss a state: send it again and count afresh (this only
      // happens in the warm-up, which is not timed).
      while (!answers.wait(ids.size(), std::chrono::milliseconds(200))) {
        answers.expect(k);
        writer->write(&state);
      }
      if (k >= warm_up) rtt.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    }
    // The end, said every 100 ms until every echo has left: a best-effort echo may miss one (an
    // N = 100 floor once waited out an echo's 600 s for it). Stragglers are stopped after 10 s.
    describe(herding::core::RunPhase::kFinished);
    for (const auto until = Clock::now() + std::chrono::seconds(10); !children.empty() && Clock::now() < until;) {
      writer->write(&state);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      children.erase(std::remove_if(children.begin(), children.end(),
                                    [](pid_t child) { return waitpid(child, nullptr, WNOHANG) == child; }),
                     children.end());
    }
    for (pid_t child : children) {
      kill(child, SIGTERM);
      waitpid(child, nullptr, 0);
    }
    reader->set_listener(nullptr);
  }
  return stats(rtt);
}

std::string binDir() {
  char buffer[4096];
  const ssize_t n = readlink("/proc/self/exe", buffer, sizeof buffer - 1);
  std::string path(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
  return path.substr(0, path.find_last_of('/'));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bench_dds: lockstep steps/s and per-step latency of a distributed run (herd_launch) "
      "beside the bare DDS round trip of the project's types, measured in the same run."};
  std::string scenario_path = "scenarios/paper.yaml";
  int domain = 90;
  int iterations = 5000;
  std::string echo_id;
  app.add_option("SCENARIO", scenario_path, "scenario YAML file");
  app.add_option("--domain", domain, "first of the two DDS domain ids used")->check(CLI::Range(0, 231));
  app.add_option("--iterations", iterations, "round trips of the floor")->check(CLI::Range(100, 10000000));
  app.add_option("--echo", echo_id, "internal: the echo side of the floor, as this agent id");
  std::string security_dir;
  app.add_option("--security", security_dir,
                 "DDS Security keystore (tools/security/make-keys.sh): both the floor and the run secured")
      ->check(CLI::ExistingDirectory);
  herding::dds::Reliability reliability = herding::dds::Reliability::kBestEffort;
  herding::agents::addReliabilityOption(app, reliability, "both the floor's and the run's per-step readers",
                                        "best-effort, as herd_launch");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!echo_id.empty()) return echo(domain, echo_id, security_dir, reliability);
  herding::core::Scenario scenario;
  if (!herding::core::loadScenarioOrReport(scenario_path, scenario, std::cerr)) return 2;
  const std::string bin = binDir();
  const Stats floor = floorRoundTrip(domain, scenario, iterations, bin + "/bench_dds", security_dir, reliability);

  const std::string command = bin + "/herd_launch '" + scenario_path + "' --domain " + std::to_string(domain + 1) +
                              (security_dir.empty() ? "" : " --security '" + security_dir + "'") + " --reliability " +
                              herding::dds::toString(reliability) + " --resources 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return 2;
  std::string output;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  std::smatch m;
  const std::regex line(
      R"(([0-9]+) steps in ([0-9.e+]+) s \(([0-9.e+]+) steps/s\), step latency median ([0-9.e+]+) us, p99 ([0-9.e+]+) us)");
  if (!std::regex_search(output, m, line)) {
    std::cerr << "bench_dds: the distributed run did not report its timing (exit " << status << "):\n" << output;
    return 1;
  }
  const double steps_per_s = std::stod(m[3]);
  const double median = std::stod(m[4]);
  const double p99 = std::stod(m[5]);
  std::smatch joined;
  const bool have_join = std::regex_search(output, joined, std::regex(R"(all [0-9]+ agents joined in ([0-9.e+]+) s)"));
  // herd_launch --resources: "resources <name> <max RSS MB> <CPU s>" per process.
  double world_rss = 0, world_cpu = 0, agent_rss_max = 0, agent_cpu_sum = 0;
  int agents = 0;
  const std::regex resource(R"(herd_launch: resources (\S+) ([0-9.]+) MB ([0-9.]+) s)");
  for (auto it = std::sregex_iterator(output.begin(), output.end(), resource); it != std::sregex_iterator(); ++it) {
    const double rss = std::stod((*it)[2]), cpu = std::stod((*it)[3]);
    if ((*it)[1] == "world") {
      world_rss = rss;
      world_cpu = cpu;
    } else {
      agent_rss_max = std::max(agent_rss_max, rss);
      agent_cpu_sum += cpu;
      ++agents;
    }
  }
  std::printf("scenario %s, %d defender processes + attacker + world, lockstep, %s, this machine\n",
              scenario.name.c_str(), scenario.defenderCount(),
              security_dir.empty() ? "no DDS Security" : "DDS Security (encrypted, access control)");
  std::printf("%-42s %12s %12s %12s\n", "", "steps/s", "median us", "p99 us");
  const std::string floor_name = "bare DDS floor (1 state out, " + std::to_string(scenario.agentCount()) + " replies)";
  std::printf("%-42s %12.0f %12.1f %12.1f\n", floor_name.c_str(), floor.per_second, floor.median_us, floor.p99_us);
  std::printf("%-42s %12.0f %12.1f %12.1f\n", "distributed lockstep step (herd_launch)", steps_per_s, median, p99);
  std::printf("lockstep step / floor round trip (median): %.2fx\n", median / floor.median_us);
  if (have_join) std::printf("discovery: every agent joined %.2f s after the world started\n", std::stod(joined[1]));
  if (agents > 0) {
    std::printf(
        "memory: world %.1f MB, largest agent %.1f MB (max RSS); CPU: world %.2f s, agents %.2f s each on average\n",
        world_rss, agent_rss_max, world_cpu, agent_cpu_sum / agents);
  }
  return 0;
}
