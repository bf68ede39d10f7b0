#include "tools/logger/mcap/mcap_file.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

namespace herding::mcap {
namespace {

std::string tempPath(const std::string& name) { return ::testing::TempDir() + "/" + name; }

std::vector<char> bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string& path, const std::vector<char>& bytes, std::size_t size) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(size));
}

TEST(Mcap, Crc32MatchesTheStandardCheckValue) {
  const std::string text = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()), 0xCBF43926u);
}

TEST(Mcap, WrittenFileReadsBackWithEveryMessageAcrossChunks) {
  const std::string path = tempPath("round_trip.mcap");
  {
    Writer::Options options;
    options.chunk_bytes = 1000;  // many chunks
    Writer w(path, options);
    const auto schema = w.addSchema("pkg::Type", "omgidl", "struct Type { long x; };");
    const auto a = w.addChannel(schema, "topic/a", "cdr", {{"k", "v"}});
    const auto b = w.addChannel(schema, "topic/b", "cdr");
    for (std::uint32_t i = 0; i < 500; ++i) {
      const std::uint8_t payload[4] = {0, 1, static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8)};
      w.write(i % 3 ? a : b, 1000 + i, 900 + i, payload, sizeof payload);
    }
    w.close();
    EXPECT_EQ(w.messagesWritten(), 500u);
  }
  const FileContents f = readFile(path);
  EXPECT_TRUE(f.has_summary);
  ASSERT_EQ(f.schemas.size(), 1u);
  EXPECT_EQ(f.schemas.at(1).name, "pkg::Type");
  ASSERT_EQ(f.channels.size(), 2u);
  EXPECT_EQ(f.channels.at(0).metadata.at("k"), "v");
  ASSERT_EQ(f.messages.size(), 500u);
  for (std::uint32_t i = 0; i < 500; ++i) {
    EXPECT_EQ(f.messages[i].log_time, 1000 + i);
    EXPECT_EQ(f.messages[i].publish_time, 900 + i);
    EXPECT_EQ(f.messages[i].data[2], static_cast<std::uint8_t>(i));
  }
}

TEST(Mcap, RejectsFilesThatAreNotMcapOrAreCutShortOrCorrupt) {
  const std::string good = tempPath("good.mcap");
  {
    Writer w(good, {});
    const auto c = w.addChannel(w.addSchema("T", "omgidl", "x"), "t", "cdr");
    const std::uint8_t payload[3] = {1, 2, 3};
    for (int i = 0; i < 10; ++i) w.write(c, static_cast<std::uint64_t>(i), 0, payload, 3);
    w.close();
  }
  const std::vector<char> bytes = bytesOf(good);
  const std::string text = tempPath("text.mcap");
  std::ofstream(text) << "name: not an mcap file\n";
  EXPECT_THROW(readFile(text), McapError);
  try {
    readFile(text);
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos);
  }
  const std::string cut = tempPath("cut.mcap");
  writeBytes(cut, bytes, bytes.size() - 40);
  try {
    readFile(cut);
    FAIL() << "a truncated file was accepted";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  // Flip a byte of the first message payload: the chunk CRC catches it.
  std::vector<char> corrupt = bytes;
  const std::string needle("\x01\x02\x03", 3);
  const auto at = std::string(corrupt.begin(), corrupt.end()).find(needle);
  ASSERT_NE(at, std::string::npos);
  corrupt[at] = 9;
  const std::string bad = tempPath("bad_crc.mcap");
  writeBytes(bad, corrupt, corrupt.size());
  try {
    readFile(bad);
    FAIL() << "a corrupt chunk was accepted";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readFile(tempPath("does_not_exist.mcap")), McapError);
}

}  // namespace
}  // namespace herding::mcap
