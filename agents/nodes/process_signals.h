#pragma once
// SIGINT/SIGTERM set a stop flag that the run loops check; nothing else happens in the handler.
#include <atomic>

namespace herding::agents {

// The process-wide stop flag, set by SIGINT or SIGTERM once installStopHandlers() ran.
std::atomic<bool>& stopFlag();
void installStopHandlers();

}  // namespace herding::agents
