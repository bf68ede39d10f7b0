#include "agents/nodes/event_log.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace herding::agents {
namespace {

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(EventLog, ProcessesSharingAFileEachAppendWholeLines) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("event_log_test_" + std::to_string(::getpid()) + ".jsonl")).string();
  std::filesystem::remove(path);
  {
    EventLog world(path, "world");
    EventLog d1(path, "d1");
    world.write({core::event::kAgentJoined, "d1", -1}, "d1 joined");
    d1.write({core::event::kJoining, "d1", -1}, "joining scenario 'x'");
    world.write({core::event::kAllJoined, "", 0}, "all 4 agents joined");
  }
  EventLog({}, "nobody").write({core::event::kJoining, "", -1}, "not written anywhere");
  EXPECT_EQ(lines(path), (std::vector<std::string>{
                             R"({"process":"world","event":"agent_joined","agent":"d1","text":"d1 joined"})",
                             R"({"process":"d1","event":"joining","agent":"d1","text":"joining scenario 'x'"})",
                             R"({"process":"world","event":"all_joined","step":0,"text":"all 4 agents joined"})"}));
  std::filesystem::remove(path);
}

TEST(EventLog, AFileThatCannotBeOpenedIsAnErrorNamingIt) {
  try {
    const EventLog log("/nonexistent-dir/events.jsonl", "world");
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--log-json: cannot open /nonexistent-dir/events.jsonl"), std::string::npos);
  }
}

}  // namespace
}  // namespace herding::agents
