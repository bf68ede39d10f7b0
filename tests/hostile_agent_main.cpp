// A misbehaving agent for the tests: takes a defender's id and answers every state, but sends a
// non-finite velocity on every third step and, once, an answer to a step that was never published.
// With `mute` it only ever repeats its join request.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <string>

#include "agents/dds/dds_entities.h"
#include "herding.h"

namespace {
constexpr unsigned long long kOwner = 0x5eed;
constexpr long long kJoinRequestStep = -1;

bool holdsId(const herding::msg::WorldState& state, const std::string& id, unsigned long long owner) {
  for (const herding::msg::AgentStatus& a : state.agents()) {
    if (a.id() == id) return a.owner() == owner;
  }
  return false;
}
}  // namespace

int main(int argc, char** argv) {
  namespace dds = herding::dds;
  namespace msg = herding::msg;
  if (argc != 3 && argc != 4) {
    std::cerr << "usage: hostile_agent DOMAIN ID [mute]\n";
    return 2;
  }
  // mute: joins and keeps saying it is there, but never answers a state.
  const bool mute = argc == 4 && std::string(argv[3]) == "mute";
  const int domain = std::atoi(argv[1]);
  const std::string id = argv[2];
  dds::Participant participant(domain, "hostile_" + id);
  auto* scenario_reader = participant.createReader(dds::TopicKind::kScenario);
  auto* state_reader = participant.createReader(dds::TopicKind::kWorldState);
  auto* writer = participant.createWriter(dds::TopicKind::kCommand, id);
  dds::DataWaiter scenario_waiter(scenario_reader), state_waiter(state_reader);
  msg::ScenarioDescription scenario;
  eprosima::fastdds::dds::SampleInfo info;
  const auto start = std::chrono::steady_clock::now();
  while (scenario_reader->take_next_sample(&scenario, &info) != ReturnCode_t::RETCODE_OK || !info.valid_data) {
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(20)) return 3;
    scenario_waiter.wait(std::chrono::milliseconds(100));
  }
  msg::Command command;
  command.agent_id(id);
  command.run_id(scenario.run_id());
  command.owner(kOwner);
  command.step(kJoinRequestStep);
  writer->write(&command);
  msg::WorldState state;
  std::int64_t answered = -1;
  bool sent_future = false;
  while (true) {
    state_waiter.wait(std::chrono::milliseconds(200));
    bool have = false;
    while (state_reader->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && state.run_id() == scenario.run_id()) have = true;
    }
    if (!have) {
      writer->write(&command);  // the last command again, as a heartbeat
      continue;
    }
    if (state.phase() == msg::PHASE_FINISHED) return 0;
    // The join request again until the world names us the owner of our id (the wire contract,
    // idl/herding.idl): the world's command reader may match our writer only after our first
    // requests, and those are lost (VOLATILE). Mute, it never stops asking.
    if (mute || !holdsId(state, id, kOwner)) {
      command.step(kJoinRequestStep);
      writer->write(&command);
      continue;
    }
    if (state.phase() != msg::PHASE_RUNNING || state.step() == answered) continue;
    answered = state.step();
    if (!sent_future && answered == 10) {
      command.step(answered + 1000);  // an answer to a state never published
      writer->write(&command);
      sent_future = true;
    }
    const double bad = std::numeric_limits<double>::quiet_NaN();
    command.step(answered);
    command.velocity().x(answered % 3 == 0 ? bad : 0.0);
    command.velocity().y(0.0);
    writer->write(&command);
  }
}
