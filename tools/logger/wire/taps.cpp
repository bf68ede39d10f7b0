#include "tools/logger/wire/taps.h"

namespace herding::logger {

Taps::Taps(dds::Participant& participant, const std::vector<TopicInfo>& chosen, Sink sink)
    : participant_(participant), sink_(std::move(sink)) {
  for (const TopicInfo& t : chosen) add(t);
}

Taps::~Taps() {
  for (dds::fdds::DataReader* r : readers_) participant_.deleteReader(r);
}

dds::fdds::DataReader* Taps::add(const TopicInfo& t) {
  const bool keyed = dds::perAgent(t.kind);
  dds::fdds::DataReader* r = participant_.createReader(
      t.kind, keyed ? std::vector<std::string>{dds::kAnyAgentPartition} : std::vector<std::string>{}, keyed ? 256 : 1,
      true);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    kinds_[r] = t.kind;
  }
  readers_.push_back(r);
  r->set_listener(this);
  return r;
}

dds::fdds::DataReader* Taps::reader(dds::TopicKind kind) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [r, k] : kinds_) {
    if (k == kind) return r;
  }
  return nullptr;
}

int Taps::writersMatched() const {
  int n = 0;
  for (dds::fdds::DataReader* r : readers_) {
    dds::fdds::SubscriptionMatchedStatus status;
    r->get_subscription_matched_status(status);
    n += status.current_count;
  }
  return n;
}

void Taps::on_data_available(dds::fdds::DataReader* reader) {
  dds::TopicKind kind;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    kind = kinds_.at(reader);
  }
  std::vector<RawSample> samples;
  takeRaw(reader, kind, samples);
  if (!samples.empty()) sink_(samples);
}

}  // namespace herding::logger
