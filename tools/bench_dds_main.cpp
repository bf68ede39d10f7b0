// bench_dds: the distributed lockstep run of a scenario beside the bare DDS floor, measured in the
// same run: a round trip of the project's own types between two processes (one world state out,
// one command back), with the same QoS and transports the agents use.
#include <CLI/CLI.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "agents/dds_entities.h"
#include "agents/translators.h"
#include "common/scenario_loader.h"
#include "common/world.h"
#include "herding.h"

namespace {

namespace dds = herding::dds;
namespace msg = herding::msg;
using Clock = std::chrono::steady_clock;

// The echo side: answers every world state with a command for its step.
int echo(int domain, const std::string& security_dir) {
  dds::Participant participant(domain, "bench_echo", dds::securityFilesIn(security_dir, "d1"));
  auto* reader = participant.createReader(dds::TopicKind::kWorldState);
  auto* writer = participant.createWriter(dds::TopicKind::kCommand, "d1");
  dds::DataWaiter waiter(reader);
  msg::WorldState state;
  msg::Command command;
  command.agent_id("d1");
  eprosima::fastdds::dds::SampleInfo info;
  const auto give_up = Clock::now() + std::chrono::seconds(120);
  while (Clock::now() < give_up) {
    waiter.wait(std::chrono::milliseconds(200));
    while (reader->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (state.phase() == msg::PHASE_FINISHED) return 0;
      command.step(state.step());
      writer->write(&command);
    }
  }
  return 1;
}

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
// With a keystore, ping holds the world's identity and echo d1's: the rights they need.
Stats floorRoundTrip(int domain, const herding::core::Scenario& scenario, int iterations,
                     const std::string& self, const std::string& security_dir) {
  const pid_t child = fork();
  if (child == 0) {
    const std::string dom = std::to_string(domain);
    if (security_dir.empty()) {
      execl(self.c_str(), self.c_str(), "--echo", "--domain", dom.c_str(), static_cast<char*>(nullptr));
    } else {
      execl(self.c_str(), self.c_str(), "--echo", "--domain", dom.c_str(), "--security",
            security_dir.c_str(), static_cast<char*>(nullptr));
    }
    _exit(127);
  }
  std::vector<double> rtt;
  {
    dds::Participant participant(domain, "bench_ping", dds::securityFilesIn(security_dir, "world"));
    auto* writer = participant.createWriter(dds::TopicKind::kWorldState);
    auto* reader = participant.createReader(dds::TopicKind::kCommand, {"d1"}, 1);
    dds::DataWaiter waiter(reader);
    herding::core::WorldState world = herding::core::initialState(scenario);
    msg::WorldState state;
    msg::Command command;
    eprosima::fastdds::dds::SampleInfo info;
    dds::StateExtras extras;
    const int warm_up = 200;
    for (int k = 0; k < iterations + warm_up; ++k) {
      world.step = k;
      dds::fillStateMessage(world, extras, state);
      const auto start = Clock::now();
      writer->write(&state);
      bool answered = false;
      auto resend = start + std::chrono::milliseconds(200);
      while (!answered) {
        waiter.wait(std::chrono::milliseconds(20));
        while (reader->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
          answered |= info.valid_data && command.step() == k;
        }
        if (!answered && Clock::now() > resend) {  // the echo is still discovering us
          writer->write(&state);
          resend = Clock::now() + std::chrono::milliseconds(200);
        }
      }
      if (k >= warm_up) rtt.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    }
    extras.phase = msg::PHASE_FINISHED;
    dds::fillStateMessage(world, extras, state);
    writer->write(&state);
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  }
  waitpid(child, nullptr, 0);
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
  CLI::App app{"bench_dds: lockstep steps/s and per-step latency of a distributed run (herd_launch) "
               "beside the bare DDS round trip of the project's types, measured in the same run."};
  std::string scenario_path = "scenarios/paper.yaml";
  int domain = 90;
  int iterations = 5000;
  bool echo_role = false;
  app.add_option("SCENARIO", scenario_path, "scenario YAML file");
  app.add_option("--domain", domain, "first of the two DDS domain ids used")->check(CLI::Range(0, 231));
  app.add_option("--iterations", iterations, "round trips of the floor")->check(CLI::Range(100, 10000000));
  app.add_flag("--echo", echo_role, "internal: the echo side of the floor");
  std::string security_dir;
  app.add_option("--security", security_dir,
                 "DDS Security keystore (tools/security/make-keys.sh): both the floor and the run secured")
      ->check(CLI::ExistingDirectory);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (echo_role) return echo(domain, security_dir);
  herding::core::Scenario scenario;
  if (!herding::core::loadScenarioOrReport(scenario_path, scenario, std::cerr)) return 2;
  const std::string bin = binDir();
  const Stats floor = floorRoundTrip(domain, scenario, iterations, bin + "/bench_dds", security_dir);

  const std::string command = bin + "/herd_launch '" + scenario_path + "' --domain " +
                              std::to_string(domain + 1) +
                              (security_dir.empty() ? "" : " --security '" + security_dir + "'") + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return 2;
  std::string output;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  std::smatch m;
  const std::regex line(R"(([0-9]+) steps in ([0-9.e+]+) s \(([0-9.e+]+) steps/s\), step latency median ([0-9.e+]+) us, p99 ([0-9.e+]+) us)");
  if (!std::regex_search(output, m, line)) {
    std::cerr << "bench_dds: the distributed run did not report its timing (exit " << status << "):\n" << output;
    return 1;
  }
  const double steps_per_s = std::stod(m[3]);
  const double median = std::stod(m[4]);
  const double p99 = std::stod(m[5]);
  std::printf("scenario %s, %d defender processes + attacker + world, lockstep, %s, this machine\n",
              scenario.name.c_str(), scenario.defenderCount(),
              security_dir.empty() ? "no DDS Security" : "DDS Security (encrypted, access control)");
  std::printf("%-42s %12s %12s %12s\n", "", "steps/s", "median us", "p99 us");
  std::printf("%-42s %12.0f %12.1f %12.1f\n", "bare DDS round trip (1 state out, 1 reply)",
              floor.per_second, floor.median_us, floor.p99_us);
  std::printf("%-42s %12.0f %12.1f %12.1f\n", "distributed lockstep step (herd_launch)",
              steps_per_s, median, p99);
  std::printf("lockstep step / floor round trip (median): %.2fx (goal <= 2x)\n", median / floor.median_us);
  return 0;
}
