#include "agents/nodes/event_log.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace herding::agents {

EventLog::EventLog(const std::string& path, std::string process) : process_(std::move(process)) {
  if (path.empty()) return;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("--log-json: cannot open " + path + ": " + std::strerror(errno));
}

EventLog::~EventLog() {
  if (fd_ >= 0) ::close(fd_);
}

void EventLog::write(const core::RunEvent& event, const std::string& text) {
  if (fd_ < 0) return;
  const std::string line = core::eventJsonLine(process_, event, text) + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  // One write: an append of the whole line (short lines; a partial write is not retried, so a
  // line is whole or absent, never interleaved).
  [[maybe_unused]] const ssize_t written = ::write(fd_, line.data(), line.size());
}

}  // namespace herding::agents
