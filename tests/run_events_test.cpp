#include "common/protocol/run_events.h"

#include <gtest/gtest.h>

namespace herding::core {
namespace {

TEST(RunEvents, ALineHasItsKeysInOrderAndOnlyTheFieldsSet) {
  EXPECT_EQ(
      eventJsonLine("world", {event::kAgentLost, "d2", 412}, "d2 lost (silent for 750 ms) at step 412"),
      R"({"process":"world","event":"agent_lost","agent":"d2","step":412,"text":"d2 lost (silent for 750 ms) at step 412"})");
  EXPECT_EQ(eventJsonLine("standby", {event::kStandbyLeaves, "", -1}, "leaves"),
            R"({"process":"standby","event":"standby_leaves","text":"leaves"})");
  EXPECT_EQ(eventJsonLine("world", {event::kAllJoined, "", 0}, "all"),
            R"({"process":"world","event":"all_joined","step":0,"text":"all"})");
}

TEST(RunEvents, TextIsEscapedSoTheLineStaysOneJsonObject) {
  EXPECT_EQ(eventJsonLine("d1", {event::kJoining, "d1", -1}, "scenario 'a\"b'\\\n\x01"),
            R"({"process":"d1","event":"joining","agent":"d1","text":"scenario 'a\"b'\\\n\u0001"})");
}

}  // namespace
}  // namespace herding::core
