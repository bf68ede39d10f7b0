// core::ParticipantRenewal: when a node renews its participant for a stuck handshake.
#include "common/protocol/participant_renewal.h"

#include <gtest/gtest.h>

namespace herding::core {
namespace {

TEST(ParticipantRenewal, RenewsOnlyForAStuckPeerAndSaysWho) {
  ParticipantRenewal renewal({5.0, -1});
  EXPECT_FALSE(renewal.check({}));
  const std::optional<std::string> why = renewal.check({"d2", "north"});
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("no handshake with d2, north in 5 s"), std::string::npos) << *why;
  EXPECT_EQ(renewal.renewals(), 1);
}

TEST(ParticipantRenewal, NeverWhileARenewalWouldLoseWhatTheNodeNeeds) {
  ParticipantRenewal renewal;
  EXPECT_FALSE(renewal.check({"d1"}, false));
  EXPECT_EQ(renewal.renewals(), 0);
}

TEST(ParticipantRenewal, StopsAtItsLimitSoASlowJoinIsNoRenewalStorm) {
  ParticipantRenewal renewal({10.0, 2});
  EXPECT_TRUE(renewal.check({"the world"}));
  EXPECT_TRUE(renewal.check({"the world"}));
  EXPECT_FALSE(renewal.check({"the world"}));
  EXPECT_TRUE(renewal.exhausted());
  ParticipantRenewal unlimited({5.0, -1});
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(unlimited.check({"d1"}));
  EXPECT_FALSE(unlimited.exhausted());
}

TEST(ParticipantRenewal, ItsTimeIsTheMiddlewareAllowance) {
  EXPECT_EQ(ParticipantRenewal().config().stuck_after, kFastDds29Allowances.handshake_stuck_after);
}

}  // namespace
}  // namespace herding::core
