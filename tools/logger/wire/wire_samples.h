#pragma once
// The logger's view of the project's topics: raw CDR payloads (as recorded in MCAP) to and from
// the generated types, and one readable or JSON line per sample.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agents/dds/dds_entities.h"
#include "herding.h"

namespace herding::logger {

struct TopicInfo {
  dds::TopicKind kind;
  const char* short_name;  // as typed on the command line: scenario, world_state, ...
  const char* topic;       // the DDS topic name
  const char* type_name;   // the IDL type, the MCAP schema name
};
const std::vector<TopicInfo>& topics();
// By short or full name; nullopt if the project has no such topic.
std::optional<TopicInfo> findTopic(const std::string& name);
std::string topicNames();  // "scenario, world_state, command, diagnostics"

// The IDL text of idl/herding.idl (the MCAP schema data, encoding omgidl).
const std::string& idlText();

// One sample as taken from the wire.
struct RawSample {
  dds::TopicKind kind;
  std::vector<std::uint8_t> cdr;  // the serialized payload, encapsulation header included
  std::uint64_t publish_ns = 0;   // the writer's source timestamp
  std::uint64_t receive_ns = 0;   // when the logger took it
  std::uint64_t instance = 0;     // a keyed topic's instance (an agent's commands) as a number; 0: unkeyed
};

// Takes every pending sample of `reader` (whose topic is `kind`) as CDR bytes.
void takeRaw(dds::fdds::DataReader* reader, dds::TopicKind kind, std::vector<RawSample>& out);

// Writes a recorded payload back on the wire with `writer` (its topic must be `kind`).
// kNotWritten: the writer refused it for now (a keep-all writer whose history is full); retry.
enum class WriteResult { kWritten, kUndecodable, kNotWritten };
WriteResult writeRaw(dds::fdds::DataWriter* writer, dds::TopicKind kind, const std::vector<std::uint8_t>& cdr);

// The agent id of a keyed sample (command, diagnostics); "" otherwise or if it does not decode.
std::string agentOf(dds::TopicKind kind, const std::vector<std::uint8_t>& cdr);

// True if a world-state payload is the end of the run.
bool isEndOfRun(const std::vector<std::uint8_t>& cdr);

// One line for `echo`: readable, or JSON with --json. `id` keeps only that agent ("" for all);
// returns "" when nothing of the sample is kept. "<undecodable ...>" for bad bytes.
std::string describe(dds::TopicKind kind, const std::vector<std::uint8_t>& cdr, bool json, const std::string& id);

// Decoding helpers for export.
bool decode(const std::vector<std::uint8_t>& cdr, msg::WorldState& out);
bool decode(const std::vector<std::uint8_t>& cdr, msg::Command& out);
bool decode(const std::vector<std::uint8_t>& cdr, msg::ScenarioDescription& out);
bool decode(const std::vector<std::uint8_t>& cdr, msg::Diagnostics& out);

}  // namespace herding::logger
