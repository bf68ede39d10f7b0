#include "tools/logger/recording/step_coverage.h"

#include <gtest/gtest.h>

namespace herding::logger {
namespace {

TEST(StepCoverage, EveryStepOnceOrRepeatedMissesNothing) {
  StepCoverage c;
  for (int k = 0; k <= 100; ++k) {
    c.add(k);
    c.add(k);  // a re-published state
  }
  EXPECT_EQ(c.missingCount(), 0);
  EXPECT_EQ(c.lastStep(), 100);
  EXPECT_EQ(c.describeMissing(), "");
}

TEST(StepCoverage, AJumpCountsEveryStepItSkipsAndNamesThemAsRanges) {
  StepCoverage c;
  for (int k : {0, 1, 2, 6, 7, 9, 10}) c.add(k);
  EXPECT_EQ(c.missingCount(), 4);  // 3, 4, 5 and 8
  EXPECT_EQ(c.describeMissing(), "3-5 and 8");
}

TEST(StepCoverage, ALateCopyFillsItsHole) {
  // A takeover re-publishes the states before it: they arrive after later ones.
  StepCoverage c;
  for (int k : {0, 1, 4, 5, 2, 3}) c.add(k);
  EXPECT_EQ(c.missingCount(), 0);
}

TEST(StepCoverage, ALateStartIsNoGapAndNegativeStepsAreIgnored) {
  StepCoverage c;
  c.add(-1);                               // a join request's step
  for (int k : {500, 501, 503}) c.add(k);  // a recorder started mid-run
  EXPECT_EQ(c.firstStep(), 500);
  EXPECT_EQ(c.missingCount(), 1);
  EXPECT_EQ(c.describeMissing(), "502");
  c.add(498);  // an earlier state after them: a gap before it no more
  EXPECT_EQ(c.firstStep(), 498);
  EXPECT_EQ(c.missingCount(), 2);
  EXPECT_EQ(c.describeMissing(), "499 and 502");
}

TEST(StepCoverage, ManyGapsNameTheFirstOnesAndCountTheRest) {
  StepCoverage c;
  for (int k = 0; k <= 20; k += 2) c.add(k);  // 1, 3, ..., 19 missing
  EXPECT_EQ(c.missingCount(), 10);
  EXPECT_EQ(c.describeMissing(), "1, 3, 5 and 7 more");
  EXPECT_EQ(c.describeMissing(2), "1, 3 and 8 more");
}

TEST(StepCoverage, TheSentenceCountsFromTheFirstStepSeenAndAgreesInNumber) {
  StepCoverage c;
  for (int k : {10, 11, 12}) c.add(k);
  EXPECT_EQ(c.missingSentence("run.mcap"), "");
  c.add(14);
  EXPECT_EQ(c.missingSentence("run.mcap"), "world state 13 is missing from run.mcap (1 of 5)");
  c.add(18);
  EXPECT_EQ(c.missingSentence("the recording"), "world states 13 and 15-17 are missing from the recording (4 of 9)");
}

}  // namespace
}  // namespace herding::logger
