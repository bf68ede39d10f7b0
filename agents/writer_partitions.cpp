#include "agents/writer_partitions.h"

#include <algorithm>

namespace herding::dds {

void WriterPartitions::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
  if (info.info.topicName().to_string() != topic_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == Status::REMOVED_WRITER) {
    partitions_.erase(info.info.guid());
  } else {
    partitions_[info.info.guid()] = info.info.m_qos.m_partition.names();
  }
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
