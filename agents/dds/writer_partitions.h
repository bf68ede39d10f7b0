#pragma once
// Which partitions each remote writer of the command topic declared, from discovery. The world
// applies a command for agent X only from a writer in partition X: with DDS Security, access
// control lets an identity create and match writers only in its own partition, so this check is
// what makes "each agent writes only its own commands" hold for the samples themselves.
// It also keeps what discovery saw of each participant, so that a join timeout can say how far
// each missing agent got.
#include <fastdds/rtps/common/Guid.h>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace herding::dds {

class WriterPartitions : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  // `topic`: the one whose writers' partitions are kept. `watched`: a topic whose remote writers
  // are only counted (a world learns so that another world writes states).
  WriterPartitions(std::string topic, std::string watched) : topic_(std::move(topic)), watched_(std::move(watched)) {}

  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

  enum class Verdict { kInside, kOutside, kUnknown };
  // Whether `writer` was discovered on the topic with `partition` among its partitions. kUnknown:
  // its discovery has not been heard of yet (a sample can come just before the notification).
  Verdict check(const eprosima::fastrtps::rtps::GUID_t& writer, const std::string& partition) const;

  // What discovery knows of the agent `id` (its participant `name`, a command writer in its
  // `partition`: agents/dds/roster.h), for the world's join-timeout message: which step is missing.
  std::string describe(const std::string& id, const std::string& name, const std::string& partition) const;

  // How many remote writers of the watched topic discovery reports now.
  int watchedWriters() const { return watched_writers_.load(); }

 private:
  std::string topic_;
  std::string watched_;
  std::atomic<int> watched_writers_{0};
  std::set<eprosima::fastrtps::rtps::GUID_t> watched_guids_;
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::vector<std::string>> partitions_;
  std::map<std::string, int> participants_;        // by name: how many are discovered now
  std::map<std::string, int> participant_losses_;  // by name: dropped (lease expired) or removed
};

}  // namespace herding::dds
