#include "agents/nodes/world_node.h"

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "agents/dds/dds_entities.h"
#include "agents/dds/handshake_watch.h"
#include "agents/dds/outbox_writer.h"
#include "agents/dds/roster.h"
#include "agents/dds/translators.h"
#include "agents/dds/writer_partitions.h"
#include "agents/nodes/event_log.h"
#include "agents/nodes/node_clock.h"
#include "common/io/run_output.h"
#include "common/io/scenario_loader.h"
#include "common/protocol/state_read_gate.h"
#include "herding.h"

namespace herding::agents {

namespace {

namespace fdds = eprosima::fastdds::dds;

// A standby writes its copy of the trajectory beside the primary's; the world that ends the run
// makes its own the run's trajectory.csv.
constexpr const char* kTrajectoryFile = "trajectory.csv";
constexpr const char* kStandbyTrajectoryFile = "trajectory.standby.csv";

double now() { return monotonicNow(); }

core::CommandOrigin originOf(dds::WriterPartitions::Verdict verdict) {
  switch (verdict) {
    case dds::WriterPartitions::Verdict::kInside: return core::CommandOrigin::kOwnPartition;
    case dds::WriterPartitions::Verdict::kOutside: return core::CommandOrigin::kOtherPartition;
    case dds::WriterPartitions::Verdict::kUnknown: break;
  }
  return core::CommandOrigin::kUnknownWriter;
}

// Commands are taken on the middleware's receive thread (a listener) and go straight into the
// protocol, so a lockstep step is decided when its last answer arrives; the main loop only ticks the
// protocol's timers. Nothing here decides: every choice is core::WorldProtocol's.
class WorldNode : public fdds::DataReaderListener {
 public:
  WorldNode(const core::Scenario& scenario, const WorldOptions& options, const std::atomic<bool>& stop)
      : options_(options),
        stop_(stop),
        standby_(options.protocol.standby),
        roster_(options.security_dir),
        events_(options.log_json, standby_ ? "standby" : "world"),
        partition_of_(partitionsOf(roster_, scenario)),  // a roster that lacks an agent stops us before we join
        ids_(core::agentIds(scenario)),
        // A standby waits for every agent's command writer as long as the join timeout, and renews
        // its participant at most 3 times meanwhile: the primary waits for it as long.
        read_gate_(core::StateReadGate::Config{core::StateReadGate::Config{}.stuck_after,
                                               std::chrono::duration_cast<core::StateReadGate::Clock::duration>(
                                                   std::chrono::duration<double>(options.protocol.join_timeout)),
                                               3}) {
    if (!options_.out_dir.empty()) {
      core::makeDirectories(options_.out_dir);
      trajectory_path_ = options_.out_dir + "/" + (standby_ ? kStandbyTrajectoryFile : kTrajectoryFile);
      trajectory_ = std::make_unique<core::TrajectoryWriter>(trajectory_path_, ids_, scenario.hasUnicycles());
    }
    core::WorldProtocolConfig config = options_.protocol;
    config.where = "on domain " + std::to_string(options_.domain);
    protocol_ =
        std::make_unique<core::WorldProtocol>(scenario, config, randomNonce(), [this](const core::WorldState& s) {
          if (trajectory_) trajectory_->write(s);
        });
    agent_count_ = static_cast<int>(ids_.size());
    join();
  }

  ~WorldNode() override {
    stopListening();
    if (participant_) participant_->get()->set_listener(nullptr);  // none if a renewal's join threw
  }

  void on_data_available(fdds::DataReader* reader) override {
    ++listener_calls_;  // before renewing_ is read: renew() either sees this call or this call sees it
    if (!renewing_) {
      if (reader == command_reader_)
        takeCommands();
      else if (reader == state_reader_.load())
        takeStates();
      else if (reader == scenario_reader_)
        takeScenarios();
    }
    --listener_calls_;
  }

  int run() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      protocol_->start(now());
    }
    dispatch();
    listening_ = true;
    for (fdds::DataReader* r : {command_reader_, state_reader_.load(), scenario_reader_}) {
      if (r) r->set_listener(this);
    }
    while (true) {
      watchOtherWorlds();
      takeCommands();  // a fallback, should a listener notification ever be missed
      takeStates();
      takeScenarios();
      const core::WorldLinkStatus link = linkStatus();
      {
        std::unique_lock<std::mutex> lock(mutex_);
        if (exit_code_) break;
        if (stop_) protocol_->onStop(now());
        protocol_->onTick(now(), link);
      }
      dispatch();
      std::unique_lock<std::mutex> lock(mutex_);
      if (exit_code_) break;
      const double wait = std::min(protocol_->nextTick(), now() + core::kPollPeriod) - now();
      if (wait > 0)
        wake_.wait_for(lock, std::chrono::duration<double>(wait), [this] { return exit_code_.has_value(); });
    }
    stopListening();
    state_out_.reset();  // the last states (FINISHED) are written before we go
    scenario_out_.reset();
    return *exit_code_;
  }

 private:
  // Each agent's command partition (agents/dds/roster.h); throws SecurityError for an agent the
  // keystore's roster lacks.
  static std::map<std::string, std::string> partitionsOf(const dds::Roster& roster, const core::Scenario& scenario) {
    std::map<std::string, std::string> partitions;
    for (const std::string& id : core::agentIds(scenario)) partitions[id] = roster.partitionOf(id);
    return partitions;
  }

  // The participant and its entities. A secured standby watches its handshakes (renew()).
  void join() {
    if (standby_ && roster_.secured()) {
      watch_ = std::make_unique<dds::HandshakeWatch>(
          [this](const std::string& name) { return roster_.idOfParticipant(name); }, &writer_partitions_);
    }
    participant_ = std::make_unique<dds::Participant>(
        options_.domain, roster_.participantNameOf(standby_ ? "standby" : "world"),
        roster_.securityFilesOf(standby_ ? "standby" : "world"),
        watch_ ? static_cast<fdds::DomainParticipantListener*>(watch_.get()) : &writer_partitions_,
        dds::Announce::kToEveryone,
        // Every world talks UDP only: a peer killed inside a write into a shared-memory port holds
        // its lock, and every writer into it then waits, again and again (docs/reliability.md);
        // over UDP a dead agent blocks no one. It costs about 10% of lockstep steps/s with 3
        // defenders, nothing measurable at 100.
        dds::Participant::Transport::kUdpOnly);
    const int wait_readers = options_.protocol.wait_readers;
    const int readers = std::max(agent_count_, wait_readers);  // agents and recorders
    scenario_writer_ = participant_->createWriter(dds::TopicKind::kScenario, "", 1, readers);
    // A deeper history than the agents need: a recorder that falls behind under load can still
    // have a dropped state repaired (agents only ever answer the newest), deeper still when a
    // recorder must see the whole run (--wait-readers; docs/reliability.md).
    state_writer_ = participant_->createWriter(dds::TopicKind::kWorldState, "", wait_readers > 0 ? 1024 : 64, readers);
    // Each agent writes in its own partition (its id, or in a secured run its roster token); the
    // world listens to all of them. A standby reads reliably whatever the choice: its copy of the
    // run must miss nothing.
    std::vector<std::string> partitions;
    for (const std::string& id : ids_) partitions.push_back(partition_of_.at(id));
    command_reader_ = participant_->createReader(dds::TopicKind::kCommand, partitions, agent_count_, false,
                                                 standby_ ? dds::Reliability::kReliable : options_.reliability);
    // A standby reads the scenario from the start and the primary's states once it hears every
    // agent; a primary reads states only once another writer of them exists (watchOtherWorlds).
    if (standby_) scenario_reader_ = participant_->createReader(dds::TopicKind::kScenario);
    scenario_out_ = std::make_unique<ScenarioOut>(scenario_writer_);
    state_out_ = std::make_unique<StateOut>(state_writer_);
    if (listening_) {
      for (fdds::DataReader* r : {command_reader_, scenario_reader_}) {
        if (r) r->set_listener(this);
      }
    }
  }

  // A fresh participant, so fresh handshakes: only a following standby before it reads the
  // primary's states does this (core::StateReadGate), when it has written nothing and the agents'
  // answers do not reach it yet. Listener calls under way on the old readers finish first.
  void renew() {
    renewing_ = true;
    stopListening();
    while (listener_calls_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    state_out_.reset();
    scenario_out_.reset();
    participant_->get()->set_listener(nullptr);
    participant_.reset();
    scenario_writer_ = state_writer_ = nullptr;
    command_reader_ = scenario_reader_ = nullptr;
    join();
    renewing_ = false;
  }

  // Other worlds' states: a standby follows them; a primary steps down for a world ahead of it.
  // Keep-all: a standby gets the primary's history (its last states) when it joins, and every state
  // after, even while it falls behind for a moment. A participant's reader gets its own writers'
  // samples too (Fast DDS 2.9 cannot ignore local endpoints): a state reader costs the primary a
  // take of each of its own states (a quarter of its step rate, docs/performance.md), so it has
  // none alone.
  void createStateReader() {
    try {
      state_reader_ =
          participant_->createReader(dds::TopicKind::kWorldState, {}, 1, standby_, dds::Reliability::kReliable);
    } catch (const dds::DdsError& e) {
      if (standby_) throw;
      // A keystore made before standbys existed: its world may not read states. It runs, blind to
      // a second world of its run.
      std::cerr << "herd_world: " << e.what() << "; this world will not notice a second world of its run "
                << "(make the keystore again for a standby)" << std::endl;
      state_reader_failed_ = true;
    }
    if (state_reader_ && listening_) state_reader_.load()->set_listener(this);
  }

  void watchOtherWorlds() {
    if (state_reader_ || state_reader_failed_) return;
    if (standby_) {
      // Once every agent's command writer matched (or after the join timeout): the primary, which
      // waits for its state readers (herd_launch --standby gives it --wait-readers), starts the run
      // only then, so the standby hears every answer from the first step on; a standby that
      // matches the agents late would otherwise have no run to take over (docs/reliability.md).
      // A secured standby whose handshake with an agent is stuck renews its participant first.
      fdds::SubscriptionMatchedStatus writers;
      command_reader_->get_subscription_matched_status(writers);
      core::StateReadGate::Seen seen;
      seen.agents = agent_count_;
      seen.command_writers = writers.current_count;
      if (watch_) seen.stuck_peers = watch_->unauthenticatedFor(read_gate_.config().stuck_after);
      switch (read_gate_.next(seen, core::StateReadGate::Clock::now())) {
        case core::StateReadGate::Action::kWait: return;
        case core::StateReadGate::Action::kRenew: {
          log(read_gate_.renewalReason());
          events_.write({core::event::kParticipantRenewed, "", -1}, read_gate_.renewalReason());
          renew();
          return;
        }
        case core::StateReadGate::Action::kReadStates: break;
      }
      log("hears " + std::to_string(writers.current_count) + " of " + std::to_string(agent_count_) +
          " agents: reading the primary's states" +
          (read_gate_.shortfall().empty() ? "" : " (" + read_gate_.shortfall() + ")"));
      createStateReader();
      return;
    }
    if (writer_partitions_.watchedWriters() == 0) return;
    log("another writer of world states is on the domain (a standby, a player): reading them");
    createStateReader();
  }

  void stopListening() {
    for (fdds::DataReader* r : {command_reader_, state_reader_.load(), scenario_reader_}) {
      if (r) r->set_listener(nullptr);
    }
  }

  // Other worlds' states: ours come back too (a local reader gets its participant's samples).
  void takeStates() {
    thread_local msg::WorldState message;
    thread_local core::WorldStateMessage plain;
    fdds::SampleInfo info;
    const eprosima::fastrtps::rtps::GUID_t own = state_writer_->guid();
    fdds::DataReader* reader = state_reader_.load();
    while (reader && reader->take_next_sample(&message, &info) == ReturnCode_t::RETCODE_OK) {
      const eprosima::fastrtps::rtps::GUID_t writer = info.sample_identity.writer_guid();
      if (!info.valid_data || writer == own) continue;
      dds::fromWire(message, plain);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        protocol_->onWorldState(plain, own < writer, now());
      }
      dispatch();
    }
  }

  void takeScenarios() {
    if (!scenario_reader_) return;
    msg::ScenarioDescription description;
    core::ScenarioAnnouncement announcement;
    fdds::SampleInfo info;
    while (scenario_reader_->take_next_sample(&description, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || info.sample_identity.writer_guid() == scenario_writer_->guid()) continue;
      dds::fromWire(description, announcement);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        protocol_->onScenario(announcement, now());
      }
      dispatch();
    }
  }

  // Takes what has arrived (without our lock: the middleware locks the reader itself), then hands
  // it to the protocol under mutex_.
  void takeCommands() {
    thread_local std::vector<std::pair<core::CommandMessage, core::CommandOrigin>> taken;
    taken.clear();
    msg::Command command;
    fdds::SampleInfo info;
    while (command_reader_->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      taken.emplace_back();
      dds::fromWire(command, taken.back().first);
      taken.back().second =
          originOf(writer_partitions_.check(info.sample_identity.writer_guid(), partitionFor(command.agent_id())));
    }
    if (taken.empty()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const double t = now();
      for (const auto& [c, origin] : taken) protocol_->onCommand(c, origin, t);
    }
    dispatch();
  }

  // What the middleware says, asked without mutex_ (its calls take the middleware's own locks,
  // which the listener holds while it waits for mutex_).
  core::WorldLinkStatus linkStatus() {
    core::WorldLinkStatus link;
    fdds::PublicationMatchedStatus readers;
    state_writer_->get_publication_matched_status(readers);
    // Less our own state reader (a participant's reader matches its own writers): --wait-readers
    // counts agents, recorders and a standby.
    link.state_readers = std::max(0, readers.current_count - (state_reader_ ? 1 : 0));
    fdds::SubscriptionMatchedStatus writers;
    command_reader_->get_subscription_matched_status(writers);
    link.command_writers = writers.current_count;
    link.reading_states = state_reader_.load() != nullptr || state_reader_failed_;
    link.end_acknowledged = state_out_->idle() && state_writer_->wait_for_acknowledgments(
                                                      eprosima::fastrtps::Duration_t(0, 0)) == ReturnCode_t::RETCODE_OK;
    return link;
  }

  // Carries out the protocol's actions. States go to the writer thread's outbox in the order
  // they were decided, with the delivery the protocol gave them (under mutex_, so two threads never
  // swap them); the rest after.
  void dispatch() {
    std::vector<core::WorldAction> actions;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      actions = protocol_->takeActions();
      for (core::WorldAction& action : actions) {
        if (auto* s = std::get_if<core::world_action::PublishState>(&action)) {
          state_out_->post(std::move(s->message), s->delivery);
        } else if (auto* a = std::get_if<core::world_action::PublishScenario>(&action)) {
          scenario_out_->post(std::move(a->message), core::Delivery::kNewestOnly);
        }
      }
    }
    for (core::WorldAction& action : actions) {
      if (const auto* l = std::get_if<core::world_action::Log>(&action)) {
        log(l->text);
        if (l->event) events_.write(*l->event, l->text);
      } else if (const auto* j = std::get_if<core::world_action::JoinTimedOut>(&action)) {
        log(commandReaderStatus());
        log(j->text);
        for (const std::string& id : j->missing) {
          log("  " + writer_partitions_.describe(id, roster_.participantNameOf(id), partitionFor(id)));
        }
      } else if (const auto* c = std::get_if<core::world_action::CommandsTimedOut>(&action)) {
        log(c->text + " (" + commandReaderStatus() + ")");
      } else if (const auto* r = std::get_if<core::world_action::RunEnded>(&action)) {
        // No state comes after the end: the trajectory is complete, and this world's is the run's.
        if (trajectory_) {
          trajectory_->close();
          const std::string run_file = options_.out_dir + "/" + kTrajectoryFile;
          if (trajectory_path_ != run_file) std::filesystem::rename(trajectory_path_, run_file);
        }
        if (!options_.out_dir.empty()) core::writeSummaryFile(options_.out_dir + "/summary.json", r->summary);
        std::cout << r->line << std::endl;
      } else if (std::get_if<core::world_action::FollowedToTheEnd>(&action)) {
        // The other world ended the run and wrote its files; a standby's own copy goes.
        if (trajectory_) {
          trajectory_->close();
          std::error_code ec;
          if (trajectory_path_ != options_.out_dir + "/" + kTrajectoryFile)
            std::filesystem::remove(trajectory_path_, ec);
        }
      } else if (const auto* x = std::get_if<core::world_action::Exit>(&action)) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          exit_code_ = x->code;
        }
        wake_.notify_all();
      }
    }
  }

  void log(const std::string& text) { std::cerr << "herd_world: " << text << std::endl; }

  // Where agent `id`'s commands must come from; an id not in the scenario keeps its own name (the
  // protocol refuses it as unknown).
  const std::string& partitionFor(const std::string& id) const {
    const auto it = partition_of_.find(id);
    return it == partition_of_.end() ? id : it->second;
  }

  // What the middleware says of the command reader, for the messages that say agents went silent.
  std::string commandReaderStatus() const {
    fdds::SubscriptionMatchedStatus matched;
    fdds::SampleLostStatus lost;
    fdds::SampleRejectedStatus rejected;
    command_reader_->get_subscription_matched_status(matched);
    command_reader_->get_sample_lost_status(lost);
    command_reader_->get_sample_rejected_status(rejected);
    return "the command reader has " + std::to_string(matched.current_count) + " writers matched, " +
           std::to_string(lost.total_count) + " samples lost, " + std::to_string(rejected.total_count) +
           " rejected for its resource limits";
  }

  WorldOptions options_;
  const std::atomic<bool>& stop_;
  bool standby_;
  std::string trajectory_path_;
  // Before the participant, so they outlive its threads: a callback may still be under way.
  std::mutex mutex_;  // guards protocol_ (and trajectory_, written from its events) and exit_code_
  std::condition_variable wake_;
  std::unique_ptr<core::TrajectoryWriter> trajectory_;
  std::unique_ptr<core::WorldProtocol> protocol_;
  std::optional<int> exit_code_;
  dds::Roster roster_;                               // who is who: the names this world and its agents have on the wire
  EventLog events_;                                  // --log-json
  std::map<std::string, std::string> partition_of_;  // agent id -> its command partition
  std::vector<std::string> ids_;
  core::StateReadGate read_gate_;  // a standby's: when to read the primary's states, when to renew
  std::atomic<bool> renewing_{false};
  std::atomic<int> listener_calls_{0};
  // Before participant_: its listeners.
  dds::WriterPartitions writer_partitions_{dds::kCommandTopic, dds::kWorldStateTopic};
  std::unique_ptr<dds::HandshakeWatch> watch_;  // a secured standby's, forwarding to writer_partitions_
  std::unique_ptr<dds::Participant> participant_;
  fdds::DataWriter* scenario_writer_ = nullptr;
  fdds::DataWriter* state_writer_ = nullptr;
  fdds::DataReader* command_reader_ = nullptr;
  std::atomic<fdds::DataReader*> state_reader_{nullptr};  // made on the main loop, read by listeners
  bool state_reader_failed_ = false;
  int agent_count_ = 0;
  bool listening_ = false;
  fdds::DataReader* scenario_reader_ = nullptr;
  using ScenarioOut = dds::OutboxWriter<core::ScenarioAnnouncement, msg::ScenarioDescription>;
  using StateOut = dds::OutboxWriter<core::WorldStateMessage, msg::WorldState>;
  std::unique_ptr<ScenarioOut> scenario_out_;
  std::unique_ptr<StateOut> state_out_;
};

}  // namespace

int runWorld(const core::Scenario& scenario, const WorldOptions& options, const std::atomic<bool>& stop) {
  WorldNode world(scenario, options, stop);
  return world.run();
}

}  // namespace herding::agents
