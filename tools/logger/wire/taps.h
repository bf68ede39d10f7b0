#pragma once
// The logger's readers: one per chosen topic, every sample handed raw (CDR) to a sink on the
// middleware's thread. Used by record, echo, hz and serve.
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <functional>
#include <map>
#include <mutex>
#include <vector>

#include "agents/dds/dds_entities.h"
#include "tools/logger/wire/wire_samples.h"

namespace herding::logger {

class Taps : public dds::fdds::DataReaderListener {
 public:
  using Sink = std::function<void(std::vector<RawSample>&)>;
  Taps(dds::Participant& participant, const std::vector<TopicInfo>& chosen, Sink sink);
  // Deleting the readers waits for a callback under way: none runs on into a destroyed Taps.
  ~Taps() override;
  Taps(const Taps&) = delete;
  Taps& operator=(const Taps&) = delete;

  // One more topic, from now on.
  dds::fdds::DataReader* add(const TopicInfo& t);
  // The reader of `kind`, or nullptr.
  dds::fdds::DataReader* reader(dds::TopicKind kind) const;
  // The writers the taps hear now: none once every process of the run has left.
  int writersMatched() const;

  void on_data_available(dds::fdds::DataReader* reader) override;

 private:
  dds::Participant& participant_;
  Sink sink_;
  std::vector<dds::fdds::DataReader*> readers_;
  mutable std::mutex mutex_;  // kinds_: a reader added later is heard from at once
  std::map<dds::fdds::DataReader*, dds::TopicKind> kinds_;
};

}  // namespace herding::logger
