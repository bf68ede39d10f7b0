#include "tools/logger/recording/run_export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "common/io/run_output.h"
#include "common/sim/embedded_simulator.h"
#include "test_support.h"

namespace herding::logger {
namespace {

namespace fs = std::filesystem;

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A fresh folder per test under the system's temporary folder.
fs::path freshDir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("herding_run_export_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

// What a recorder that missed nothing holds of the paper run: every state, every command the
// agents sent (the agents' own brains, as in the distributed run).
RecordedRun completeRecording(const core::Scenario& scenario) {
  const core::HerdingModel model = core::buildHerdingModel(scenario);
  core::AgentTeam team(scenario, model);
  core::RunMonitor monitor(scenario, model);
  RecordedRun run{scenario, {}, {}};
  core::WorldState state = core::initialState(scenario);
  core::StepCommands commands;
  run.states.emplace(0, state);
  for (std::int64_t k = 0; k < scenario.stepCount(); ++k) {
    team.computeCommands(state, commands);
    for (std::size_t slot = 0; slot < state.slotCount(); ++slot) {
      run.commands[state.step][scenario.agentId(slot)] = commands.slot(slot);
    }
    core::stepWorld(state, commands, scenario, monitor);
    run.states.emplace(state.step, state);
  }
  return run;
}

// herd_sim's folder for the same scenario.
fs::path herdSimFolder(const core::Scenario& scenario) {
  fs::path dir = freshDir("sim");
  core::makeDirectories(dir.string());
  core::EmbeddedSimulator sim(scenario);
  core::TrajectoryWriter trajectory((dir / "trajectory.csv").string(), core::agentIds(scenario));
  sim.run(scenario.stepCount(), [&](const core::WorldState& s) { trajectory.write(s); });
  trajectory.close();
  core::writeSummaryFile((dir / "summary.json").string(), sim.summary());
  return dir;
}

class RunExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    recording_ = new RecordedRun(completeRecording(testing::paperScenario()));
    sim_dir_ = new fs::path(herdSimFolder(testing::paperScenario()));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*sim_dir_);
    delete recording_;
    delete sim_dir_;
  }
  void TearDown() override { fs::remove_all(out_); }

  static RecordedRun* recording_;
  static fs::path* sim_dir_;
  const fs::path out_ = freshDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
};
RecordedRun* RunExport::recording_ = nullptr;
fs::path* RunExport::sim_dir_ = nullptr;

TEST_F(RunExport, AWholeRecordingGivesHerdSimsFolderByteForByte) {
  const ExportReport report = exportRecordedRun(*recording_, out_.string());
  EXPECT_TRUE(report.warnings.empty());
  EXPECT_TRUE(report.summary.success);
  EXPECT_EQ(readFile(out_ / "trajectory.csv"), readFile(*sim_dir_ / "trajectory.csv"));
  EXPECT_EQ(readFile(out_ / "summary.json"), readFile(*sim_dir_ / "summary.json"));
}

TEST_F(RunExport, TheCommandsFeedTheSummaryAsTheWorldCountedThem) {
  RecordedRun run = *recording_;
  run.commands.at(7).at("d2") = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  run.commands.at(8).at("d3") *= 3.0;  // faster than a defender may go: the world clamped it
  const ExportReport report = exportRecordedRun(run, out_.string());
  EXPECT_EQ(report.summary.rejected_commands, 1);
  EXPECT_GT(report.summary.max_defender_speed_ratio, 1.0);
  EXPECT_EQ(readFile(out_ / "trajectory.csv"), readFile(*sim_dir_ / "trajectory.csv"))
      << "the trajectory comes from the states alone";
}

TEST_F(RunExport, AnAgentNeverHeardIsNamedNotSilentlyLeftOut) {
  RecordedRun run = *recording_;
  for (auto& [step, by_agent] : run.commands) by_agent.erase("d2");
  run.commands.at(3).erase("d1");  // one step missed is a command lost, not an agent unheard
  const ExportReport report = exportRecordedRun(run, out_.string());
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_EQ(report.warnings[0].rfind("no command of d2 is in the recording (", 0), 0u) << report.warnings[0];
  EXPECT_EQ(readFile(out_ / "trajectory.csv"), readFile(*sim_dir_ / "trajectory.csv"));
}

TEST_F(RunExport, AMissingStateIsAnErrorNamingItAndWritesNothing) {
  RecordedRun run = *recording_;
  run.states.erase(5);
  try {
    exportRecordedRun(run, out_.string());
    FAIL() << "a recording with a gap exported";
  } catch (const ExportError& e) {
    EXPECT_EQ(std::string(e.what()), "world state 5 is missing from the recording (1 of " +
                                         std::to_string(run.states.rbegin()->first + 1) + ")");
  }
  EXPECT_FALSE(fs::exists(out_ / "trajectory.csv"));
}

TEST_F(RunExport, MissingStatesAreNamedAsRangesWithTheirCount) {
  RecordedRun run = *recording_;
  for (std::int64_t k = 100; k <= 199; ++k) run.states.erase(k);
  run.states.erase(300);
  try {
    exportRecordedRun(run, out_.string());
    FAIL() << "a recording with gaps exported";
  } catch (const ExportError& e) {
    EXPECT_EQ(std::string(e.what()), "world states 100-199 and 300 are missing from the recording (101 of " +
                                         std::to_string(run.states.rbegin()->first + 1) + ")");
  }
  EXPECT_FALSE(fs::exists(out_ / "trajectory.csv"));
}

TEST_F(RunExport, ARecordingThatStartsLateIsAnError) {
  RecordedRun run = *recording_;
  run.states.erase(0);
  EXPECT_THROW(
      {
        try {
          exportRecordedRun(run, out_.string());
        } catch (const ExportError& e) {
          EXPECT_STREQ(e.what(), "the recording has no world state from step 0");
          throw;
        }
      },
      ExportError);
  run.states.clear();
  EXPECT_THROW(exportRecordedRun(run, out_.string()), ExportError);
}

}  // namespace
}  // namespace herding::logger
