#include "tools/logger/mcap/mcap_file.h"

#include <array>
#include <cstring>
#include <fstream>
#include <iterator>

namespace herding::mcap {

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Little-endian serialisation of the spec's primitive types.
class Bytes {
 public:
  std::vector<std::uint8_t> data;
  template <typename T>
  void put(T value) {
    for (std::size_t i = 0; i < sizeof(T); ++i) data.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
  }
  void str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    data.insert(data.end(), s.begin(), s.end());
  }
  void raw(const std::uint8_t* p, std::size_t n) { data.insert(data.end(), p, p + n); }
};

std::vector<std::uint8_t> record(std::uint8_t op, const std::vector<std::uint8_t>& body) {
  Bytes b;
  b.put<std::uint8_t>(op);
  b.put<std::uint64_t>(body.size());
  b.raw(body.data(), body.size());
  return b.data;
}

std::vector<std::uint8_t> schemaRecord(const Schema& s) {
  Bytes b;
  b.put<std::uint16_t>(s.id);
  b.str(s.name);
  b.str(s.encoding);
  b.str(s.data);  // bytes: uint32 length + data, the same layout as a string
  return record(kSchema, b.data);
}

std::vector<std::uint8_t> channelRecord(const Channel& c) {
  Bytes b;
  b.put<std::uint16_t>(c.id);
  b.put<std::uint16_t>(c.schema_id);
  b.str(c.topic);
  b.str(c.message_encoding);
  Bytes map;
  for (const auto& [k, v] : c.metadata) {
    map.str(k);
    map.str(v);
  }
  b.put<std::uint32_t>(static_cast<std::uint32_t>(map.data.size()));
  b.raw(map.data.data(), map.data.size());
  return record(kChannel, b.data);
}

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

Writer::Writer(const std::string& path, const Options& options) : path_(path), options_(options) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw McapError(path + ": cannot write: " + std::strerror(errno));
  emit(std::vector<std::uint8_t>(kMagic, kMagic + 8));
  Bytes header;
  header.str(options_.profile);
  header.str("herding-defense herd_logger");
  emit(record(kHeader, header.data));
  std::fflush(file_);
}

Writer::~Writer() {
  if (!closed_ && file_) {
    try {
      close();
    } catch (...) {}
  }
  if (file_) std::fclose(file_);
}

void Writer::emit(const std::vector<std::uint8_t>& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw McapError(path_ + ": write failed: " + std::strerror(errno));
  }
  position_ += bytes.size();
}

std::uint16_t Writer::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};  // 0 means none
  schemas_.push_back(s);
  emit(schemaRecord(s));
  return s.id;
}

std::uint16_t Writer::addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  channels_.push_back(c);
  emit(channelRecord(c));
  std::fflush(file_);
  return c.id;
}

void Writer::write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                   const std::uint8_t* data, std::size_t size) {
  if (chunk_records_.empty()) chunk_start_ = chunk_end_ = log_time;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel_id].emplace_back(log_time, chunk_records_.size());
  Bytes b;
  b.put<std::uint16_t>(channel_id);
  b.put<std::uint32_t>(sequences_[channel_id]++);
  b.put<std::uint64_t>(log_time);
  b.put<std::uint64_t>(publish_time);
  b.raw(data, size);
  const std::vector<std::uint8_t> r = record(kMessage, b.data);
  chunk_records_.insert(chunk_records_.end(), r.begin(), r.end());
  if (message_count_ == 0) first_time_ = last_time_ = log_time;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_records_.size() >= options_.chunk_bytes) flushChunk();
}

void Writer::flushChunk() {
  if (chunk_records_.empty()) {
    std::fflush(file_);
    return;
  }
  Bytes body;
  body.put<std::uint64_t>(chunk_start_);
  body.put<std::uint64_t>(chunk_end_);
  body.put<std::uint64_t>(chunk_records_.size());
  body.put<std::uint32_t>(crc32(chunk_records_.data(), chunk_records_.size()));
  body.str("");  // no compression
  body.put<std::uint64_t>(chunk_records_.size());
  body.raw(chunk_records_.data(), chunk_records_.size());
  ChunkIndex index{chunk_start_, chunk_end_, position_, 0, 0, chunk_records_.size(), {}};
  const std::vector<std::uint8_t> chunk = record(kChunk, body.data);
  // Build the whole chunk and its indexes first, then write them in one go: a kill -9 leaves at
  // most one partial chunk at the end of the file.
  std::vector<std::uint8_t> out = chunk;
  index.length = chunk.size();
  const std::uint64_t index_start = position_ + chunk.size();
  for (const auto& [channel, entries] : chunk_index_) {
    Bytes m;
    m.put<std::uint16_t>(channel);
    m.put<std::uint32_t>(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, offset] : entries) {
      m.put<std::uint64_t>(time);
      m.put<std::uint64_t>(offset);
    }
    index.index_offsets[channel] = index_start + (out.size() - chunk.size());
    const std::vector<std::uint8_t> r = record(kMessageIndex, m.data);
    out.insert(out.end(), r.begin(), r.end());
  }
  index.index_length = out.size() - chunk.size();
  emit(out);
  std::fflush(file_);
  chunk_indexes_.push_back(index);
  chunk_records_.clear();
  chunk_index_.clear();
}

void Writer::close() {
  if (closed_) return;
  flushChunk();
  Bytes data_end;
  data_end.put<std::uint32_t>(0);  // data section CRC: optional, 0 = not given
  emit(record(kDataEnd, data_end.data));

  const std::uint64_t summary_start = position_;
  std::vector<std::pair<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>>> groups;
  const auto group = [&](std::uint8_t op, const std::vector<std::vector<std::uint8_t>>& records) {
    if (records.empty()) return;
    const std::uint64_t start = position_;
    for (const auto& r : records) emit(r);
    groups.push_back({op, {start, position_ - start}});
  };
  std::vector<std::vector<std::uint8_t>> records;
  for (const Schema& s : schemas_) records.push_back(schemaRecord(s));
  group(kSchema, records);
  records.clear();
  for (const Channel& c : channels_) records.push_back(channelRecord(c));
  group(kChannel, records);
  Bytes stats;
  stats.put<std::uint64_t>(message_count_);
  stats.put<std::uint16_t>(static_cast<std::uint16_t>(schemas_.size()));
  stats.put<std::uint32_t>(static_cast<std::uint32_t>(channels_.size()));
  stats.put<std::uint32_t>(0);  // attachments
  stats.put<std::uint32_t>(0);  // metadata
  stats.put<std::uint32_t>(static_cast<std::uint32_t>(chunk_indexes_.size()));
  stats.put<std::uint64_t>(first_time_);
  stats.put<std::uint64_t>(last_time_);
  Bytes counts;
  for (const auto& [channel, count] : channel_counts_) {
    counts.put<std::uint16_t>(channel);
    counts.put<std::uint64_t>(count);
  }
  stats.put<std::uint32_t>(static_cast<std::uint32_t>(counts.data.size()));
  stats.raw(counts.data.data(), counts.data.size());
  group(kStatistics, {record(kStatistics, stats.data)});
  records.clear();
  for (const ChunkIndex& c : chunk_indexes_) {
    Bytes b;
    b.put<std::uint64_t>(c.start_time);
    b.put<std::uint64_t>(c.end_time);
    b.put<std::uint64_t>(c.offset);
    b.put<std::uint64_t>(c.length);
    Bytes offsets;
    for (const auto& [channel, offset] : c.index_offsets) {
      offsets.put<std::uint16_t>(channel);
      offsets.put<std::uint64_t>(offset);
    }
    b.put<std::uint32_t>(static_cast<std::uint32_t>(offsets.data.size()));
    b.raw(offsets.data.data(), offsets.data.size());
    b.put<std::uint64_t>(c.index_length);
    b.str("");
    b.put<std::uint64_t>(c.size);  // compressed size = uncompressed size
    b.put<std::uint64_t>(c.size);
    records.push_back(record(kChunkIndex, b.data));
  }
  group(kChunkIndex, records);
  const std::uint64_t summary_offset_start = position_;
  for (const auto& [op, range] : groups) {
    Bytes b;
    b.put<std::uint8_t>(op);
    b.put<std::uint64_t>(range.first);
    b.put<std::uint64_t>(range.second);
    emit(record(kSummaryOffset, b.data));
  }
  Bytes footer;
  footer.put<std::uint64_t>(summary_start);
  footer.put<std::uint64_t>(summary_offset_start);
  footer.put<std::uint32_t>(0);  // summary CRC: optional, 0 = not given
  emit(record(kFooter, footer.data));
  emit(std::vector<std::uint8_t>(kMagic, kMagic + 8));
  closed_ = true;
  if (std::fflush(file_) != 0) throw McapError(path_ + ": write failed");
}

namespace {

class Cursor {
 public:
  Cursor(const std::string& path, const std::uint8_t* begin, std::size_t size, std::uint64_t base)
      : path_(path), p_(begin), size_(size), base_(base) {}
  bool done() const { return at_ >= size_; }
  std::uint64_t offset() const { return base_ + at_; }
  template <typename T>
  T get() {
    need(sizeof(T));
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(p_[at_ + i]) << (8 * i));
    at_ += sizeof(T);
    return v;
  }
  std::string str() {
    const std::uint32_t n = get<std::uint32_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(p_ + at_), n);
    at_ += n;
    return s;
  }
  const std::uint8_t* take(std::uint64_t n) {
    need(n);
    const std::uint8_t* q = p_ + at_;
    at_ += static_cast<std::size_t>(n);
    return q;
  }
  std::size_t remaining() const { return size_ - at_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw McapError(path_ + ": " + what + " at byte " + std::to_string(offset()));
  }

 private:
  void need(std::uint64_t n) const {
    if (n > size_ - at_) fail("truncated (a record runs past the end of the file)");
  }
  std::string path_;
  const std::uint8_t* p_;
  std::size_t size_;
  std::size_t at_ = 0;
  std::uint64_t base_;
};

void readRecords(Cursor& c, FileContents& out, const std::string& path, bool in_chunk, bool& ended) {
  while (!c.done() && !ended) {
    const std::uint8_t op = c.get<std::uint8_t>();
    const std::uint64_t length = c.get<std::uint64_t>();
    const std::uint64_t start = c.offset();
    Cursor body(path, c.take(length), static_cast<std::size_t>(length), start);
    switch (op) {
      case kSchema: {
        Schema s;
        s.id = body.get<std::uint16_t>();
        s.name = body.str();
        s.encoding = body.str();
        s.data = body.str();
        out.schemas[s.id] = s;
        break;
      }
      case kChannel: {
        Channel ch;
        ch.id = body.get<std::uint16_t>();
        ch.schema_id = body.get<std::uint16_t>();
        ch.topic = body.str();
        ch.message_encoding = body.str();
        const std::uint32_t map_bytes = body.get<std::uint32_t>();
        Cursor map(path, body.take(map_bytes), map_bytes, body.offset());
        while (!map.done()) {
          std::string k = map.str();
          ch.metadata[k] = map.str();
        }
        out.channels[ch.id] = ch;
        break;
      }
      case kMessage: {
        Message m;
        m.channel_id = body.get<std::uint16_t>();
        m.sequence = body.get<std::uint32_t>();
        m.log_time = body.get<std::uint64_t>();
        m.publish_time = body.get<std::uint64_t>();
        const std::size_t n = body.remaining();
        const std::uint8_t* d = body.take(n);
        m.data.assign(d, d + n);
        if (!out.channels.count(m.channel_id)) body.fail("message on an undeclared channel");
        out.messages.push_back(std::move(m));
        break;
      }
      case kChunk: {
        if (in_chunk) body.fail("chunk inside a chunk");
        body.get<std::uint64_t>();
        body.get<std::uint64_t>();
        const std::uint64_t uncompressed = body.get<std::uint64_t>();
        const std::uint32_t crc = body.get<std::uint32_t>();
        const std::string compression = body.str();
        if (!compression.empty()) body.fail("unsupported chunk compression '" + compression + "'");
        const std::uint64_t n = body.get<std::uint64_t>();
        if (n != uncompressed) body.fail("chunk sizes disagree");
        const std::uint8_t* records = body.take(n);
        if (crc != 0 && crc32(records, static_cast<std::size_t>(n)) != crc) body.fail("chunk CRC mismatch");
        Cursor inner(path, records, static_cast<std::size_t>(n), body.offset() - n);
        bool inner_ended = false;
        readRecords(inner, out, path, true, inner_ended);
        break;
      }
      case kDataEnd:
        if (in_chunk) body.fail("data end inside a chunk");
        ended = true;  // the summary repeats what was read
        out.has_summary = true;
        break;
      case kHeader:
      case kFooter: body.fail("unexpected header or footer record");
      default: break;  // indexes, statistics and records this reader does not need
    }
  }
}

}  // namespace

FileContents readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError(path + ": cannot open");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    throw McapError(path + ": not an MCAP file (no MCAP magic at the start)");
  }
  Cursor c(path, bytes.data() + 8, bytes.size() - 8, 8);
  if (c.done() || c.get<std::uint8_t>() != kHeader) c.fail("no header record");
  const std::uint64_t header_length = c.get<std::uint64_t>();
  c.take(header_length);
  FileContents out;
  bool ended = false;
  readRecords(c, out, path, false, ended);
  if (!ended) c.fail("truncated: the file ends before its data-end record");
  if (bytes.size() < 16 + 8 || std::memcmp(bytes.data() + bytes.size() - 8, kMagic, 8) != 0) {
    throw McapError(path + ": truncated: no MCAP magic at the end (the data section is complete, the summary is cut)");
  }
  return out;
}

}  // namespace herding::mcap
