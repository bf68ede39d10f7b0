#include "agents/nodes/node_clock.h"

#include <set>

#include <gtest/gtest.h>

namespace herding::agents {
namespace {

TEST(NodeClock, NeverGoesBack) {
  double previous = monotonicNow();
  for (int i = 0; i < 10000; ++i) {
    const double t = monotonicNow();
    ASSERT_GE(t, previous);
    previous = t;
  }
}

TEST(NodeClock, NoncesAreNeverZeroAndDoNotRepeat) {
  std::set<std::uint64_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t nonce = randomNonce();
    ASSERT_NE(nonce, 0u);
    seen.insert(nonce);
  }
  EXPECT_EQ(seen.size(), 1000u);  // 64 random bits: a repeat in 1,000 is a broken generator
}

}  // namespace
}  // namespace herding::agents
