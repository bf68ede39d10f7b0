#pragma once
// A writer and a reader of MCAP files (https://mcap.dev/spec, major version 0), written from the
// public specification: chunked (uncompressed), message indexes after each chunk, a summary
// section (schemas, channels, statistics, chunk indexes) with summary offsets, and a footer.
// A file cut short (kill -9) stays readable by a streaming reader up to its last complete chunk,
// because every chunk is written whole and flushed.
#include <cstdint>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace herding::mcap {

class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Schema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;  // "omgidl"
  std::string data;      // the IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // "cdr"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      // ns since the epoch
  std::uint64_t publish_time = 0;  // ns since the epoch
  std::vector<std::uint8_t> data;
};

// CRC-32 (ISO-HDLC, the zlib one) as MCAP uses it.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

class Writer {
 public:
  struct Options {
    std::size_t chunk_bytes = std::size_t{512} * 1024;  // close a chunk once it holds this much
    std::string profile;                                // header profile ("" is allowed)
  };
  Writer(const std::string& path, const Options& options);  // throws McapError
  ~Writer();                                                // closes the file properly if close() was not called
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  std::uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  void write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time, const std::uint8_t* data,
             std::size_t size);
  // Writes the open chunk and its message indexes to the file and flushes it.
  void flushChunk();
  // Ends the data section and writes the summary, summary offsets and footer.
  void close();

  std::uint64_t messagesWritten() const { return message_count_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_time, end_time, offset, length, index_length, size;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  void emit(const std::vector<std::uint8_t>& bytes);

  std::FILE* file_ = nullptr;
  std::string path_;
  Options options_;
  std::uint64_t position_ = 0;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::map<std::uint16_t, std::uint32_t> sequences_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  // The open chunk.
  std::vector<std::uint8_t> chunk_records_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::vector<ChunkIndex> chunk_indexes_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  bool closed_ = false;
};

// Reads a whole file record by record, chunks included. Throws McapError with the file and the
// byte offset on anything malformed or cut short.
struct FileContents {
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Message> messages;
  bool has_summary = false;
};
FileContents readFile(const std::string& path);

}  // namespace herding::mcap
