// herd_logger: watch, record, replay and export runs from the wire, like `ros2 topic` and
// `ros2 bag` for the herding topics. MCAP files follow the public specification.
#include <CLI/CLI.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "agents/dds/dds_entities.h"
#include "agents/dds/handshake_watch.h"
#include "agents/dds/roster.h"
#include "agents/dds/translators.h"
#include "agents/nodes/cli_options.h"
#include "agents/nodes/process_signals.h"
#include "common/herding/herding_model.h"
#include "common/io/run_output.h"
#include "common/io/scenario_loader.h"
#include "common/protocol/state_read_gate.h"
#include "common/sim/safety_metrics.h"
#include "tools/logger/mcap/mcap_file.h"
#include "tools/logger/recording/recorder.h"
#include "tools/logger/recording/run_export.h"
#include "tools/logger/scene/scene.h"
#include "tools/logger/serve.h"
#include "tools/logger/wire/taps.h"
#include "tools/logger/wire/wire_samples.h"

namespace {

namespace dds = herding::dds;
namespace core = herding::core;
namespace logger = herding::logger;
namespace msg = herding::msg;
namespace mcap = herding::mcap;
namespace agents = herding::agents;
using Clock = std::chrono::steady_clock;
namespace fdds = eprosima::fastdds::dds;

constexpr int kOk = 0;
constexpr int kBadInput = 2;
// How long play waits for a reader of each topic it plays before it starts anyway.
constexpr std::chrono::seconds kReadersWait{5};
// How long play retries a sample its readers do not acknowledge before it drops it.
constexpr std::chrono::seconds kUndeliverableAfter{10};

// --security DIR: the logger's own identity, DIR/logger/ (it may read every topic, write none),
// and the keystore's roster, to tell who is who (agents/dds/roster.h).
std::string security_dir;
const dds::Roster& roster() {
  static const dds::Roster loaded(security_dir);
  return loaded;
}
// The logger's participant: secured, its opaque token and identity; unsecured, herd_logger.
dds::Participant loggerParticipant(int domain, fdds::DomainParticipantListener* listener = nullptr) {
  return dds::Participant(domain, roster().participantNameOf("logger"), roster().securityFilesOf("logger"), listener);
}
// The partition a player writes agent `id`'s samples in: where that agent itself would.
std::string partitionOf(const std::string& id) { return roster().holds(id) ? roster().partitionOf(id) : id; }

bool chooseTopics(const std::vector<std::string>& names, std::vector<logger::TopicInfo>& out) {
  if (names.empty()) {
    out = logger::topics();
    return true;
  }
  for (const std::string& n : names) {
    const auto t = logger::findTopic(n);
    if (!t) {
      std::cerr << "herd_logger: unknown topic '" << n << "'; the topics are " << logger::topicNames() << "\n";
      return false;
    }
    out.push_back(*t);
  }
  return true;
}

bool timeUp(Clock::time_point start, double duration) {
  return duration > 0 && std::chrono::duration<double>(Clock::now() - start).count() >= duration;
}

// ---- record (tools/logger/recording/recorder.h) ----
int record(int domain, const std::string& path, const std::vector<std::string>& names, double duration) {
  std::vector<logger::TopicInfo> chosen;
  if (!chooseTopics(names, chosen)) return kBadInput;
  std::unique_ptr<logger::Recorder> recorder;
  try {
    recorder = std::make_unique<logger::Recorder>(logger::Recorder::Options{domain, path, chosen, duration}, roster());
  } catch (const mcap::McapError& e) {
    std::cerr << "herd_logger: " << e.what() << "\n";
    return kBadInput;
  }
  std::cout << recorder->run([] { return agents::stopFlag().load(); }) << std::endl;
  return kOk;
}

// ---- echo / hz ----
int echo(int domain, const std::string& topic, const std::string& id, int every, bool json, double duration,
         long count) {
  std::vector<logger::TopicInfo> chosen;
  if (!chooseTopics({topic}, chosen)) return kBadInput;
  std::mutex mutex;
  long seen = 0, printed = 0;
  std::atomic<bool> done{false};
  dds::Participant participant = loggerParticipant(domain);
  logger::Taps taps(participant, chosen, [&](std::vector<logger::RawSample>& samples) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const logger::RawSample& s : samples) {
      if (done) return;
      const std::string line = logger::describe(s.kind, s.cdr, json, id);
      if (line.empty()) continue;
      if (seen++ % every != 0) continue;
      std::cout << line << "\n";
      if (count > 0 && ++printed >= count) done = true;
    }
    std::cout.flush();
  });
  const auto start = Clock::now();
  while (!done && !agents::stopFlag() && !timeUp(start, duration))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return kOk;
}

int hz(int domain, double duration) {
  std::mutex mutex;
  std::map<dds::TopicKind, long> counts;
  dds::Participant participant = loggerParticipant(domain);
  logger::Taps taps(participant, logger::topics(), [&](std::vector<logger::RawSample>& samples) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const logger::RawSample& s : samples) ++counts[s.kind];
  });
  const auto start = Clock::now();
  auto window = Clock::now();
  while (!agents::stopFlag() && !timeUp(start, duration)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const double elapsed = std::chrono::duration<double>(Clock::now() - window).count();
    if (elapsed < 1.0) continue;
    std::map<dds::TopicKind, long> now;
    {
      std::lock_guard<std::mutex> lock(mutex);
      now.swap(counts);
    }
    window = Clock::now();
    std::string line;
    for (const logger::TopicInfo& t : logger::topics()) {
      char cell[64];
      std::snprintf(cell, sizeof cell, "%s %.1f Hz", t.topic, static_cast<double>(now[t.kind]) / elapsed);
      line += (line.empty() ? "" : "   ") + std::string(cell);
    }
    std::cout << line << std::endl;
  }
  return kOk;
}

// ---- list ----
// What discovery reports of the others: this logger's own participant and endpoints are left out
// (a participant's listener hears of its own endpoints too).
class Discovery : public fdds::DomainParticipantListener {
 public:
  Discovery() {
    for (const logger::TopicInfo& t : logger::topics()) topics[key(t.topic, t.type_name)];  // shown even at 0
  }
  std::mutex mutex;
  std::map<std::string, std::string> participants;    // guid prefix -> name
  std::map<std::string, std::pair<int, int>> topics;  // "topic [type]" -> writers, readers
  void on_participant_discovery(fdds::DomainParticipant* self,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (own(self, info.info.m_guid)) return;
    std::ostringstream guid;
    guid << info.info.m_guid.guidPrefix;
    std::lock_guard<std::mutex> lock(mutex);
    if (info.status == eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) {
      participants[guid.str()] = info.info.m_participantName.to_string();
    } else if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
      participants.erase(guid.str());
    }
  }
  void on_publisher_discovery(fdds::DomainParticipant* self,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER || own(self, info.info.guid()))
      return;
    std::lock_guard<std::mutex> lock(mutex);
    ++topics[key(info.info.topicName().to_string(), info.info.typeName().to_string())].first;
  }
  void on_subscriber_discovery(fdds::DomainParticipant* self,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER || own(self, info.info.guid()))
      return;
    std::lock_guard<std::mutex> lock(mutex);
    ++topics[key(info.info.topicName().to_string(), info.info.typeName().to_string())].second;
  }

 private:
  static std::string key(const std::string& topic, const std::string& type) { return topic + " [" + type + "]"; }
  static bool own(fdds::DomainParticipant* self, const eprosima::fastrtps::rtps::GUID_t& guid) {
    return self != nullptr && guid.guidPrefix == self->guid().guidPrefix;
  }
};

// A participant's line: its name, and with a keystore the id the roster gives it (the name is
// then an opaque token).
std::string participantLine(const std::string& name, const std::string& guid) {
  if (!roster().secured()) return "  " + name + "  " + guid;
  const std::optional<std::string> id = roster().idOfParticipant(name);
  return "  " + (id ? *id : name) + "  " + guid + (id ? "  (as " + name + ")" : "  (not in the roster)");
}

int list(int domain, double duration) {
  Discovery discovery;
  std::mutex mutex;
  std::optional<msg::WorldState> latest;
  {
    // The listener is there from the participant's first moment: set afterwards, it missed the
    // participants discovered in between.
    dds::Participant participant = loggerParticipant(domain, &discovery);
    logger::Taps taps(participant, {*logger::findTopic("world_state")}, [&](std::vector<logger::RawSample>& samples) {
      msg::WorldState s;
      if (logger::decode(samples.back().cdr, s)) {
        std::lock_guard<std::mutex> lock(mutex);
        latest = s;
      }
    });
    const auto start = Clock::now();
    while (!agents::stopFlag() && !timeUp(start, duration)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    participant.get()->set_listener(nullptr);
  }
  std::lock_guard<std::mutex> lock(discovery.mutex);
  std::cout << "participants (" << discovery.participants.size() << "):\n";
  for (const auto& [guid, name] : discovery.participants) std::cout << participantLine(name, guid) << "\n";
  std::cout << "topics (writers/readers seen, besides this logger):\n";
  for (const auto& [name, counts] : discovery.topics) {
    std::cout << "  " << name << "  " << counts.first << " writers, " << counts.second << " readers\n";
  }
  std::lock_guard<std::mutex> state_lock(mutex);
  if (latest) {
    std::cout << "agents (world state step " << latest->step() << "):\n";
    for (const msg::AgentStatus& a : latest->agents()) {
      std::cout << "  " << a.id() << "  " << (a.role() == msg::ROLE_ATTACKER ? "attacker" : "defender") << "  "
                << (a.alive() ? "alive" : "DEAD") << (a.owner() == 0 ? "  (not joined)" : "") << "\n";
    }
  } else {
    std::cout << "agents: no world state seen (no world running on domain " << domain << "?)\n";
  }
  return kOk;
}

// ---- files ----
bool readMcap(const std::string& path, mcap::FileContents& out) {
  try {
    out = mcap::readFile(path);
    return true;
  } catch (const mcap::McapError& e) {
    std::cerr << "herd_logger: " << e.what() << "\n";
    return false;
  }
}

std::optional<dds::TopicKind> channelKind(const mcap::Channel& c) {
  const auto t = logger::findTopic(c.topic);
  return t ? std::optional<dds::TopicKind>(t->kind) : std::nullopt;
}

int info(const std::string& path) {
  mcap::FileContents file;
  if (!readMcap(path, file)) return kBadInput;
  std::map<std::uint16_t, long> counts;
  for (const mcap::Message& m : file.messages) ++counts[m.channel_id];
  std::cout << path << ": " << file.messages.size() << " messages, " << file.schemas.size() << " schemas, "
            << file.channels.size() << " channels" << (file.has_summary ? "" : " (no summary)") << "\n";
  for (const auto& [id, c] : file.channels) {
    std::cout << "  channel " << id << " " << c.topic << " (" << c.message_encoding << ", schema "
              << (file.schemas.count(c.schema_id) ? file.schemas[c.schema_id].name : "?") << "): " << counts[id]
              << " messages\n";
  }
  if (!file.messages.empty()) {
    std::cout << "  duration "
              << static_cast<double>(file.messages.back().log_time - file.messages.front().log_time) * 1e-9 << " s\n";
  }
  return kOk;
}

int play(int domain, const std::string& path, double rate, const std::vector<std::string>& names) {
  std::vector<logger::TopicInfo> chosen;
  if (!chooseTopics(names, chosen)) return kBadInput;
  mcap::FileContents file;
  if (!readMcap(path, file)) return kBadInput;
  std::set<dds::TopicKind> wanted;
  for (const logger::TopicInfo& t : chosen) wanted.insert(t.kind);
  dds::Participant participant = loggerParticipant(domain);
  std::map<std::pair<dds::TopicKind, std::string>, fdds::DataWriter*> writers;
  const auto writerFor = [&](dds::TopicKind kind, const std::string& partition) {
    auto& w = writers[{kind, partition}];
    // Keep-all on the reliable topics: a recorder that falls behind slows the replay down instead
    // of losing samples, as a keep-last writer of any depth may under load.
    const auto history = kind == dds::TopicKind::kDiagnostics ? dds::Participant::History::kKeepLast
                                                              : dds::Participant::History::kKeepAll;
    if (!w) w = participant.createWriter(kind, partition, 1000, 1, history);
    return w;
  };
  // Every writer first (one per topic and agent partition), then until each has a reader (at most
  // kReadersWait), as a live world's join phase gives them: what is written before a match is lost.
  for (const mcap::Message& m : file.messages) {
    const auto kind = channelKind(file.channels[m.channel_id]);
    if (!kind || !wanted.count(*kind)) continue;
    const bool keyed = dds::perAgent(*kind);
    writerFor(*kind, keyed ? partitionOf(logger::agentOf(*kind, m.data)) : "");
  }
  const auto matched = [&] {
    for (auto& [key, w] : writers) {
      fdds::PublicationMatchedStatus status;
      w->get_publication_matched_status(status);
      if (status.current_count == 0) return false;
    }
    return true;
  };
  for (const auto until = Clock::now() + kReadersWait; !matched() && Clock::now() < until && !agents::stopFlag();) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto start = Clock::now();
  const std::uint64_t first = file.messages.empty() ? 0 : file.messages.front().log_time;
  long written = 0, skipped = 0, undelivered = 0;
  for (const mcap::Message& m : file.messages) {
    if (agents::stopFlag()) break;
    const auto kind = channelKind(file.channels[m.channel_id]);
    if (!kind || !wanted.count(*kind)) continue;
    if (rate > 0) {
      std::this_thread::sleep_until(
          start + std::chrono::nanoseconds(static_cast<std::int64_t>(static_cast<double>(m.log_time - first) / rate)));
    }
    const bool keyed = dds::perAgent(*kind);
    fdds::DataWriter* w = writerFor(*kind, keyed ? partitionOf(logger::agentOf(*kind, m.data)) : "");
    // A full keep-all history: wait for the readers to acknowledge, a while at most.
    auto result = logger::writeRaw(w, *kind, m.data);
    for (const auto until = Clock::now() + kUndeliverableAfter;
         result == logger::WriteResult::kNotWritten && Clock::now() < until && !agents::stopFlag();) {
      result = logger::writeRaw(w, *kind, m.data);
    }
    if (result == logger::WriteResult::kWritten)
      ++written;
    else if (result == logger::WriteResult::kUndecodable)
      ++skipped;
    else
      ++undelivered;
  }
  for (auto& [key, w] : writers) w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  std::cout << "herd_logger: played " << written << " messages from " << path
            << (skipped ? ", " + std::to_string(skipped) + " undecodable skipped" : "")
            << (undelivered ? ", " + std::to_string(undelivered) + " not delivered (a reader stopped acknowledging)"
                            : "")
            << std::endl;
  return kOk;
}

// The same run folder as herd_sim, rebuilt from the recorded scenario, states and commands
// (tools/logger/recording/run_export.h); here only the decoding.
int exportRun(const std::string& path, const std::string& out_dir) {
  mcap::FileContents file;
  if (!readMcap(path, file)) return kBadInput;
  std::optional<logger::RecordedRun> run;
  std::uint64_t run_id = 0;
  for (const mcap::Message& m : file.messages) {
    msg::ScenarioDescription d;
    if (channelKind(file.channels[m.channel_id]) != dds::TopicKind::kScenario || !logger::decode(m.data, d)) continue;
    try {
      run = logger::RecordedRun{dds::scenarioFromWire(d), {}, {}};
      run_id = d.run_id();
      break;
    } catch (const core::ScenarioError& e) {
      std::cerr << "herd_logger: " << path << ": the recorded scenario is invalid: " << e.what() << "\n";
      return kBadInput;
    }
  }
  if (!run) {
    std::cerr << "herd_logger: " << path << ": no scenario recorded (record the scenario topic too)\n";
    return kBadInput;
  }
  for (const mcap::Message& m : file.messages) {
    const auto kind = channelKind(file.channels[m.channel_id]);
    if (kind == dds::TopicKind::kWorldState) {
      msg::WorldState s;
      core::WorldStateMessage plain;
      core::WorldState state;
      std::string why;
      if (!logger::decode(m.data, s)) continue;
      dds::fromWire(s, plain);
      if (plain.run_id == run_id && plain.phase != core::RunPhase::kJoining &&
          core::readWorldState(plain, run->scenario, state, why)) {
        run->states.emplace(state.step, state);  // resent states are the same: keep the first
      }
    } else if (kind == dds::TopicKind::kCommand) {
      msg::Command c;
      if (logger::decode(m.data, c) && c.run_id() == run_id && c.step() >= 0) {
        run->commands[c.step()][c.agent_id()] = {c.velocity().x(), c.velocity().y()};
      }
    }
  }
  try {
    const logger::ExportReport report = logger::exportRecordedRun(*run, out_dir);
    for (const std::string& w : report.warnings)
      std::cerr << "herd_logger: warning: " << path << ": " << w << std::endl;
    std::cout << core::summaryLine(report.summary) << std::endl;
    return kOk;
  } catch (const logger::ExportError& e) {
    std::cerr << "herd_logger: " << path << ": " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "herd_logger: " << e.what() << "\n";
  }
  return kBadInput;
}

// ---- serve (tools/logger/serve.*) ----
int serveLive(int domain, logger::ServeOptions options) {
  if (roster().secured()) {
    // A roster peer still unauthenticated after this long is a stuck handshake; a fresh
    // participant gets a fresh one.
    options.renew_after = core::kFastDds29Allowances.handshake_stuck_after;
    options.id_of = [](const std::string& name) { return roster().idOfParticipant(name); };
  }
  return logger::serve(
      [domain](fdds::DomainParticipantListener* listener) {
        return std::make_unique<dds::Participant>(domain, roster().participantNameOf("logger"),
                                                  roster().securityFilesOf("logger"), listener);
      },
      options);
}

// What the command line asks: the subcommand given and every option's value.
struct LoggerCommand {
  int domain = 0;
  double duration = 0;
  double list_duration = 2.0;
  std::string topic, id, output, input, out_dir;
  int every = 1;
  bool json = false;
  long count = 0;
  std::vector<std::string> names;
  double rate = 1.0;
  logger::ServeOptions serve_options;
  CLI::App *list = nullptr, *echo = nullptr, *hz = nullptr, *record = nullptr, *play = nullptr, *export_run = nullptr,
           *info = nullptr, *serve = nullptr;
};

void addDomainOptions(CLI::App* sub, LoggerCommand& c) {
  sub->add_option("--domain", c.domain, "DDS domain id")->check(CLI::Range(0, 232));
  sub->add_option("--security", security_dir,
                  "DDS Security keystore (tools/security/make-keys.sh); uses the identity DIR/logger/")
      ->check(CLI::ExistingDirectory);
}

// list, echo, hz: watching the live topics.
void addWatchCommands(CLI::App& app, LoggerCommand& c) {
  c.list = app.add_subcommand("list", "the participants, topics and agents (id, role, alive) on the domain");
  addDomainOptions(c.list, c);
  c.list->add_option("--duration", c.list_duration, "s of discovery before printing")
      ->check(herding::agents::positiveNumber());

  c.echo = app.add_subcommand("echo", "one line per sample of a topic");
  addDomainOptions(c.echo, c);
  c.echo->add_option("TOPIC", c.topic, "topic to print")->required();
  c.echo->add_option("--id", c.id, "only this agent (attacker, d1..)");
  c.echo->add_option("--every", c.every, "print every K-th sample")->check(CLI::Range(1, 1000000000));
  c.echo->add_flag("--json", c.json, "JSON lines");
  c.echo->add_option("--count", c.count, "stop after this many lines")->check(herding::agents::nonNegativeNumber());
  c.echo->add_option("--duration", c.duration, "stop after this many seconds")
      ->check(herding::agents::nonNegativeNumber());

  c.hz = app.add_subcommand("hz", "the rate of every topic, refreshed each second");
  addDomainOptions(c.hz, c);
  c.hz->add_option("--duration", c.duration, "stop after this many seconds")
      ->check(herding::agents::nonNegativeNumber());
}

// record, play, export, info: recordings.
void addRecordingCommands(CLI::App& app, LoggerCommand& c) {
  c.record = app.add_subcommand("record", "record topics to an MCAP file until the end of the run or SIGINT");
  addDomainOptions(c.record, c);
  c.record->add_option("-o,--output", c.output, "the MCAP file")->required();
  c.record->add_option("--topics", c.names, "topics to record (default: all)");
  c.record->add_option("--duration", c.duration, "stop after this many seconds")
      ->check(herding::agents::nonNegativeNumber());

  c.play = app.add_subcommand("play", "republish a recording with its original timing");
  addDomainOptions(c.play, c);
  c.play->add_option("FILE", c.input, "the MCAP file")->required();
  c.play->add_option("--rate", c.rate, "speed factor (2 = twice as fast; 0 = as fast as possible)")
      ->check(herding::agents::nonNegativeNumber());
  c.play->add_option("--topics", c.names, "topics to play (default: all)");

  c.export_run =
      app.add_subcommand("export", "write trajectory.csv and summary.json of a recorded run (as herd_sim does)");
  c.export_run->add_option("FILE", c.input, "the MCAP file")->required();
  c.export_run->add_option("--out", c.out_dir, "the run folder")->required();

  c.info = app.add_subcommand("info", "the channels and message counts of an MCAP file");
  c.info->add_option("FILE", c.input, "the MCAP file")->required();
}

void addServeCommand(CLI::App& app, LoggerCommand& c) {
  c.serve = app.add_subcommand(
      "serve", "the run live over the Foxglove WebSocket protocol, and a viewer page (http://HOST:PORT/)");
  addDomainOptions(c.serve, c);
  c.serve->add_option("--port", c.serve_options.port, "TCP port of the WebSocket and the page (0: any free one)");
  c.serve->add_option("--address", c.serve_options.address, "address to listen on");
  c.serve->add_option("--duration", c.serve_options.duration, "stop after this many seconds")
      ->check(herding::agents::nonNegativeNumber());
  c.serve
      ->add_option("--max-rate", c.serve_options.max_rate,
                   "at most this many messages a second to each client on each channel, the newest (0: every one)")
      ->check(herding::agents::nonNegativeNumber());
}

int runCommand(const LoggerCommand& c) {
  if (*c.list) return list(c.domain, c.list_duration);
  if (*c.echo) return echo(c.domain, c.topic, c.id, c.every, c.json, c.duration, c.count);
  if (*c.hz) return hz(c.domain, c.duration);
  if (*c.record) return record(c.domain, c.output, c.names, c.duration);
  if (*c.play) return play(c.domain, c.input, c.rate, c.names);
  if (*c.export_run) return exportRun(c.input, c.out_dir);
  if (*c.info) return info(c.input);
  if (*c.serve) return serveLive(c.domain, c.serve_options);
  return kBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "herd_logger: watch, record, replay and export herding runs from the DDS wire.\n"
      "Topics: scenario, world_state, command, diagnostics (or their full names herding/...)."};
  app.require_subcommand(1);
  LoggerCommand command;
  addWatchCommands(app, command);
  addRecordingCommands(app, command);
  addServeCommand(app, command);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kBadInput;
  }
  agents::installStopHandlers();
  try {
    return runCommand(command);
  } catch (const std::exception& e) {
    std::cerr << "herd_logger: " << e.what() << "\n";
    return kBadInput;
  }
}
