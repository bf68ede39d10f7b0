#pragma once
// A DataWriter's writes on a thread of their own, newest first. A write that blocks in the
// middleware (Fast DDS checking a killed peer's shared-memory port, up to its health-check timeout)
// then holds neither the caller's loop nor its locks; a sample posted while the previous one still
// waits replaces it (the protocol always repeats its newest state or command).
#include <fastdds/dds/publisher/DataWriter.hpp>

#include <condition_variable>
#include <mutex>
#include <thread>

namespace herding::dds {

template <typename Message>
class LatestSampleWriter {
 public:
  explicit LatestSampleWriter(eprosima::fastdds::dds::DataWriter* writer)
      : writer_(writer), thread_([this] { run(); }) {}

  // Writes what is still pending, then stops.
  ~LatestSampleWriter() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

  LatestSampleWriter(const LatestSampleWriter&) = delete;
  LatestSampleWriter& operator=(const LatestSampleWriter&) = delete;

  // `fill(Message&)` sets the next sample in place (its buffers are reused), under this writer's
  // own lock only.
  template <typename Fill>
  void post(Fill&& fill) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fill(pending_);
      has_pending_ = true;
    }
    wake_.notify_one();
  }

  // Nothing is waiting to be written or being written.
  bool idle() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return !has_pending_ && !writing_;
  }

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return has_pending_ || stopping_; });
      if (!has_pending_) return;  // stopping with nothing left
      std::swap(pending_, sample_);
      has_pending_ = false;
      writing_ = true;
      lock.unlock();
      writer_->write(&sample_);
      lock.lock();
      writing_ = false;
    }
  }

  eprosima::fastdds::dds::DataWriter* writer_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  Message pending_;
  Message sample_;
  bool has_pending_ = false;
  bool writing_ = false;
  bool stopping_ = false;
  std::thread thread_;  // last: started once everything it uses exists
};

}  // namespace herding::dds
