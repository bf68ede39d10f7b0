#include "agents/dds/writer_partitions.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>

#include <algorithm>

namespace herding::dds {

void WriterPartitions::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
  const std::string topic = info.info.topicName().to_string();
  // Discovery reports this participant's own writers too.
  const bool own = participant && info.info.guid().guidPrefix == participant->guid().guidPrefix;
  if (!watched_.empty() && topic == watched_ && !own) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Status::REMOVED_WRITER)
      watched_guids_.erase(info.info.guid());
    else
      watched_guids_.insert(info.info.guid());
    watched_writers_ = static_cast<int>(watched_guids_.size());
    return;
  }
  if (topic != topic_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == Status::REMOVED_WRITER) {
    partitions_.erase(info.info.guid());
  } else {
    partitions_[info.info.guid()] = info.info.m_qos.m_partition.names();
  }
}

void WriterPartitions::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
  const std::string name = info.info.m_participantName.to_string();
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == Status::DISCOVERED_PARTICIPANT) {
    ++participants_[name];
  } else if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT) {
    participants_[name] = std::max(0, participants_[name] - 1);
    ++participant_losses_[name];
  }
}

std::string WriterPartitions::describe(const std::string& id, const std::string& name,
                                       const std::string& partition) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto found = participants_.find(name);
  const auto lost = participant_losses_.find(name);
  std::string text = id + ": ";
  if (found == participants_.end() || found->second == 0) {
    text += "its participant " + name + " is not discovered";
  } else {
    int writers = 0;
    for (const auto& [guid, names] : partitions_) {
      writers += std::find(names.begin(), names.end(), partition) != names.end();
    }
    text += "participant " + name + " discovered, " +
            (writers == 0 ? std::string("its command writer is not")
                          : "its command writer too, but none of its commands arrived");
  }
  if (lost != participant_losses_.end())
    text += " (lost " + std::to_string(lost->second) + " times: removed or lease expired)";
  return text;
}

WriterPartitions::Verdict WriterPartitions::check(const eprosima::fastrtps::rtps::GUID_t& writer,
                                                  const std::string& partition) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = partitions_.find(writer);
  if (it == partitions_.end()) return Verdict::kUnknown;
  const bool inside = std::find(it->second.begin(), it->second.end(), partition) != it->second.end();
  return inside ? Verdict::kInside : Verdict::kOutside;
}

}  // namespace herding::dds
