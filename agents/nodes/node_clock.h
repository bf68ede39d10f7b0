#pragma once
// What every node gives its protocol state machine from the operating system: the time, on a
// clock that never jumps, and a fresh random nonce.
#include <cstdint>

namespace herding::agents {

// Seconds on the monotonic clock (std::chrono::steady_clock): the protocols' `now`.
double monotonicNow();

// A random 64-bit value, never 0 (0 means "none" in the protocol's owner and run ids).
std::uint64_t randomNonce();

}  // namespace herding::agents
