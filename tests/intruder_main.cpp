// A participant that tries to take over defender AS_ID, for the security tests. It counts the
// project's endpoints it discovers, reads the world state when it can (to copy AS_ID's owner and
// answer the current step), and floods commands for AS_ID with a huge velocity for SECONDS from the
// moment its writer first matched a reader. It waits for that match 20 s at most with an identity,
// SECONDS without one (it never matches a secured run) or without a writer (access control refused
// it). With KEYSTORE IDENTITY it holds that identity; PARTITION is where it writes: the partition of
// that agent id (its roster token in a secured run; default AS_ID's). It prints one summary line;
// refusals by access control are reported, not fatal.
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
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

// The command line: intruder DOMAIN AS_ID SECONDS [KEYSTORE IDENTITY [PARTITION]].
struct IntruderOptions {
  int domain = 0;
  std::string as_id;
  double seconds = 0.0;
  std::string keystore, identity, partition_of;
};

std::optional<IntruderOptions> parseOptions(int argc, char** argv) {
  if (argc != 4 && argc != 6 && argc != 7) return std::nullopt;
  IntruderOptions options;
  options.domain = std::atoi(argv[1]);
  options.as_id = argv[2];
  options.seconds = std::atof(argv[3]);
  options.keystore = argc >= 6 ? argv[4] : "";
  options.identity = argc >= 6 ? argv[5] : "";
  options.partition_of = argc == 7 ? argv[6] : options.as_id;
  return options;
}

// An entity access control refuses is reported and left out (null), not fatal.
template <typename Create>
auto createOrReport(Create create) -> decltype(create()) {
  try {
    return create();
  } catch (const herding::dds::DdsError& e) {
    std::cout << "intruder: " << e.what() << "\n";
    return nullptr;
  }
}

// Reads the world's states and floods commands for one agent that copy its owner and step.
class Flooder {
 public:
  Flooder(fdds::DataReader* state_reader, fdds::DataWriter* writer, const std::string& as_id)
      : state_reader_(state_reader), writer_(writer), as_id_(as_id) {
    if (state_reader_) waiter_ = std::make_unique<herding::dds::DataWaiter>(state_reader_);
    command_.agent_id(as_id);
    command_.owner(0xbad);
    command_.step(-1);
    command_.velocity().x(1e6);
    command_.velocity().y(-1e6);
  }

  // Floods for `span` from the writer's first match, waiting `match_deadline` for that match.
  void run(std::chrono::steady_clock::duration span, std::chrono::steady_clock::duration match_deadline) {
    auto until = std::chrono::steady_clock::now() + match_deadline;
    while (std::chrono::steady_clock::now() < until) {
      if (!matched_ && writerMatched()) {
        matched_ = true;
        until = std::chrono::steady_clock::now() + span;
      }
      // Once matched, answer again and again: the world keeps the last answer it gets before the
      // step's last agent answers, so a flood wins a share of the races against the real agent.
      waitForStates(matched_ ? std::chrono::microseconds(100) : std::chrono::microseconds(5000));
      readStates();
      writeAnswers();
    }
  }

  long states() const { return states_; }
  long written() const { return written_; }
  long writtenMatched() const { return written_matched_; }

 private:
  bool writerMatched() const {
    if (!writer_) return false;
    fdds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return status.current_count > 0;
  }

  void waitForStates(std::chrono::microseconds pace) {
    if (waiter_)
      waiter_->wait(pace);
    else
      std::this_thread::sleep_for(pace);
  }

  // Copies the current step and the agent's owner: a perfect impersonation.
  void readStates() {
    herding::msg::WorldState state;
    fdds::SampleInfo info;
    while (state_reader_ && state_reader_->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ++states_;
      command_.run_id(state.run_id());
      command_.step(state.step());
      for (const auto& a : state.agents()) {
        if (a.id() == as_id_) command_.owner(a.owner());
      }
    }
  }

  // The current step and, once matched, the next 16: a world keeps answers up to 64 steps ahead
  // and applies one when it gets there, so a pre-answer also wins when this process reads late.
  void writeAnswers() {
    if (!writer_) return;
    const std::int64_t current = command_.step();
    const int ahead_most = matched_ && current >= 0 ? 16 : 0;
    for (int ahead = 0; ahead <= ahead_most; ++ahead) {
      command_.step(current + ahead);
      if (writer_->write(&command_)) {
        ++written_;
        written_matched_ += matched_ ? 1 : 0;
      }
    }
    command_.step(current);
  }

  fdds::DataReader* state_reader_;
  fdds::DataWriter* writer_;
  std::string as_id_;
  std::unique_ptr<herding::dds::DataWaiter> waiter_;
  herding::msg::Command command_;
  bool matched_ = false;
  long states_ = 0, written_ = 0, written_matched_ = 0;
};

int runIntruder(const IntruderOptions& options) {
  namespace dds = herding::dds;
  EndpointCounter counter;
  const dds::Roster roster(options.keystore);
  const std::string partition = roster.partitionOf(options.partition_of);
  // The counter listens from the participant's first moment: it misses no endpoint.
  dds::Participant participant(options.domain, "intruder", roster.securityFilesOf(options.identity), &counter);
  counter.setSelf(participant.get()->guid().guidPrefix);  // before our own endpoints exist
  fdds::DataReader* state_reader =
      createOrReport([&] { return participant.createReader(dds::TopicKind::kWorldState); });
  fdds::DataWriter* writer =
      createOrReport([&] { return participant.createWriter(dds::TopicKind::kCommand, partition); });
  Flooder flooder(state_reader, writer, options.as_id);
  const auto span =
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(options.seconds));
  // Secured handshakes take seconds on a loaded machine; an unsecured or refused one never matches.
  const bool may_match = !options.keystore.empty() && writer;
  flooder.run(span, may_match ? std::chrono::seconds(20) : span);
  participant.get()->set_listener(nullptr);
  std::cout << "intruder: discovered " << counter.writers << " writers and " << counter.readers
            << " readers of herding topics; read " << flooder.states() << " world states; wrote " << flooder.written()
            << " commands as " << options.as_id << " in partition '" << partition << "' (" << flooder.writtenMatched()
            << " once matched)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const auto options = parseOptions(argc, argv);
  if (!options) {
    std::cerr << "usage: intruder DOMAIN AS_ID SECONDS [KEYSTORE IDENTITY [PARTITION]]\n";
    return 2;
  }
  try {
    return runIntruder(*options);
  } catch (const std::exception& e) {
    std::cerr << "intruder: " << e.what() << "\n";
    return 2;
  }
}
