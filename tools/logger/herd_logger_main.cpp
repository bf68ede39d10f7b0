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

#include "agents/dds_entities.h"
#include "agents/process_signals.h"
#include "agents/translators.h"
#include "common/herding_model.h"
#include "common/run_output.h"
#include "common/safety_metrics.h"
#include "common/scenario_loader.h"
#include "tools/logger/mcap_file.h"
#include "tools/logger/wire_samples.h"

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

// --security DIR: the logger's own identity, DIR/logger/ (it may read every topic, write none).
std::string security_dir;
std::optional<dds::SecurityFiles> loggerSecurity() { return dds::securityFilesIn(security_dir, "logger"); }

// Readers on the chosen topics; every sample goes to `sink` on the middleware's thread.
class Taps : public fdds::DataReaderListener {
 public:
  using Sink = std::function<void(std::vector<logger::RawSample>&)>;
  Taps(dds::Participant& participant, const std::vector<logger::TopicInfo>& chosen, Sink sink)
      : sink_(std::move(sink)) {
    for (const logger::TopicInfo& t : chosen) {
      const bool keyed = t.kind == dds::TopicKind::kCommand || t.kind == dds::TopicKind::kDiagnostics;
      fdds::DataReader* r = participant.createReader(
          t.kind, keyed ? std::vector<std::string>{dds::kAnyAgentPartition} : std::vector<std::string>{},
          keyed ? 256 : 1, true);
      kinds_[r] = t.kind;
      readers_.push_back(r);
    }
    for (fdds::DataReader* r : readers_) r->set_listener(this);
  }
  ~Taps() override {
    for (fdds::DataReader* r : readers_) r->set_listener(nullptr);
  }
  void on_data_available(fdds::DataReader* reader) override {
    std::vector<logger::RawSample> samples;
    logger::takeRaw(reader, kinds_.at(reader), samples);
    if (!samples.empty()) sink_(samples);
  }

 private:
  Sink sink_;
  std::vector<fdds::DataReader*> readers_;
  std::map<fdds::DataReader*, dds::TopicKind> kinds_;
};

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

// ---- record ----
int record(int domain, const std::string& path, const std::vector<std::string>& names, double duration) {
  std::vector<logger::TopicInfo> chosen;
  if (!chooseTopics(names, chosen)) return kBadInput;
  std::unique_ptr<mcap::Writer> writer;
  try {
    writer = std::make_unique<mcap::Writer>(path, mcap::Writer::Options{});
  } catch (const mcap::McapError& e) {
    std::cerr << "herd_logger: " << e.what() << "\n";
    return kBadInput;
  }
  std::map<dds::TopicKind, std::uint16_t> channel;
  for (const logger::TopicInfo& t : chosen) {
    const std::uint16_t schema = writer->addSchema(t.type_name, "omgidl", logger::idlText());
    channel[t.kind] = writer->addChannel(schema, t.topic, "cdr", {{"dds_type", t.type_name}});
  }
  std::mutex mutex;
  std::condition_variable wake;
  std::vector<logger::RawSample> pending;
  std::atomic<bool> finished{false};
  std::uint64_t received = 0;
  dds::Participant participant(domain, "herd_logger", loggerSecurity());
  Taps taps(participant, chosen, [&](std::vector<logger::RawSample>& samples) {
    std::lock_guard<std::mutex> lock(mutex);
    for (logger::RawSample& s : samples) {
      if (s.kind == dds::TopicKind::kWorldState && logger::isEndOfRun(s.cdr)) finished = true;
      pending.push_back(std::move(s));
      ++received;
    }
    wake.notify_one();
  });
  std::cerr << "herd_logger: recording " << chosen.size() << " topics on domain " << domain << " to " << path << std::endl;
  const auto start = Clock::now();
  auto last_flush = Clock::now();
  std::optional<Clock::time_point> finished_at;
  std::vector<logger::RawSample> batch;
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mutex);
      wake.wait_for(lock, std::chrono::milliseconds(100));
      batch.swap(pending);
    }
    for (const logger::RawSample& s : batch) {
      writer->write(channel.at(s.kind), s.receive_ns, s.publish_ns, s.cdr.data(), s.cdr.size());
    }
    batch.clear();
    // A chunk at least every half second, flushed: a kill -9 loses at most that much.
    if (Clock::now() - last_flush > std::chrono::milliseconds(500)) {
      writer->flushChunk();
      last_flush = Clock::now();
    }
    if (finished && !finished_at) finished_at = Clock::now();
    // After the end of the run, wait a little for the last commands and diagnostics.
    if (finished_at && Clock::now() - *finished_at > std::chrono::milliseconds(300)) break;
    if (agents::stopFlag() || timeUp(start, duration)) break;
  }
  std::uint64_t total = 0;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const logger::RawSample& s : pending) {
      writer->write(channel.at(s.kind), s.receive_ns, s.publish_ns, s.cdr.data(), s.cdr.size());
    }
    pending.clear();
    total = received;
  }
  writer->close();
  std::cout << "herd_logger: " << total << " samples received, " << writer->messagesWritten() << " written to " << path
            << (finished ? " (end of run)" : "") << std::endl;
  return kOk;
}

// ---- echo / hz ----
int echo(int domain, const std::string& topic, const std::string& id, int every, bool json, double duration, long count) {
  std::vector<logger::TopicInfo> chosen;
  if (!chooseTopics({topic}, chosen)) return kBadInput;
  std::mutex mutex;
  long seen = 0, printed = 0;
  std::atomic<bool> done{false};
  dds::Participant participant(domain, "herd_logger", loggerSecurity());
  Taps taps(participant, chosen, [&](std::vector<logger::RawSample>& samples) {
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
  while (!done && !agents::stopFlag() && !timeUp(start, duration)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return kOk;
}

int hz(int domain, double duration) {
  std::mutex mutex;
  std::map<dds::TopicKind, long> counts;
  dds::Participant participant(domain, "herd_logger", loggerSecurity());
  Taps taps(participant, logger::topics(), [&](std::vector<logger::RawSample>& samples) {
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
class Discovery : public fdds::DomainParticipantListener {
 public:
  std::mutex mutex;
  std::map<std::string, std::string> participants;  // guid prefix -> name
  std::map<std::string, std::pair<int, int>> topics;  // "topic [type]" -> writers, readers
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    std::ostringstream guid;
    guid << info.info.m_guid.guidPrefix;
    std::lock_guard<std::mutex> lock(mutex);
    if (info.status == eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) {
      participants[guid.str()] = info.info.m_participantName.to_string();
    } else if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
      participants.erase(guid.str());
    }
  }
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard<std::mutex> lock(mutex);
    ++topics[info.info.topicName().to_string() + " [" + info.info.typeName().to_string() + "]"].first;
  }
  void on_subscriber_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    std::lock_guard<std::mutex> lock(mutex);
    ++topics[info.info.topicName().to_string() + " [" + info.info.typeName().to_string() + "]"].second;
  }
};

int list(int domain, double duration) {
  Discovery discovery;
  std::mutex mutex;
  std::optional<msg::WorldState> latest;
  {
    // The listener is there from the participant's first moment: set afterwards, it missed the
    // participants discovered in between (a CI run listed none).
    dds::Participant participant(domain, "herd_logger", loggerSecurity(), &discovery);
    Taps taps(participant, {*logger::findTopic("world_state")}, [&](std::vector<logger::RawSample>& samples) {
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
  for (const auto& [guid, name] : discovery.participants) std::cout << "  " << name << "  " << guid << "\n";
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
              << (file.schemas.count(c.schema_id) ? file.schemas[c.schema_id].name : "?") << "): " << counts[id] << " messages\n";
  }
  if (!file.messages.empty()) {
    std::cout << "  duration " << static_cast<double>(file.messages.back().log_time - file.messages.front().log_time) * 1e-9 << " s\n";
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
  dds::Participant participant(domain, "herd_logger_play", loggerSecurity());
  std::map<std::pair<dds::TopicKind, std::string>, fdds::DataWriter*> writers;
  const auto writerFor = [&](dds::TopicKind kind, const std::string& partition) {
    auto& w = writers[{kind, partition}];
    if (!w) w = participant.createWriter(kind, partition, 1000);
    return w;
  };
  // Every writer first (one per topic and agent partition), then a moment for readers to match,
  // as a live world's join phase gives them: samples written before a match are lost.
  for (const mcap::Message& m : file.messages) {
    const auto kind = channelKind(file.channels[m.channel_id]);
    if (!kind || !wanted.count(*kind)) continue;
    const bool keyed = *kind == dds::TopicKind::kCommand || *kind == dds::TopicKind::kDiagnostics;
    writerFor(*kind, keyed ? logger::agentOf(*kind, m.data) : "");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto start = Clock::now();
  const std::uint64_t first = file.messages.empty() ? 0 : file.messages.front().log_time;
  long written = 0, skipped = 0;
  for (const mcap::Message& m : file.messages) {
    if (agents::stopFlag()) break;
    const auto kind = channelKind(file.channels[m.channel_id]);
    if (!kind || !wanted.count(*kind)) continue;
    if (rate > 0) {
      std::this_thread::sleep_until(start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                                static_cast<double>(m.log_time - first) / rate)));
    }
    const bool keyed = *kind == dds::TopicKind::kCommand || *kind == dds::TopicKind::kDiagnostics;
    if (logger::writeRaw(writerFor(*kind, keyed ? logger::agentOf(*kind, m.data) : ""), *kind, m.data)) ++written;
    else ++skipped;
  }
  for (auto& [key, w] : writers) w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  std::cout << "herd_logger: played " << written << " messages from " << path
            << (skipped ? ", " + std::to_string(skipped) + " undecodable skipped" : "") << std::endl;
  return kOk;
}

// The same run folder as herd_sim, rebuilt from the recorded scenario, states and commands.
int exportRun(const std::string& path, const std::string& out_dir) {
  mcap::FileContents file;
  if (!readMcap(path, file)) return kBadInput;
  std::optional<core::Scenario> scenario;
  std::uint64_t run_id = 0;
  std::map<std::int64_t, core::WorldState> states;
  std::map<std::int64_t, std::map<std::string, core::Vec2>> commands;
  for (const mcap::Message& m : file.messages) {
    const auto kind = channelKind(file.channels[m.channel_id]);
    if (!kind) continue;
    if (*kind == dds::TopicKind::kScenario && !scenario) {
      msg::ScenarioDescription d;
      if (!logger::decode(m.data, d)) continue;
      try {
        scenario = dds::scenarioFromMessage(d);
        run_id = d.run_id();
      } catch (const core::ScenarioError& e) {
        std::cerr << "herd_logger: " << path << ": the recorded scenario is invalid: " << e.what() << "\n";
        return kBadInput;
      }
    }
  }
  if (!scenario) {
    std::cerr << "herd_logger: " << path << ": no scenario recorded (record the scenario topic too)\n";
    return kBadInput;
  }
  for (const mcap::Message& m : file.messages) {
    const auto kind = channelKind(file.channels[m.channel_id]);
    if (kind == dds::TopicKind::kWorldState) {
      msg::WorldState s;
      core::WorldState state;
      std::string why;
      if (logger::decode(m.data, s) && s.run_id() == run_id && s.phase() != msg::PHASE_JOINING &&
          dds::stateFromMessage(s, scenario->defenderCount(), state, why)) {
        states.emplace(state.step, state);  // resent states are the same: keep the first
      }
    } else if (kind == dds::TopicKind::kCommand) {
      msg::Command c;
      if (logger::decode(m.data, c) && c.run_id() == run_id && c.step() >= 0) {
        commands[c.step()][c.agent_id()] = {c.velocity().x(), c.velocity().y()};
      }
    }
  }
  if (states.empty() || states.begin()->first != 0) {
    std::cerr << "herd_logger: " << path << ": the recording has no world state from step 0\n";
    return kBadInput;
  }
  const core::HerdingModel model = core::buildHerdingModel(*scenario);
  core::RunMonitor monitor(*scenario, model);
  try {
    core::makeDirectories(out_dir);
    core::TrajectoryWriter trajectory(out_dir + "/trajectory.csv");
    std::int64_t expected = 0;
    for (const auto& [step, state] : states) {
      if (step != expected) {
        std::cerr << "herd_logger: " << path << ": world state " << expected << " is missing from the recording\n";
        return kBadInput;
      }
      ++expected;
      if (step > 0) {
        // The commands that produced this state: those answering the previous step.
        const auto& previous = commands[step - 1];
        const core::WorldState& before = states.at(step - 1);
        for (std::size_t j = 0; j < before.defenders.size(); ++j) {
          const auto it = previous.find(core::defenderId(static_cast<int>(j)));
          if (!before.defenders[j].alive || it == previous.end()) continue;
          if (core::isFinite(it->second)) monitor.observeDefenderCommand(it->second);
        }
        int rejected = 0;
        for (const auto& [id, v] : previous) rejected += core::isFinite(v) ? 0 : 1;
        monitor.countRejected(rejected);
      }
      monitor.observeState(state);
      trajectory.write(state);
    }
    trajectory.close();
    core::writeSummaryFile(out_dir + "/summary.json", monitor.summary());
  } catch (const std::exception& e) {
    std::cerr << "herd_logger: " << e.what() << "\n";
    return kBadInput;
  }
  std::cout << core::summaryLine(monitor.summary()) << std::endl;
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"herd_logger: watch, record, replay and export herding runs from the DDS wire.\n"
               "Topics: scenario, world_state, command, diagnostics (or their full names herding/...)."};
  app.require_subcommand(1);
  int domain = 0;
  double duration = 0;
  const auto domainOption = [&](CLI::App* sub) {
    sub->add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
    sub->add_option("--security", security_dir,
                    "DDS Security keystore (tools/security/make-keys.sh); uses the identity DIR/logger/")
        ->check(CLI::ExistingDirectory);
  };
  CLI::App* list_cmd = app.add_subcommand("list", "the participants, topics and agents (id, role, alive) on the domain");
  domainOption(list_cmd);
  double list_duration = 2.0;
  list_cmd->add_option("--duration", list_duration, "s of discovery before printing")->check(CLI::PositiveNumber);

  CLI::App* echo_cmd = app.add_subcommand("echo", "one line per sample of a topic");
  domainOption(echo_cmd);
  std::string topic, id;
  int every = 1;
  bool json = false;
  long count = 0;
  echo_cmd->add_option("TOPIC", topic, "topic to print")->required();
  echo_cmd->add_option("--id", id, "only this agent (attacker, d1..)");
  echo_cmd->add_option("--every", every, "print every K-th sample")->check(CLI::Range(1, 1000000000));
  echo_cmd->add_flag("--json", json, "JSON lines");
  echo_cmd->add_option("--count", count, "stop after this many lines")->check(CLI::NonNegativeNumber);
  echo_cmd->add_option("--duration", duration, "stop after this many seconds")->check(CLI::NonNegativeNumber);

  CLI::App* hz_cmd = app.add_subcommand("hz", "the rate of every topic, refreshed each second");
  domainOption(hz_cmd);
  hz_cmd->add_option("--duration", duration, "stop after this many seconds")->check(CLI::NonNegativeNumber);

  CLI::App* record_cmd = app.add_subcommand("record", "record topics to an MCAP file until the end of the run or SIGINT");
  domainOption(record_cmd);
  std::string output;
  std::vector<std::string> names;
  record_cmd->add_option("-o,--output", output, "the MCAP file")->required();
  record_cmd->add_option("--topics", names, "topics to record (default: all)");
  record_cmd->add_option("--duration", duration, "stop after this many seconds")->check(CLI::NonNegativeNumber);

  CLI::App* play_cmd = app.add_subcommand("play", "republish a recording with its original timing");
  domainOption(play_cmd);
  std::string input;
  double rate = 1.0;
  play_cmd->add_option("FILE", input, "the MCAP file")->required();
  play_cmd->add_option("--rate", rate, "speed factor (2 = twice as fast; 0 = as fast as possible)")->check(CLI::NonNegativeNumber);
  play_cmd->add_option("--topics", names, "topics to play (default: all)");

  CLI::App* export_cmd = app.add_subcommand("export", "write trajectory.csv and summary.json of a recorded run (as herd_sim does)");
  std::string out_dir;
  export_cmd->add_option("FILE", input, "the MCAP file")->required();
  export_cmd->add_option("--out", out_dir, "the run folder")->required();

  CLI::App* info_cmd = app.add_subcommand("info", "the channels and message counts of an MCAP file");
  info_cmd->add_option("FILE", input, "the MCAP file")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kBadInput;
  }
  agents::installStopHandlers();
  try {
    if (*list_cmd) return list(domain, list_duration);
    if (*echo_cmd) return echo(domain, topic, id, every, json, duration, count);
    if (*hz_cmd) return hz(domain, duration);
    if (*record_cmd) return record(domain, output, names, duration);
    if (*play_cmd) return play(domain, input, rate, names);
    if (*export_cmd) return exportRun(input, out_dir);
    if (*info_cmd) return info(input);
  } catch (const std::exception& e) {
    std::cerr << "herd_logger: " << e.what() << "\n";
    return kBadInput;
  }
  return kBadInput;
}
