#include "agents/dds/dds_entities.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <random>
#include <type_traits>

#include <fastrtps/utils/IPLocator.h>

#include "common/protocol/run_protocol.h"
#include "herdingPubSubTypes.h"

namespace herding::dds {

namespace {

eprosima::fastrtps::Duration_t duration(std::chrono::milliseconds ms) {
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ms.count() / 1000),
                                        static_cast<uint32_t>((ms.count() % 1000) * 1000000));
}

// The command writers' liveliness lease: the run protocol's silence limit (common/protocol/run_protocol.h).
constexpr auto kLease = std::chrono::milliseconds(static_cast<int>(core::kSilenceLimit * 1000));
// Reliable repair: a lost sample is asked again within this period, not the default 3 s (10 ms:
// 68 steps/s at 10% packet loss, against 41 with 25 ms and 25 with 50 ms; docs/reliability.md).
constexpr std::chrono::milliseconds kHeartbeat{10};
// Room for 400 participants of one domain on one host (RTPS ports of domain d, participant k:
// 7400 + 250 d + 10 + 2 k; past 250 they borrow the next domain's unicast range, which is harmless).
constexpr std::uint32_t kPortMutationTries = 400;
// Where agents send their own announcements before they have heard from anyone: the domain's
// discovery multicast group on port offset 2, which no RTPS well-known port uses (offsets 0, 1, 10,
// 11) and nothing listens to. SIMPLE discovery always announces to some initial peer; this one
// reaches nobody, so an agent is found only by answering the participants it hears.
constexpr const char* kDiscoveryGroup = "239.255.0.1";
constexpr std::uint32_t kUnheardPortOffset = 2;
// The world announces itself this often: an agent started after the world's first announcements
// finds it at the next one (the default 3 s would hold a restarted agent's rejoin that long).
constexpr std::chrono::milliseconds kEveryoneAnnouncementPeriod{500};

// The world state reaches every reader on one host or segment with one send (issue 25): its readers
// also listen on this multicast group, at the domain's user-multicast port (RTPS offset d2 = 1).
// Only where discovery itself is multicast (SIMPLE, no initial peers, no discovery server, over
// UDPv4) and not secured; HERDING_MULTICAST_STATES=0 turns it off (docs/architecture.md).
constexpr const char* kStateGroup = "239.255.0.2";
constexpr std::uint32_t kStateGroupPortOffset = 1;

// Fast DDS's builtin transports, or UDPv4 among an XML profile's (docker/fastdds_udp.xml) or ours.
bool carriesUdp(const fdds::DomainParticipantQos& qos) {
  if (qos.transport().use_builtin_transports) return true;
  for (const auto& t : qos.transport().user_transports) {
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t)) return true;
  }
  return false;
}

// HERDING_MULTICAST_STATES: unset, empty or 1 multicast states (where they apply), 0 unicast only.
bool multicastStatesWanted() {
  const char* v = std::getenv("HERDING_MULTICAST_STATES");
  const std::string value = v == nullptr ? "" : v;
  if (value.empty() || value == "1") return true;
  if (value == "0") return false;
  throw DdsError("HERDING_MULTICAST_STATES is '" + value + "': 1 (multicast world states, the default) or 0 (unicast)");
}

// A participant starts from a random free slot, not Fast DDS's lowest free one, so a process
// restarted after a kill -9 does not get the dead one's ports, into which its peers would go on
// writing until the dead port's health check fails (docs/reliability.md, "Restart"). Slots stay
// below kRandomSlots, so ports 7410 + 250 d + 2 k + 1 stay inside the domain's range.
constexpr std::uint32_t kRandomSlots = 120;

// The first RTPS port of `domain` (7400 + 250 d by default); the others are offsets from it.
std::uint32_t domainPortBase(const eprosima::fastrtps::rtps::PortParameters& port, int domain) {
  return port.portBase + port.domainIDGain * static_cast<std::uint32_t>(domain);
}

// Fast DDS's shared-memory port files are named after the port number (as the UDP ports).
bool sharedMemoryPortExists(std::uint32_t port) {
  std::error_code ec;
  return std::filesystem::exists("/dev/shm/fastrtps_port" + std::to_string(port), ec) ||
         std::filesystem::exists("/dev/shm/fastdds_port" + std::to_string(port), ec);
}

bool udpPortFree(std::uint32_t port) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_ANY);
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool free = bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  close(fd);
  return free;
}

// A random slot whose two unicast ports are free now, with no shared-memory port left of them by a
// killed process (its peers may still write there), or -1 for Fast DDS's own choice. Another
// process may still take it first: then Fast DDS moves on to the next free one as before.
std::int32_t randomFreeSlot(const eprosima::fastrtps::rtps::PortParameters& port, int domain) {
  const std::uint32_t base = domainPortBase(port, domain);
  if (base + port.offsetd3 >= 65535 || port.participantIDGain == 0) return -1;
  const std::uint32_t slots =
      std::min<std::uint32_t>(kRandomSlots, (65535 - base - port.offsetd3) / port.participantIDGain + 1);
  std::random_device device;
  std::uniform_int_distribution<std::uint32_t> pick(0, slots - 1);
  for (int tries = 0; tries < 32; ++tries) {
    const std::uint32_t k = pick(device);
    const std::uint32_t metatraffic = base + port.offsetd1 + port.participantIDGain * k;
    const std::uint32_t user = base + port.offsetd3 + port.participantIDGain * k;
    if (udpPortFree(metatraffic) && udpPortFree(user) && !sharedMemoryPortExists(metatraffic) &&
        !sharedMemoryPortExists(user)) {
      return static_cast<std::int32_t>(k);
    }
  }
  return -1;
}

// Announce::kToThoseHeard, unless discovery is configured elsewhere (a discovery server from the
// environment, initial peers from an XML profile) or the participant is secured: secured
// participants keep the standard announcements (docs/architecture.md, "Discovery").
void announceOnlyToThoseHeard(int domain, bool secured, fdds::DomainParticipantQos& qos) {
  auto& builtin = qos.wire_protocol().builtin;
  if (secured || std::getenv("ROS_DISCOVERY_SERVER") != nullptr ||
      builtin.discovery_config.discoveryProtocol != eprosima::fastrtps::rtps::DiscoveryProtocol::SIMPLE ||
      !builtin.initialPeersList.empty()) {
    return;
  }
  eprosima::fastrtps::rtps::Locator_t nobody;
  nobody.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(nobody, kDiscoveryGroup);
  nobody.port = domainPortBase(qos.wire_protocol().port, domain) + kUnheardPortOffset;
  builtin.initialPeersList.push_back(nobody);
}

// fastddsgen's types compute a sample's key in buffers of the type object (m_keyBuffer, m_md5),
// one per type and participant: two threads that write one topic at once (an agent's listener
// and its heartbeat thread) would share them, and a torn MD5 files a sample under a wrong
// instance. One lock per type object around the key.
template <typename GeneratedType>
class KeyLockedType : public GeneratedType {
 public:
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override {
    const std::lock_guard<std::mutex> lock(key_mutex_);
    return GeneratedType::getKey(data, handle, force_md5);
  }

 private:
  std::mutex key_mutex_;
};

template <typename GeneratedType>
fdds::TypeSupport keyLocked() {
  return fdds::TypeSupport(new KeyLockedType<GeneratedType>());
}

struct TopicSpec {
  const char* name;
  fdds::TypeSupport type;
};

TopicSpec spec(TopicKind kind) {
  switch (kind) {
    case TopicKind::kScenario: return {kScenarioTopic, keyLocked<msg::ScenarioDescriptionPubSubType>()};
    case TopicKind::kWorldState: return {kWorldStateTopic, keyLocked<msg::WorldStatePubSubType>()};
    case TopicKind::kCommand: return {kCommandTopic, keyLocked<msg::CommandPubSubType>()};
    case TopicKind::kDiagnostics: return {kDiagnosticsTopic, keyLocked<msg::DiagnosticsPubSubType>()};
  }
  throw DdsError("unknown topic kind");
}

// What writers offer; readers of the per-step topics may ask for less (Participant::createReader).
bool reliable(TopicKind kind) { return kind != TopicKind::kDiagnostics; }
bool perStep(TopicKind kind) { return kind == TopicKind::kWorldState || kind == TopicKind::kCommand; }
bool durable(TopicKind kind) { return kind == TopicKind::kScenario || kind == TopicKind::kWorldState; }

// What writers and readers of a topic share: reliability, durability, KEEP_LAST history,
// liveliness and no data sharing.
template <typename Qos>
void applyTopicQos(TopicKind kind, int depth, Qos& q) {
  q.reliability().kind = reliable(kind) ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = durable(kind) ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = std::max(1, depth);
  // The nodes judge each other by their own traffic (the run protocol's silence), not by DDS
  // liveliness. The agents' command writers offer a MANUAL_BY_TOPIC lease, asserted by the
  // commands they write at least every heartbeat anyway; no other endpoint has one and no reader
  // asks for one (compatible with any writer, and no timer restarted per sample). Why each choice:
  // docs/performance.md ("Liveliness traffic", "Best-effort readers").
  if (kind == TopicKind::kCommand && std::is_same_v<Qos, fdds::DataWriterQos>) {
    q.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = duration(kLease);
  } else {
    q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = eprosima::fastrtps::c_TimeInfinite;
  }
  // Our types are unbounded (strings, sequences): data sharing cannot apply; say so explicitly so
  // no fast_datasharing_* segment is ever made.
  q.data_sharing().off();
}

// The builtin plugins of OMG DDS Security, as Fast DDS 2.9 names their properties.
void applySecurity(const SecurityFiles& files, fdds::DomainParticipantQos& qos) {
  auto uri = [](const std::string& path) { return "file://" + std::filesystem::absolute(path).string(); };
  auto& p = qos.properties().properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files.identity_ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files.identity_certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(files.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(files.permissions_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(files.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(files.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  // Fast DDS built with statistics (Debian's) announces its host name, user and process id in
  // clear (fastdds.physical_data.*, filled in when present and empty): process ids in launch order
  // would say which participant is the world, a host name which robot. Absent, nothing is sent.
  p.erase(std::remove_if(p.begin(), p.end(),
                         [](const eprosima::fastrtps::rtps::Property& property) {
                           return property.name().rfind("fastdds.physical_data.", 0) == 0;
                         }),
          p.end());
}

}  // namespace

Participant::Participant(int domain, const std::string& name, const std::optional<SecurityFiles>& security,
                         fdds::DomainParticipantListener* listener, Announce announce, Transport transport) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Start from the default QoS so an XML profile (FASTRTPS_DEFAULT_PROFILES_FILE) still applies.
  // The profiles must be loaded first: create_participant loads them too, but only after our copy
  // of the default QoS was taken (before this, the UDP-only profile silently did not apply).
  factory->load_profiles();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(name);
  if (transport == Transport::kUdpOnly && qos.transport().use_builtin_transports) {
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  }
  // Announce a new participant quickly and often: a restarted agent is found (and rejoins) sooner.
  auto& announcements = qos.wire_protocol().builtin.discovery_config.initial_announcements;
  announcements.count = 10;
  announcements.period = eprosima::fastrtps::Duration_t(0, 50000000);
  // Fast DDS 2.9 numbers each participant 0 and moves its unicast ports up one participant slot
  // while they are taken, at most mutation_tries times: with the default 100, the 101st process
  // of a domain on one host would have no unicast port and hear from no one (docs/performance.md).
  qos.wire_protocol().builtin.mutation_tries = kPortMutationTries;
  if (qos.wire_protocol().participant_id < 0) {  // unless an XML profile chose it
    qos.wire_protocol().participant_id = randomFreeSlot(qos.wire_protocol().port, domain);
  }
  const auto& builtin = qos.wire_protocol().builtin;
  if (!security && multicastStatesWanted() && std::getenv("ROS_DISCOVERY_SERVER") == nullptr &&
      builtin.discovery_config.discoveryProtocol == eprosima::fastrtps::rtps::DiscoveryProtocol::SIMPLE &&
      builtin.initialPeersList.empty() && carriesUdp(qos)) {
    eprosima::fastrtps::rtps::Locator_t group;
    group.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(group, kStateGroup);
    group.port = domainPortBase(qos.wire_protocol().port, domain) + kStateGroupPortOffset;
    state_group_ = group;
  }
  if (announce == Announce::kToThoseHeard) {
    announceOnlyToThoseHeard(domain, security.has_value(), qos);
  } else {
    qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod =
        duration(kEveryoneAnnouncementPeriod);
  }
  if (security) {
    secured_ = true;
    checkSecurityFiles(*security);
    applySecurity(*security, qos);
  }
  participant_ =
      factory->create_participant(static_cast<fdds::DomainId_t>(domain), qos, listener, fdds::StatusMask::none());
  if (!participant_ && security) {
    throw SecurityError("security: the DDS Security plugins refused " + security->identity_certificate + " with " +
                        security->permissions + " (the middleware's messages above say why)");
  }
  if (!participant_) throw DdsError("cannot join DDS domain " + std::to_string(domain));
  for (TopicKind kind : {TopicKind::kScenario, TopicKind::kWorldState, TopicKind::kCommand, TopicKind::kDiagnostics}) {
    // The analyzer loses track of TypeSupport's shared_ptr count here (a false leak in libstdc++).
    // NOLINTNEXTLINE(clang-analyzer-cplusplus.NewDeleteLeaks)
    TopicSpec s = spec(kind);
    if (s.type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw DdsError(std::string("cannot register the type of ") + s.name);
    }
    fdds::Topic* t = participant_->create_topic(s.name, s.type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw DdsError(std::string("cannot create topic ") + s.name);
    topics_.push_back(t);
  }
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::topic(TopicKind kind) { return topics_.at(static_cast<std::size_t>(kind)); }

void Participant::deleteReader(fdds::DataReader* reader) {
  if (!reader) return;
  reader->set_listener(nullptr);
  auto* subscriber = const_cast<fdds::Subscriber*>(reader->get_subscriber());  // createReader's own
  subscriber->delete_datareader(reader);
  participant_->delete_subscriber(subscriber);
}

std::chrono::milliseconds heartbeatPeriodFor(int readers) {
  return std::max(kHeartbeat, std::chrono::milliseconds(std::max(0, readers)));
}

fdds::DataWriter* Participant::createWriter(TopicKind kind, const std::string& partition, int depth, int readers,
                                            History history) {
  fdds::PublisherQos pqos = fdds::PUBLISHER_QOS_DEFAULT;
  if (!partition.empty()) pqos.partition().push_back(partition.c_str());
  fdds::Publisher* publisher = participant_->create_publisher(pqos);
  if (!publisher) throw DdsError("cannot create a publisher");
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  applyTopicQos(kind, depth, q);
  q.reliable_writer_qos().times.heartbeatPeriod = duration(heartbeatPeriodFor(readers));
  if (history == History::kKeepAll) {
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_instances = 1;  // one instance: a player writes each agent from its own partition
    q.resource_limits().max_samples = std::max(1, depth);
    q.resource_limits().max_samples_per_instance = std::max(1, depth);
    q.resource_limits().allocated_samples = std::min(64, std::max(1, depth));
    q.reliability().max_blocking_time = duration(kBlockingWrite);
  }
  fdds::DataWriter* writer = publisher->create_datawriter(topic(kind), q);
  if (!writer) {
    throw DdsError(std::string("cannot create a writer on ") + topic(kind)->get_name() +
                   (partition.empty() ? "" : " in partition '" + partition + "'") +
                   (secured_ ? " (refused by access control: this identity's permissions do not allow it)" : ""));
  }
  return writer;
}

fdds::DataReader* Participant::createReader(TopicKind kind, const std::vector<std::string>& partitions, int capacity,
                                            bool keep_all, Reliability reliability) {
  fdds::SubscriberQos sqos = fdds::SUBSCRIBER_QOS_DEFAULT;
  for (const std::string& p : partitions) sqos.partition().push_back(p.c_str());
  fdds::Subscriber* subscriber = participant_->create_subscriber(sqos);
  if (!subscriber) throw DdsError("cannot create a subscriber");
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  applyTopicQos(kind, 1, q);
  // A best-effort reader of a reliable writer: no acknowledgments, no repair requests, no
  // heartbeats to it. With both ends best effort Fast DDS 2.9 falls back from shared memory to
  // UDP at 30 agents and more (docs/performance.md), so writers stay reliable and readers choose.
  if (reliability == Reliability::kBestEffort && perStep(kind)) {
    q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  }
  if (kind == TopicKind::kWorldState && state_group_) q.endpoint().multicast_locator_list.push_back(*state_group_);
  const int instances = std::max(1, capacity);
  q.resource_limits().max_instances = instances;
  q.resource_limits().max_samples_per_instance = 1;
  q.resource_limits().max_samples = instances;
  if (keep_all) {
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples = 100000;
    q.resource_limits().max_samples_per_instance = 100000 / instances;
    q.resource_limits().allocated_samples = 64;
  }
  fdds::DataReader* reader = subscriber->create_datareader(topic(kind), q);
  if (!reader) {
    throw DdsError(std::string("cannot create a reader on ") + topic(kind)->get_name() +
                   (secured_ ? " (refused by access control: this identity's permissions do not allow it)" : ""));
  }
  return reader;
}

DataWaiter::DataWaiter(fdds::DataReader* reader) : reader_(reader) {
  reader_->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset_.attach_condition(reader_->get_statuscondition());
}

DataWaiter::~DataWaiter() { waitset_.detach_condition(reader_->get_statuscondition()); }

bool DataWaiter::wait(std::chrono::nanoseconds timeout) {
  fdds::ConditionSeq active;
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout - s);
  return waitset_.wait(active, eprosima::fastrtps::Duration_t(static_cast<int32_t>(s.count()),
                                                              static_cast<uint32_t>(ns.count()))) ==
         ReturnCode_t::RETCODE_OK;
}

}  // namespace herding::dds
