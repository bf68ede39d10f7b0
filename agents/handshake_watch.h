#pragma once
// Which secured peers this participant has discovered (their SPDP announcement, which travels in
// clear) but not authenticated: Fast DDS 2.9 now and then never completes the handshake of one
// pair of participants (docs/security.md), and only a fresh participant (a new GUID, so a new
// handshake) recovers. A tool that must hear every agent (herd_logger serve) renews its
// participant when a peer of the run's roster stays unauthenticated too long.
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/common/Guid.h>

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
  explicit HandshakeWatch(std::function<std::optional<std::string>(const std::string&)> id_of)
      : id_of_(std::move(id_of)) {}

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;

  // The roster ids discovered at least `limit` ago and still not authenticated.
  std::vector<std::string> unauthenticatedFor(Clock::duration limit) const;

 private:
  struct Peer {
    std::string id;
    Clock::time_point discovered;
  };
  std::function<std::optional<std::string>(const std::string&)> id_of_;
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GUID_t, Peer> pending_;  // discovered, not yet authenticated
};

}  // namespace herding::dds
