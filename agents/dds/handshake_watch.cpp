#include "agents/dds/handshake_watch.h"

#include <algorithm>

namespace herding::dds {

using eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

void HandshakeWatch::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                              ParticipantDiscoveryInfo&& info) {
  track(info);
  if (next_) next_->on_participant_discovery(participant, std::move(info));
}

void HandshakeWatch::track(const ParticipantDiscoveryInfo& info) {
  const auto& guid = info.info.m_guid;
  std::lock_guard<std::mutex> lock(mutex_);
  switch (info.status) {
    case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
      // Fast DDS reports a secured peer here when its announcement arrives, before the handshake.
      if (const std::optional<std::string> id = id_of_(info.info.m_participantName.to_string())) {
        pending_.emplace(guid, Peer{*id, Clock::now()});
      }
      break;
    case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
    case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT: pending_.erase(guid); break;
    default: break;
  }
}

void HandshakeWatch::onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                                 ParticipantAuthenticationInfo&& info) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Authorized: done. Unauthorized (a certificate or permissions refused): a fresh handshake would
  // be refused the same way, so it is not waited for either.
  pending_.erase(info.guid);
}

std::vector<std::string> HandshakeWatch::unauthenticatedFor(Clock::duration limit) const {
  const Clock::time_point now = Clock::now();
  std::vector<std::string> ids;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [guid, peer] : pending_) {
    if (now - peer.discovered >= limit) ids.push_back(peer.id);
  }
  return ids;
}

HandshakeWatch::Clock::duration HandshakeWatch::pendingFor(const std::string& id) const {
  const Clock::time_point now = Clock::now();
  Clock::duration longest = Clock::duration::zero();
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [guid, peer] : pending_) {
    if (peer.id == id) longest = std::max(longest, now - peer.discovered);
  }
  return longest;
}

}  // namespace herding::dds
