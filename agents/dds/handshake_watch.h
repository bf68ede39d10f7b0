#pragma once
// Which secured peers this participant has discovered (their SPDP announcement, which travels in
// clear) but not authenticated: Fast DDS 2.9 now and then never completes the handshake of one
// pair of participants (docs/security.md), and only a fresh participant (a new GUID, so a new
// handshake) recovers. A node that must hear every agent (herd_logger serve and record, a standby
// world) renews its participant when a peer of the run's roster stays unauthenticated too long; a
// secured agent when the world does (core::AgentLinkStatus).
#include <fastdds/rtps/common/Guid.h>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace herding::dds {

class HandshakeWatch : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  using Clock = std::chrono::steady_clock;
  // `id_of`: the roster's id of a participant name (its token), or nothing for a stranger, whose
  // failed handshake is its own business (an outsider must not make us renew).
  // `next`: a listener that hears of participants and writers too (a participant has one
  // listener; the world's keeps its writers' partitions, agents/dds/writer_partitions.h).
  explicit HandshakeWatch(std::function<std::optional<std::string>(const std::string&)> id_of,
                          eprosima::fastdds::dds::DomainParticipantListener* next = nullptr)
      : id_of_(std::move(id_of)), next_(next) {}

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (next_) next_->on_publisher_discovery(participant, std::move(info));
  }
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;

  // The roster ids discovered at least `limit` ago and still not authenticated.
  std::vector<std::string> unauthenticatedFor(Clock::duration limit) const;
  // How long the roster's `id` has been discovered and not authenticated (the longest of its
  // participants); zero if none is pending.
  Clock::duration pendingFor(const std::string& id) const;

 private:
  void track(const eprosima::fastrtps::rtps::ParticipantDiscoveryInfo& info);

  struct Peer {
    std::string id;
    Clock::time_point discovered;
  };
  std::function<std::optional<std::string>(const std::string&)> id_of_;
  eprosima::fastdds::dds::DomainParticipantListener* next_;
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GUID_t, Peer> pending_;  // discovered, not yet authenticated
};

}  // namespace herding::dds
