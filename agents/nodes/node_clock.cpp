#include "agents/nodes/node_clock.h"

#include <chrono>
#include <random>

namespace herding::agents {

double monotonicNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::uint64_t randomNonce() {
  std::random_device device;
  std::uint64_t value = 0;
  while (value == 0) value = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  return value;
}

}  // namespace herding::agents
