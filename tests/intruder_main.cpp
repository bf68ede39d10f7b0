// A participant that tries to take over defender AS_ID, for the security tests. It counts the
// project's endpoints it discovers, reads the world state when it can (to copy AS_ID's owner and
// answer the current step, a perfect impersonation), and floods commands for AS_ID with a huge
// velocity for SECONDS from the moment its writer first matched a reader. It waits for that match
// 20 s at most with an identity (secured handshakes take seconds on a loaded machine), SECONDS
// without one (it never matches a secured run) or without a writer (access control refused it). With KEYSTORE IDENTITY
// it holds that identity; PARTITION is where it writes: the partition of that agent id (its roster token in a secured
// run; default AS_ID's). It prints one summary line; refusals by access control are reported, not fatal.
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "agents/dds/dds_entities.h"
#include "agents/dds/roster.h"
#include "herding.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

// Endpoints of other participants on the project's topics.
class EndpointCounter : public fdds::DomainParticipantListener {
 public:
  std::atomic<int> writers{0}, readers{0};
  void setSelf(const rtps::GuidPrefix_t& self) {
    std::lock_guard<std::mutex> lock(mutex_);
    self_ = self;
  }
  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status == rtps::WriterDiscoveryInfo::DISCOVERED_WRITER &&
        theirs(info.info.guid(), info.info.topicName().to_string()))
      ++writers;
  }
  void on_subscriber_discovery(fdds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status == rtps::ReaderDiscoveryInfo::DISCOVERED_READER &&
        theirs(info.info.guid(), info.info.topicName().to_string()))
      ++readers;
  }

 private:
  bool theirs(const rtps::GUID_t& guid, const std::string& topic) {
    std::lock_guard<std::mutex> lock(mutex_);
    return guid.guidPrefix != self_ && topic.rfind("herding/", 0) == 0;
  }
  std::mutex mutex_;
  rtps::GuidPrefix_t self_;
};

}  // namespace

int main(int argc, char** argv) {
  namespace dds = herding::dds;
  namespace msg = herding::msg;
  if (argc != 4 && argc != 6 && argc != 7) {
    std::cerr << "usage: intruder DOMAIN AS_ID SECONDS [KEYSTORE IDENTITY [PARTITION]]\n";
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const std::string as_id = argv[2];
  const double seconds = std::atof(argv[3]);
  const std::string keystore = argc >= 6 ? argv[4] : "";
  const std::string identity = argc >= 6 ? argv[5] : "";
  const std::string partition_of = argc == 7 ? argv[6] : as_id;
  EndpointCounter counter;
  try {
    const herding::dds::Roster roster(keystore);
    const std::string partition = roster.partitionOf(partition_of);
    // The counter listens from the participant's first moment: it misses no endpoint.
    dds::Participant participant(domain, "intruder", roster.securityFilesOf(identity), &counter);
    counter.setSelf(participant.get()->guid().guidPrefix);  // before our own endpoints exist
    fdds::DataReader* state_reader = nullptr;
    try {
      state_reader = participant.createReader(dds::TopicKind::kWorldState);
    } catch (const dds::DdsError& e) {
      std::cout << "intruder: " << e.what() << "\n";
    }
    fdds::DataWriter* writer = nullptr;
    try {
      writer = participant.createWriter(dds::TopicKind::kCommand, partition);
    } catch (const dds::DdsError& e) {
      std::cout << "intruder: " << e.what() << "\n";
    }
    msg::Command command;
    command.agent_id(as_id);
    command.owner(0xbad);
    command.step(-1);
    command.velocity().x(1e6);
    command.velocity().y(-1e6);
    long states = 0, written = 0;
    msg::WorldState state;
    fdds::SampleInfo info;
    std::unique_ptr<dds::DataWaiter> waiter;
    if (state_reader) waiter = std::make_unique<dds::DataWaiter>(state_reader);
    const auto span =
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
    auto until = std::chrono::steady_clock::now() + (keystore.empty() || !writer ? span : std::chrono::seconds(20));
    bool matched = false;
    long written_matched = 0;
    while (std::chrono::steady_clock::now() < until) {
      if (writer && !matched) {
        fdds::PublicationMatchedStatus status;
        writer->get_publication_matched_status(status);
        if (status.current_count > 0) {
          matched = true;
          until = std::chrono::steady_clock::now() + span;
        }
      }
      // Once matched, answer the current state again and again, racing the real d1: the world
      // keeps the last answer it gets before the step's last agent answers. One answer per state
      // (5 ms pacing) lost every race in a CI run; a flood wins a good share of them.
      const auto pace = matched ? std::chrono::microseconds(100) : std::chrono::microseconds(5000);
      if (waiter)
        waiter->wait(pace);
      else
        std::this_thread::sleep_for(pace);
      while (state_reader && state_reader->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        ++states;
        command.run_id(state.run_id());
        command.step(state.step());
        for (const auto& a : state.agents()) {
          if (a.id() == as_id) command.owner(a.owner());  // pose as the real process
        }
      }
      // And the next few steps too: a world keeps answers up to 64 steps ahead (another world's,
      // after a takeover) and applies one when it gets there, so a pre-answer wins each step the
      // real d1 answers last, even when this process reads the states late (16 ahead). (With the
      // world on UDP the intruder read states late, and its answers to them alone lost every race
      // in a CI run.)
      const std::int64_t current = command.step();
      for (int ahead = 0; writer && ahead <= (matched && current >= 0 ? 16 : 0); ++ahead) {
        command.step(current + ahead);
        if (writer->write(&command)) {
          ++written;
          written_matched += matched ? 1 : 0;
        }
      }
      command.step(current);
    }
    participant.get()->set_listener(nullptr);
    std::cout << "intruder: discovered " << counter.writers << " writers and " << counter.readers
              << " readers of herding topics; read " << states << " world states; wrote " << written << " commands as "
              << as_id << " in partition '" << partition << "' (" << written_matched << " once matched)\n";
  } catch (const std::exception& e) {
    std::cerr << "intruder: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
