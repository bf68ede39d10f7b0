#pragma once
// Which partitions each remote writer of the command topic declared, from discovery. The world
// applies a command for agent X only from a writer in partition X: with DDS Security, access
// control lets an identity create and match writers only in its own partition, so this check is
// what makes "each agent writes only its own commands" hold for the samples themselves.
// It also keeps what discovery saw of each participant, so that a join timeout can say how far
// each missing agent got.
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/common/Guid.h>

#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace herding::dds {

class WriterPartitions : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit WriterPartitions(std::string topic) : topic_(std::move(topic)) {}

  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

  enum class Verdict { kInside, kOutside, kUnknown };
  // Whether `writer` was discovered on the topic with `partition` among its partitions. kUnknown:
  // its discovery has not been heard of yet (a sample can come just before the notification).
  Verdict check(const eprosima::fastrtps::rtps::GUID_t& writer, const std::string& partition) const;

  // What discovery knows of the agent `id` (participant "herd_<id>", a command writer in partition
  // `id`), for the world's join-timeout message: which step of the way is missing.
  std::string describe(const std::string& id) const;

 private:
  std::string topic_;
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::vector<std::string>> partitions_;
  std::map<std::string, int> participants_;  // by name: how many are discovered now
  std::map<std::string, int> participant_losses_;  // by name: dropped (lease expired) or removed
};

}  // namespace herding::dds
