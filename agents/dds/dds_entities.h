#pragma once
// RAII owner of one DDS domain participant and everything created from it, with the project's
// topics and explicit QoS (docs/architecture.md). One participant per process.
#include <fastdds/rtps/common/Locator.h>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "agents/dds/reliability.h"
#include "agents/dds/security_files.h"

namespace herding::dds {

namespace fdds = eprosima::fastdds::dds;

inline const char* kScenarioTopic = "herding/scenario";
inline const char* kWorldStateTopic = "herding/world_state";
inline const char* kCommandTopic = "herding/command";
inline const char* kDiagnosticsTopic = "herding/diagnostics";

// The partition wildcard: every agent's partition (commands, diagnostics).
inline const char* kAnyAgentPartition = "*";

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Who is writing, for the QoS choices that depend on it.
enum class TopicKind { kScenario, kWorldState, kCommand, kDiagnostics };

// Written by each agent into its own partition, keyed by agent id (commands, diagnostics); the
// others are the world's, in the default partition.
constexpr bool perAgent(TopicKind kind) { return kind == TopicKind::kCommand || kind == TopicKind::kDiagnostics; }

// Whom a participant announces itself to in SIMPLE discovery. The standard is everyone (the
// domain's multicast group), so every participant of a domain matches every other one: with 100
// agents on 2 cores that mesh alone kept the machine saturated for minutes and the lockstep never
// started (docs/performance.md, "Agents never meet"). Agents need the world and the tools, never one
// another: they announce only to participants they have heard from, which the world and the tools
// reach by announcing to everyone.
enum class Announce {
  kToEveryone,    // the world and the tools
  kToThoseHeard,  // agents
};

class Participant {
 public:
  // Joins `domain`. Throws DdsError when the middleware refuses. With `security`, the participant
  // authenticates with those files, is held to their permissions and encrypts what it sends; the
  // files are checked first (SecurityError names the file and what is wrong).
  // `listener` hears of discovery from the first moment (set later, it could miss a peer).
  // With a discovery server (ROS_DISCOVERY_SERVER) or an XML profile that sets initial peers,
  // `announce` is left to them; secured participants announce to everyone.
  // `Transport::kUdpOnly`: no shared-memory transport (a standby world: a peer killed inside a
  // write into a shared-memory port holds its lock, and every writer into it waits for Fast DDS's
  // 1 s health check, again and again; over UDP a dead peer blocks nobody). An XML profile that
  // sets its own transports keeps them.
  enum class Transport { kDefault, kUdpOnly };
  Participant(int domain, const std::string& name, const std::optional<SecurityFiles>& security = std::nullopt,
              fdds::DomainParticipantListener* listener = nullptr, Announce announce = Announce::kToEveryone,
              Transport transport = Transport::kDefault);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // A writer on the topic with the project's QoS for it, in `partition` ("" for the default one).
  // `depth` > 1 keeps more samples for repair (a recorder or player under load). `readers`: how
  // many readers it will have, for its heartbeat period (see heartbeatPeriodFor).
  // `History::kKeepAll` (a player): nothing unacknowledged is ever dropped; at `depth`
  // unacknowledged samples a write blocks up to kBlockingWrite and then fails, for the caller to retry.
  // A keep-all writer holds one instance (one agent on keyed topics).
  enum class History { kKeepLast, kKeepAll };
  static constexpr std::chrono::milliseconds kBlockingWrite{200};
  fdds::DataWriter* createWriter(TopicKind kind, const std::string& partition = "", int depth = 1, int readers = 1,
                                 History history = History::kKeepLast);
  // A reader on the topic; `partitions` empty means the default partition. `capacity` bounds the
  // instances of keyed topics (Fast DDS 2.9 defaults to 10, which silently drops an 11th agent).
  // `keep_all` is for recorders: every sample is kept until taken (bounded by 100,000).
  // `reliability` applies to the per-step topics (world state, command); the scenario is always
  // reliable, diagnostics always best effort.
  fdds::DataReader* createReader(TopicKind kind, const std::vector<std::string>& partitions = {}, int capacity = 1,
                                 bool keep_all = false, Reliability reliability = Reliability::kReliable);
  // Deletes a reader of createReader and its subscriber. Waits for a listener callback under way
  // (Fast DDS 2.9's set_listener(nullptr) does not): after it, no callback reaches the listener.
  void deleteReader(fdds::DataReader* reader);

  fdds::DomainParticipant* get() const { return participant_; }

 private:
  fdds::Topic* topic(TopicKind kind);

  fdds::DomainParticipant* participant_ = nullptr;
  std::vector<fdds::Topic*> topics_;  // by TopicKind
  bool secured_ = false;
  // The multicast group world-state readers also listen on (dds_entities.cpp), where it applies.
  std::optional<eprosima::fastrtps::rtps::Locator_t> state_group_;
};

// Waits on a reader's data-available status, the WaitSet way (no polling loop).
class DataWaiter {
 public:
  explicit DataWaiter(fdds::DataReader* reader);
  ~DataWaiter();
  DataWaiter(const DataWaiter&) = delete;
  DataWaiter& operator=(const DataWaiter&) = delete;
  // True when data may be available, false on timeout.
  bool wait(std::chrono::nanoseconds timeout);

 private:
  fdds::DataReader* reader_;
  fdds::WaitSet waitset_;
};

// The RTPS heartbeat period of a reliable writer with `readers` readers: 10 ms (a lost sample is
// repaired within a lockstep step or two), but at most about 1,000 heartbeats a second in all.
// While any reader has not acknowledged a sample, the writer heartbeats every reader, holding its
// lock: 101 readers every 10 ms keep the event thread busy and the receive thread waiting on that
// lock, so the run makes no step at all (docs/performance.md, "N = 100 on 2 cores").
std::chrono::milliseconds heartbeatPeriodFor(int readers);

}  // namespace herding::dds
