// agents/roster: which token is whose, and the names each process shows on the wire.
#include "agents/dds/roster.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using herding::dds::Roster;
using herding::dds::SecurityError;

class RosterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/roster_testXXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void write(const std::string& text) { std::ofstream(dir_ + "/roster.txt") << text; }
  // The message of the SecurityError that loading (and asking for `id`) throws, or "".
  std::string error(const std::string& id = "world") {
    try {
      Roster(dir_).partitionOf(id);
    } catch (const SecurityError& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

TEST_F(RosterTest, UnsecuredNamesAreReadable) {
  const Roster plain;
  EXPECT_FALSE(plain.secured());
  EXPECT_EQ(plain.participantNameOf("world"), "herd_world");
  EXPECT_EQ(plain.participantNameOf("standby"), "herd_world_standby");
  EXPECT_EQ(plain.participantNameOf("d2"), "herd_d2");
  EXPECT_EQ(plain.partitionOf("a3"), "a3");
  EXPECT_EQ(plain.idOfParticipant("herd_attacker"), "attacker");
  EXPECT_EQ(plain.idOfParticipant("herd_world_standby"), "standby");
  EXPECT_EQ(plain.idOfParticipant("intruder"), std::nullopt);
  EXPECT_FALSE(plain.securityFilesOf("d1").has_value());
}

TEST_F(RosterTest, SecuredNamesAreTheTokens) {
  write("# comment\nworld 0123456789abcdef\n\nattacker fedcba9876543210  # the attacker\nd1 00112233aabbccdd\n");
  const Roster roster(dir_);
  EXPECT_TRUE(roster.secured());
  EXPECT_EQ(roster.participantNameOf("world"), "0123456789abcdef");
  EXPECT_EQ(roster.partitionOf("attacker"), "fedcba9876543210");
  EXPECT_EQ(roster.idOfParticipant("00112233aabbccdd"), "d1");
  EXPECT_EQ(roster.idOfPartition("fedcba9876543210"), "attacker");
  EXPECT_EQ(roster.idOfParticipant("herd_d1"), std::nullopt);
  EXPECT_TRUE(roster.holds("d1"));
  EXPECT_FALSE(roster.holds("d2"));
  EXPECT_EQ(roster.ids(), (std::vector<std::string>{"world", "attacker", "d1"}));
  const auto files = roster.securityFilesOf("d1");
  ASSERT_TRUE(files.has_value());
  EXPECT_EQ(files->subject, "CN=00112233aabbccdd");
  EXPECT_EQ(files->identity_certificate, dir_ + "/d1/cert.pem");
}

TEST_F(RosterTest, BadRostersNameTheFileAndTheLine) {
  const std::string path = dir_ + "/roster.txt";
  EXPECT_NE(error().find("security: " + path + ": cannot read it (No such file or directory)"), std::string::npos);
  write("world 0123456789abcdef\nrobot! 1123456789abcdef\n");
  EXPECT_NE(error().find(path + ":2: 'robot!' is not an id"), std::string::npos) << error();
  write("world 0123456789abcdef\nd1 XYZ\n");
  EXPECT_NE(error().find(path + ":2: the token of d1 must be 8 to 64 lowercase hex digits, not 'XYZ'"),
            std::string::npos);
  write("world d12345678\n");  // a token that reads as an id
  EXPECT_NE(error().find(path + ":1: the token of world must be"), std::string::npos) << error();
  write("world 0123456789abcdef\nd1 0123456789abcdef\n");
  EXPECT_NE(error().find(path + ":2: d1 has the token of world"), std::string::npos) << error();
  write("world 0123456789abcdef\nworld 1123456789abcdef\n");
  EXPECT_NE(error().find(path + ":2: world is listed twice"), std::string::npos) << error();
  write("world 0123456789abcdef extra\n");
  EXPECT_NE(error().find(path + ":1: expected '<id> <token>'"), std::string::npos) << error();
  write("# nobody\n");
  EXPECT_NE(error().find(path + ": lists no identity"), std::string::npos) << error();
  write("world 0123456789abcdef\nnorth 1123456789abcdef\n");
  EXPECT_EQ(Roster(dir_).partitionOf("north"), "1123456789abcdef");
  write("world 0123456789abcdef\n");
  EXPECT_NE(error("d4").find(path + ": no identity for 'd4' (it has world;"), std::string::npos) << error("d4");
  EXPECT_EQ(error("world"), "");
}

TEST(RosterIds, GenericAgentIds) {
  // Not only attacker and a1..aM: scenarios may name their attackers (north, east-2).
  for (const char* id : {"world", "standby", "logger", "attacker", "a1", "a12", "d1", "d100", "north", "east-2"}) {
    EXPECT_TRUE(herding::dds::isRosterId(id)) << id;
  }
  for (const char* id : {"", "d 1", "x!", "herd/d1", "abcdefghijklmnopqrstuvwxyz0123456"}) {
    EXPECT_FALSE(herding::dds::isRosterId(id)) << id;
  }
}

}  // namespace
