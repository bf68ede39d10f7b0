#include "tools/logger/wire/wire_samples.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>

#include "common/io/scenario_loader.h"
#include "herdingPubSubTypes.h"

namespace herding::logger {

namespace {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

template <typename PubSub, typename Msg>
std::vector<std::uint8_t> serialize(Msg& m) {
  PubSub type;
  Payload payload(type.getSerializedSizeProvider(&m)());
  if (!type.serialize(&m, &payload)) return {};
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

template <typename PubSub, typename Msg>
bool deserialize(const std::vector<std::uint8_t>& bytes, Msg& m) {
  if (bytes.size() < 4) return false;
  PubSub type;
  Payload payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  try {
    return type.deserialize(&payload, &m);
  } catch (...) {
    return false;
  }
}

template <typename PubSub, typename Msg>
void takeTyped(dds::fdds::DataReader* reader, dds::TopicKind kind, std::vector<RawSample>& out) {
  Msg m;
  dds::fdds::SampleInfo info;
  while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    RawSample s;
    s.kind = kind;
    s.cdr = serialize<PubSub>(m);
    s.publish_ns = static_cast<std::uint64_t>(info.source_timestamp.to_ns());
    if (dds::perAgent(kind)) {  // FNV-1a over the instance handle's 16 bytes
      std::uint64_t h = 14695981039346656037ULL;
      for (std::size_t i = 0; i < 16; ++i) h = (h ^ info.instance_handle.value[i]) * 1099511628211ULL;
      s.instance = h;
    }
    s.receive_ns = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count());
    out.push_back(std::move(s));
  }
}

template <typename PubSub, typename Msg>
WriteResult writeTyped(dds::fdds::DataWriter* writer, const std::vector<std::uint8_t>& cdr) {
  Msg m;
  if (!deserialize<PubSub>(cdr, m)) return WriteResult::kUndecodable;
  return writer->write(&m) ? WriteResult::kWritten : WriteResult::kNotWritten;
}

const char* phaseName(msg::RunPhase p) {
  switch (p) {
    case msg::PHASE_JOINING: return "JOINING";
    case msg::PHASE_RUNNING: return "RUNNING";
    case msg::PHASE_FINISHED: return "FINISHED";
  }
  return "?";
}

std::string xy(double x, double y) { return "(" + core::formatDouble(x) + ", " + core::formatDouble(y) + ")"; }

}  // namespace

const std::vector<TopicInfo>& topics() {
  static const std::vector<TopicInfo> all = {
      {dds::TopicKind::kScenario, "scenario", dds::kScenarioTopic, "herding::msg::ScenarioDescription"},
      {dds::TopicKind::kWorldState, "world_state", dds::kWorldStateTopic, "herding::msg::WorldState"},
      {dds::TopicKind::kCommand, "command", dds::kCommandTopic, "herding::msg::Command"},
      {dds::TopicKind::kDiagnostics, "diagnostics", dds::kDiagnosticsTopic, "herding::msg::Diagnostics"},
  };
  return all;
}

std::optional<TopicInfo> findTopic(const std::string& name) {
  for (const TopicInfo& t : topics()) {
    if (name == t.short_name || name == t.topic) return t;
  }
  return std::nullopt;
}

std::string topicNames() {
  std::string names;
  for (const TopicInfo& t : topics()) names += (names.empty() ? "" : ", ") + std::string(t.short_name);
  return names;
}

void takeRaw(dds::fdds::DataReader* reader, dds::TopicKind kind, std::vector<RawSample>& out) {
  switch (kind) {
    case dds::TopicKind::kScenario:
      takeTyped<msg::ScenarioDescriptionPubSubType, msg::ScenarioDescription>(reader, kind, out);
      break;
    case dds::TopicKind::kWorldState: takeTyped<msg::WorldStatePubSubType, msg::WorldState>(reader, kind, out); break;
    case dds::TopicKind::kCommand: takeTyped<msg::CommandPubSubType, msg::Command>(reader, kind, out); break;
    case dds::TopicKind::kDiagnostics:
      takeTyped<msg::DiagnosticsPubSubType, msg::Diagnostics>(reader, kind, out);
      break;
  }
}

WriteResult writeRaw(dds::fdds::DataWriter* writer, dds::TopicKind kind, const std::vector<std::uint8_t>& cdr) {
  switch (kind) {
    case dds::TopicKind::kScenario:
      return writeTyped<msg::ScenarioDescriptionPubSubType, msg::ScenarioDescription>(writer, cdr);
    case dds::TopicKind::kWorldState: return writeTyped<msg::WorldStatePubSubType, msg::WorldState>(writer, cdr);
    case dds::TopicKind::kCommand: return writeTyped<msg::CommandPubSubType, msg::Command>(writer, cdr);
    case dds::TopicKind::kDiagnostics: return writeTyped<msg::DiagnosticsPubSubType, msg::Diagnostics>(writer, cdr);
  }
  return WriteResult::kUndecodable;
}

bool decode(const std::vector<std::uint8_t>& cdr, msg::WorldState& out) {
  return deserialize<msg::WorldStatePubSubType>(cdr, out);
}
bool decode(const std::vector<std::uint8_t>& cdr, msg::Command& out) {
  return deserialize<msg::CommandPubSubType>(cdr, out);
}
bool decode(const std::vector<std::uint8_t>& cdr, msg::ScenarioDescription& out) {
  return deserialize<msg::ScenarioDescriptionPubSubType>(cdr, out);
}
bool decode(const std::vector<std::uint8_t>& cdr, msg::Diagnostics& out) {
  return deserialize<msg::DiagnosticsPubSubType>(cdr, out);
}

std::string agentOf(dds::TopicKind kind, const std::vector<std::uint8_t>& cdr) {
  if (kind == dds::TopicKind::kCommand) {
    msg::Command c;
    return decode(cdr, c) ? c.agent_id() : "";
  }
  if (kind == dds::TopicKind::kDiagnostics) {
    msg::Diagnostics d;
    return deserialize<msg::DiagnosticsPubSubType>(cdr, d) ? d.agent_id() : "";
  }
  return "";
}

bool isEndOfRun(const std::vector<std::uint8_t>& cdr) {
  msg::WorldState s;
  return decode(cdr, s) && s.phase() == msg::PHASE_FINISHED;
}

namespace {

using nlohmann::ordered_json;

std::string describeScenario(const msg::ScenarioDescription& s, bool json) {
  if (json) {
    return ordered_json{{"topic", "scenario"},
                        {"run_id", s.run_id()},
                        {"name", s.name()},
                        {"defender_count", s.defender_count()},
                        {"yaml", s.yaml()}}
        .dump();
  }
  return "scenario '" + s.name() + "' run " + std::to_string(s.run_id()) + ", " + std::to_string(s.defender_count()) +
         " defenders, " + std::to_string(s.yaml().size()) + " bytes of YAML";
}

// "" when `id` is given and the state holds no such agent.
std::string describeState(const msg::WorldState& s, bool json, const std::string& id) {
  ordered_json agents = ordered_json::array();
  std::ostringstream text;
  text << "step " << s.step() << " t " << core::formatDouble(s.time()) << " " << phaseName(s.phase());
  if (s.phase() == msg::PHASE_FINISHED) text << " outcome " << s.outcome();
  bool kept = id.empty();
  for (const msg::AgentStatus& a : s.agents()) {
    if (!id.empty() && a.id() != id) continue;
    kept = true;
    text << " | " << a.id() << " " << xy(a.position().x(), a.position().y()) << " v "
         << xy(a.velocity().x(), a.velocity().y()) << (a.alive() ? "" : " DEAD");
    agents.push_back({{"id", a.id()},
                      {"role", a.role() == msg::ROLE_ATTACKER ? "attacker" : "defender"},
                      {"x", a.position().x()},
                      {"y", a.position().y()},
                      {"vx", a.velocity().x()},
                      {"vy", a.velocity().y()},
                      {"alive", a.alive()}});
  }
  if (!kept) return "";
  if (json) {
    return ordered_json{{"topic", "world_state"}, {"run_id", s.run_id()},          {"step", s.step()},
                        {"time", s.time()},       {"phase", phaseName(s.phase())}, {"outcome", s.outcome()},
                        {"agents", agents}}
        .dump();
  }
  return text.str();
}

std::string describeCommand(const msg::Command& c, bool json) {
  if (json) {
    return ordered_json{{"topic", "command"}, {"agent_id", c.agent_id()}, {"run_id", c.run_id()},
                        {"step", c.step()},   {"vx", c.velocity().x()},   {"vy", c.velocity().y()}}
        .dump();
  }
  return c.agent_id() + " step " + std::to_string(c.step()) +
         (c.step() == -1 ? " (join)" : " v " + xy(c.velocity().x(), c.velocity().y()));
}

std::string describeDiagnostics(const msg::Diagnostics& d, bool json) {
  if (json) {
    return ordered_json{{"topic", "diagnostics"},
                        {"agent_id", d.agent_id()},
                        {"step", d.step()},
                        {"mode", d.mode()},
                        {"psi", d.psi()},
                        {"psi_prime", d.psi_prime()},
                        {"psi_prime_rate", d.psi_prime_rate()},
                        {"goal_x", d.goal().x()},
                        {"goal_y", d.goal().y()}}
        .dump();
  }
  return d.agent_id() + " step " + std::to_string(d.step()) + " " + d.mode() + " psi " + core::formatDouble(d.psi()) +
         " psi' " + core::formatDouble(d.psi_prime()) + " rate " + core::formatDouble(d.psi_prime_rate()) + " goal " +
         xy(d.goal().x(), d.goal().y());
}

}  // namespace

std::string describe(dds::TopicKind kind, const std::vector<std::uint8_t>& cdr, bool json, const std::string& id) {
  std::string bad = "<undecodable sample, " + std::to_string(cdr.size()) + " bytes>";
  switch (kind) {
    case dds::TopicKind::kScenario: {
      msg::ScenarioDescription s;
      return deserialize<msg::ScenarioDescriptionPubSubType>(cdr, s) ? describeScenario(s, json) : bad;
    }
    case dds::TopicKind::kWorldState: {
      msg::WorldState s;
      return decode(cdr, s) ? describeState(s, json, id) : bad;
    }
    case dds::TopicKind::kCommand: {
      msg::Command c;
      if (!decode(cdr, c)) return bad;
      return id.empty() || c.agent_id() == id ? describeCommand(c, json) : "";
    }
    case dds::TopicKind::kDiagnostics: {
      msg::Diagnostics d;
      if (!deserialize<msg::DiagnosticsPubSubType>(cdr, d)) return bad;
      return id.empty() || d.agent_id() == id ? describeDiagnostics(d, json) : "";
    }
  }
  return bad;
}

}  // namespace herding::logger
