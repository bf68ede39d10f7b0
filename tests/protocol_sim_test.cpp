// The run protocol under simulated faults: thousands of seeds, each a run of the real world and
// agent state machines over a network that loses, duplicates, delays and reorders, with processes
// killed, restarted, paused, duplicated and hostile (tests/protocol_simulator.h).
//
// A failing seed prints the command that replays it alone with every process's log
// (build/tests/protocol_sim_replay SEED [--whole] [--well-behaved]).
// HERDING_SIM_SCENARIO=five_defenders.yaml runs every seed's faults on that scenario instead.
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/protocol_sim_runner.h"
#include "tests/protocol_simulator.h"

namespace herding::testing {
namespace {

constexpr std::uint64_t kShards = 8;
constexpr std::uint64_t kSeedsPerShard = 256;  // 2,048 seeds in all
constexpr std::uint64_t kWholeRunSeeds = 20;

class SeedShard : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(SeedShard, EveryPropertyHolds) {
  // Shards from kShards on: seeds of two attackers (planForSeed).
  const std::uint64_t first = GetParam() < kShards
                                  ? GetParam() * kSeedsPerShard + 1
                                  : kSeveralAttackersSeeds + (GetParam() - kShards) * kSeedsPerShard + 1;
  int failed = 0;
  for (std::uint64_t seed = first; seed < first + kSeedsPerShard; ++seed) {
    const std::string failure = runSeed(seed, false);
    if (failure.empty()) continue;
    // The first few in full; then one line each, so a pattern shows.
    if (++failed <= 5)
      ADD_FAILURE() << failure;
    else
      ADD_FAILURE() << failure.substr(0, failure.find('\n', failure.find('\n') + 1));
  }
  EXPECT_EQ(failed, 0) << failed << " of " << kSeedsPerShard << " seeds failed";
}

INSTANTIATE_TEST_SUITE_P(Seeds, SeedShard, ::testing::Range<std::uint64_t>(0, kShards));
// 512 seeds with several attackers: joins, losses, rejoins, claimants and standby takeovers of a1,
// a2 and d1..d6 keep the run herd_sim's.
INSTANTIATE_TEST_SUITE_P(SeveralAttackers, SeedShard, ::testing::Range<std::uint64_t>(kShards, kShards + 2));

// The same 2,048 seeds on a well-behaved middleware with no allowance for its faults: every
// property holds without them too (the allowances cover the middleware, not the protocol).
class WellBehavedShard : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(WellBehavedShard, EveryPropertyHoldsWithoutAllowances) {
  const std::uint64_t first = GetParam() * kSeedsPerShard + 1;
  int failed = 0;
  for (std::uint64_t seed = first; seed < first + kSeedsPerShard; ++seed) {
    const std::string failure = runSeed(seed, false, false, true);
    if (failure.empty()) continue;
    if (++failed <= 5)
      ADD_FAILURE() << failure;
    else
      ADD_FAILURE() << failure.substr(0, failure.find('\n', failure.find('\n') + 1));
  }
  EXPECT_EQ(failed, 0) << failed << " of " << kSeedsPerShard << " seeds failed";
}

INSTANTIATE_TEST_SUITE_P(Seeds, WellBehavedShard, ::testing::Range<std::uint64_t>(0, kShards));

class WholeRun : public ::testing::TestWithParam<std::uint64_t> {};

// The whole paper run over a faulty network: byte-identical to herd_sim, 20 seeds.
TEST_P(WholeRun, MatchesHerdSim) {
  const std::uint64_t first = GetParam() * (kWholeRunSeeds / 4) + 1;
  for (std::uint64_t seed = first; seed < first + kWholeRunSeeds / 4; ++seed) {
    const std::string failure = runSeed(seed, true);
    EXPECT_TRUE(failure.empty()) << failure;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, WholeRun, ::testing::Range<std::uint64_t>(0, 4));

// What the seeds found, each kept as the plan and seed that showed it (docs/reliability.md, "What
// the simulator found"), so that it stays a test whatever becomes of the seeds' fault mix.
TEST(ProtocolSim, EveryAgentKilledAtOnceIsLostOnceTheIntakeLimitIsOver) {
  // Seed 50 of the first mix: the world credited its hearing nobody to its own intake stall, but
  // the credit moved the agents' last-heard times forward, which ended the episode and restarted
  // it: nobody was ever lost and the run stopped with 3 after --command-timeout.
  SimPlan plan = plainPlan("four_defenders.yaml", 2.0, "kill -9 every agent at step 178");
  plan.faults.spike = 0.001;
  plan.faults.spike_delay = 0.228;
  plan.kill_all_at = 178;
  EXPECT_EQ(runPlan(plan, 50, false), "");
  plan.kill_all_at = 18;  // seed 599: the same, early in the run
  EXPECT_EQ(runPlan(plan, 599, false), "");
}

TEST(ProtocolSim, AWorldThatHearsNothingForASecondLosesNobody) {
  // What herd_launch showed (docs/reliability.md, "A killed process holding the world's port"):
  // after a kill -9, nothing reached the world for 1.0 s and it declared every agent lost.
  for (double stall : {1.0, 1.5, 2.2}) {
    SimPlan plan = plainPlan("paper.yaml", 3.0, "the world hears nothing for " + std::to_string(stall) + " s");
    Pause deaf;
    deaf.who = "world";
    deaf.intake_only = true;
    deaf.at_step = 100;
    deaf.length = stall;
    plan.pauses.push_back(deaf);
    EXPECT_EQ(runPlan(plan, 7, false), "");
  }
}

TEST(ProtocolSim, ASecondClaimantIsRefusedAndARestartedAgentIsNot) {
  // Seed 68 of the first mix: a run that ended within the claimant's grace made it exit 2 though
  // nobody had refused it for certain; now 0 then, 2 once the holder stayed live for the grace.
  SimPlan plan = plainPlan("paper.yaml", 10.0, "a second process claims d1 at step 9");
  plan.claimants.push_back({"d1", 9});
  EXPECT_EQ(runPlan(plan, 68, false), "");
  SimPlan restart = plainPlan("paper.yaml", 10.0, "kill -9 d1 at step 50, restarted 0.2 s later");
  restart.kills.push_back({"d1", 50, 0.2});  // before the world declares it lost: it waits
  EXPECT_EQ(runPlan(restart, 68, false), "");
}

TEST(ProtocolSim, SamplesOfAnEarlierRunFromTheHoldersOwnNonceAreIgnored) {
  // The first ghost sent commands with a stranger's nonce, which the owner check refused anyway:
  // the run-id check went untested until the ghost used the holder's own nonce.
  SimPlan plan = plainPlan("paper.yaml", 3.0, "samples of an earlier run");
  plan.ghost = true;
  plan.faults.loss = 0.05;
  EXPECT_EQ(runPlan(plan, 3, false), "");
}

TEST(ProtocolSim, AStandbyDeafAfterThePrimarysKillLosesNobodyThePrimaryHeard) {
  // Seed 312 with five_defenders.yaml (a trial of another scenario mix): the primary, killed at
  // step 124, held the lock of the standby's port; the deaf standby took d4, whose answer to 122
  // it lacked, for lost at 122, and at takeover published its own steps 123 and 124 beside the
  // primary's. A standby now loses only an agent it has not heard for the silence limit either.
  SimPlan plan = plainPlan("five_defenders.yaml", 2.0, "kill -9 the world at step 124, the standby deaf 0.904 s");
  plan.faults.repair = true;
  plan.faults.loss = 0.037046263711954464;
  plan.faults.repair_delay = 0.017083912790233913;
  plan.faults.delay_min = 0.00028698171164234597;
  plan.faults.delay_max = 0.003406915511626361;
  plan.start_spread = 0.32854307924445136;
  plan.standby = true;
  plan.world_timeout = core::kFastDds29Allowances.standby_world_timeout;
  WorldEnd end;
  end.at_step = 124;
  end.standby_deaf = 0.90389114658716696;
  plan.world_end = end;
  plan.world_partition = WorldPartition{162, 1.8411413618830621};
  EXPECT_EQ(runPlan(plan, 312, false), "");
}

// A standby whose state reader matches late (netns_standby_kill's divergence, docs/reliability.md):
// a primary that waits for it (--wait-readers) leaves it a whole copy.
SimPlan lateStandbyPlan(int wait_readers) {
  SimPlan plan =
      plainPlan("paper.yaml", 4.0, "a standby whose state reader matches 1.2 s late; kill -9 the world at step 300");
  plan.standby = true;
  plan.world_timeout = core::kFastDds29Allowances.standby_world_timeout;
  plan.standby_late_match = 1.2;
  plan.world.wait_readers = wait_readers;
  WorldEnd end;
  end.at_step = 300;
  plan.world_end = end;
  return plan;
}

TEST(ProtocolSim, AStandbyThatMatchesLateHasTheWholeRunWhenThePrimaryWaitsForIt) {
  EXPECT_EQ(runPlan(lateStandbyPlan(5), 7, false), "") << "4 agents and the standby: as herd_launch --standby";
}

TEST(ProtocolSim, AStandbyLeftWithoutTheRunDoesNotTakeItOver) {
  // As the old netns test set it up: the primary did not wait for the standby and died before its
  // state reader matched. The standby, with no state of the run (so no owners to follow the
  // answers with), took over at step 0 and stepped down for the agents' step 300, four times, then
  // ran 400 steps with every agent lost. Now (copyCanGoOn) it does not take over a run it lacks:
  // the run is lost with its primary, as without a standby, and the agents leave with 3.
  const std::string failure = runPlan(lateStandbyPlan(4), 7, false);
  EXPECT_EQ(failure.find("takeovers"), std::string::npos) << failure;
  EXPECT_NE(failure.find("no summary"), std::string::npos) << failure;
  EXPECT_NE(failure.find("d1 exited 3"), std::string::npos) << failure;
}

TEST(ProtocolSim, TwoPrimariesBecomeOneOnceTheyReachEachOtherAgain) {
  // The mutation table's open row (docs/reliability.md): a primary that never stepped down for a
  // world ahead of it passed every seed, as the other rules always stepped it down first. Here
  // they cannot: in real time no answer runs ahead of a world, and the paused primary comes back
  // behind the standby that took over, with no tie. Without the rule both wrote the run to its end.
  SimPlan plan =
      plainPlan("paper.yaml", 6.0, "real time; the worlds apart 1.5 s from step 40, the primary paused 1 s at step 50");
  plan.world.mode = core::ClockMode::kRealtime;
  plan.standby = true;
  plan.world_timeout = core::kFastDds29Allowances.standby_world_timeout;
  plan.world.wait_readers = static_cast<int>(plan.scenario.agentCount()) + 1;
  plan.world_partition = WorldPartition{40, 1.5};
  plan.pauses.push_back(Pause{"world", 50, 1.0, false});
  EXPECT_EQ(runPlan(plan, 11, false), "");
}

TEST(ProtocolSim, AStandbyLeavesSoonAfterThePrimaryAndEveryAgentDie) {
  // Nothing is left to take over: the standby leaves once no agent was heard for an intake stall,
  // though the killed agents' writers stay matched for their lease (20 s). The mutation table's
  // open row: leaving only once no command writer is matched passed every seed.
  SimPlan plan = plainPlan("paper.yaml", 4.0, "kill -9 the world and every agent at step 100");
  plan.standby = true;
  plan.world_timeout = core::kFastDds29Allowances.standby_world_timeout;
  plan.world.wait_readers = static_cast<int>(plan.scenario.agentCount()) + 1;
  plan.kill_all_at = 100;
  WorldEnd end;
  end.at_step = 100;
  plan.world_end = end;
  const SimResult r = simulate(plan, 5);
  ASSERT_TRUE(r.killed_at.count("world"));
  const auto left = std::find_if(r.world_log.begin(), r.world_log.end(), [](const SimEvent& e) {
    return e.text.find("[standby] the primary fell silent and every agent left") == 0;
  });
  ASSERT_NE(left, r.world_log.end()) << "the standby never left";
  const double bound = std::max(plan.world.allowances.intake_stall, core::kSilenceLimit) + 1.0;
  EXPECT_LT(left->time - r.killed_at.at("world"), bound);
  EXPECT_EQ(r.world_exits.at("standby"), core::kExitSuccess);
  EXPECT_TRUE(std::none_of(r.world_log.begin(), r.world_log.end(),
                           [](const SimEvent& e) { return e.text.find("takes the run over") != std::string::npos; }));
}

}  // namespace
}  // namespace herding::testing
