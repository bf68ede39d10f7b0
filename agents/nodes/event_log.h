#pragma once
// --log-json FILE: the process's run events (core::RunEvent) appended to FILE, one JSON object a
// line. Every process of a run may share one file: each line is one append (O_APPEND), so lines
// from several processes never mix.
#include <mutex>
#include <string>

#include "common/protocol/run_events.h"

namespace herding::agents {

class EventLog {
 public:
  // `path` empty: logs nothing. A file that cannot be opened throws std::runtime_error naming it.
  EventLog(const std::string& path, std::string process);
  ~EventLog();
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;

  void write(const core::RunEvent& event, const std::string& text);

 private:
  int fd_ = -1;
  std::string process_;
  std::mutex mutex_;
};

}  // namespace herding::agents
