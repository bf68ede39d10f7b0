#pragma once
// A DataWriter's writes on a thread of their own, in the order and with the replacements of
// core::Outbox (common/protocol/outbox.h). A write that blocks in the middleware then holds neither the
// caller's loop nor its locks; what is posted meanwhile waits in the outbox, a steady-state sample
// replacing the one before it, a catch-up sample never.
#include <fastdds/dds/publisher/DataWriter.hpp>

#include <condition_variable>
#include <mutex>
#include <thread>
#include <utility>

#include "agents/dds/translators.h"
#include "common/protocol/outbox.h"

namespace herding::dds {

// Plain: the core's message; Wire: its generated type (translated on the writer thread, into a
// sample whose buffers are reused).
template <typename Plain, typename Wire>
class OutboxWriter {
 public:
  explicit OutboxWriter(eprosima::fastdds::dds::DataWriter* writer) : writer_(writer), thread_([this] { run(); }) {}

  // Writes what is still waiting, then stops.
  ~OutboxWriter() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

  OutboxWriter(const OutboxWriter&) = delete;
  OutboxWriter& operator=(const OutboxWriter&) = delete;

  void post(Plain sample, core::Delivery delivery) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      outbox_.post(std::move(sample), delivery);
    }
    wake_.notify_one();
  }

  // Nothing is waiting to be written or being written.
  bool idle() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return outbox_.empty() && !writing_;
  }

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return !outbox_.empty() || stopping_; });
      std::optional<Plain> next = outbox_.take();
      if (!next) return;  // stopping with nothing left
      writing_ = true;
      lock.unlock();
      toWire(*next, sample_);
      writer_->write(&sample_);
      lock.lock();
      writing_ = false;
    }
  }

  eprosima::fastdds::dds::DataWriter* writer_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  core::Outbox<Plain> outbox_;
  Wire sample_;
  bool writing_ = false;
  bool stopping_ = false;
  std::thread thread_;  // last: started once everything it uses exists
};

}  // namespace herding::dds
