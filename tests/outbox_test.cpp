// core::Outbox: what a node's writer sends while its writes stall.
#include "common/protocol/outbox.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace herding::core {
namespace {

std::vector<int> drain(Outbox<int>& outbox) {
  std::vector<int> out;
  while (auto next = outbox.take()) out.push_back(*next);
  return out;
}

TEST(Outbox, ASteadyStateSampleReplacesTheOneStillWaiting) {
  Outbox<int> outbox;
  outbox.post(1, Delivery::kNewestOnly);
  outbox.post(2, Delivery::kNewestOnly);
  outbox.post(3, Delivery::kNewestOnly);
  EXPECT_EQ(drain(outbox), (std::vector<int>{3}));
  EXPECT_EQ(outbox.replaced(), 2u);
}

TEST(Outbox, CatchUpSamplesAreNeverReplacedAndKeepTheirOrder) {
  Outbox<int> outbox;
  outbox.post(1, Delivery::kNewestOnly);
  for (int k = 2; k <= 65; ++k) outbox.post(k, Delivery::kEvery);  // a takeover's history
  outbox.post(66, Delivery::kNewestOnly);
  outbox.post(67, Delivery::kNewestOnly);
  std::vector<int> expected;
  for (int k = 1; k <= 65; ++k) expected.push_back(k);
  expected.push_back(67);
  EXPECT_EQ(drain(outbox), expected);
}

TEST(Outbox, WhatIsTakenIsNeverReplaced) {
  Outbox<int> outbox;
  outbox.post(1, Delivery::kNewestOnly);
  EXPECT_EQ(*outbox.take(), 1);  // being written
  outbox.post(2, Delivery::kNewestOnly);
  EXPECT_EQ(drain(outbox), (std::vector<int>{2}));
  EXPECT_EQ(outbox.replaced(), 0u);
}

// Random posts and takes (a writer that stalls and resumes): every kEvery sample comes out once,
// in order; what comes out keeps the order posted; the newest sample posted is the last out.
TEST(Outbox, PropertiesHoldForRandomPostsAndStalls) {
  std::mt19937_64 random(2024);
  for (int round = 0; round < 500; ++round) {
    Outbox<int> outbox;
    std::vector<int> every, out;
    int next = 0;
    const int posts = 1 + static_cast<int>(random() % 200);
    for (int i = 0; i < posts; ++i) {
      const bool catch_up = random() % 3 == 0;
      outbox.post(next, catch_up ? Delivery::kEvery : Delivery::kNewestOnly);
      if (catch_up) every.push_back(next);
      ++next;
      if (random() % 4 == 0) {  // the writer gets a turn
        if (auto s = outbox.take()) out.push_back(*s);
      }
    }
    for (int s : drain(outbox)) out.push_back(s);
    ASSERT_FALSE(out.empty());
    EXPECT_EQ(out.back(), next - 1) << "round " << round;
    for (std::size_t i = 1; i < out.size(); ++i) ASSERT_LT(out[i - 1], out[i]) << "round " << round;
    std::vector<int> every_out;
    for (int s : out) {
      if (std::find(every.begin(), every.end(), s) != every.end()) every_out.push_back(s);
    }
    EXPECT_EQ(every_out, every) << "round " << round;
    EXPECT_EQ(out.size() + outbox.replaced(), static_cast<std::size_t>(posts)) << "round " << round;
  }
}

}  // namespace
}  // namespace herding::core
