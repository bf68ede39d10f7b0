#include "agents/nodes/agent_node.h"

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <chrono>
#include <iostream>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "agents/dds/dds_entities.h"
#include "agents/dds/handshake_watch.h"
#include "agents/dds/outbox_writer.h"
#include "agents/dds/roster.h"
#include "agents/dds/translators.h"
#include "agents/nodes/event_log.h"
#include "agents/nodes/node_clock.h"
#include "common/protocol/agent_protocol.h"
#include "herding.h"

namespace herding::agents {

namespace {

namespace fdds = eprosima::fastdds::dds;

double now() { return monotonicNow(); }

core::AgentProtocolConfig protocolConfig(const AgentOptions& options) {
  core::AgentProtocolConfig config;
  config.id = options.id;
  config.owner = randomNonce();
  config.join_timeout = options.join_timeout;
  config.world_timeout = options.world_timeout;
  config.wait_for_world = options.wait_for_world;
  // A stuck secured handshake is renewed (core::MiddlewareAllowances::join_renewal_after).
  if (!options.security_dir.empty()) config.renew_after = config.allowances.join_renewal_after;
  config.where = "on domain " + std::to_string(options.domain);
  return config;
}

// States are answered on the middleware's receive thread (a listener): one wake-up per step, and
// the answer is written at once from that thread. The main loop ticks the protocol's timers; what
// it sends (join requests, heartbeats) goes through a writer thread, so a write that blocks in the
// middleware never holds the loop that notices a vanished world.
class AgentNode : public fdds::DataReaderListener {
 public:
  AgentNode(const AgentOptions& options, const std::atomic<bool>& stop)
      : options_(options),
        stop_(stop),
        roster_(options.security_dir),
        events_(options.log_json, options.id),
        protocol_(protocolConfig(options)) {
    connect();
  }

  ~AgentNode() override { disconnect(); }

  void on_data_available(fdds::DataReader*) override {
    listening_ = true;
    takeStates();
    listening_ = false;
  }

  int run() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      protocol_.start(now());
    }
    while (true) {
      takeScenarios();
      // A fallback, should a listener notification ever be missed; not while the listener is at
      // work: it may be stuck in a write (a dead world's port), and Fast DDS holds the reader for it.
      if (!listening_) takeStates();
      const core::AgentLinkStatus link = linkStatus();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stop_) protocol_.onStop(now());
        protocol_.onTick(now(), link);
      }
      dispatch(Sender::kMainLoop);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (exit_code_) return *exit_code_;
      }
      double next;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        next = protocol_.nextTick();
      }
      const double wait = std::min(next - now(), core::kPollPeriod);
      if (wait > 0) scenario_waiter_->wait(std::chrono::nanoseconds(static_cast<std::int64_t>(wait * 1e9)));
    }
  }

 private:
  enum class Sender { kListener, kMainLoop };

  void connect() {
    // Secured, the name and the partition are this identity's roster token: nothing in clear says
    // which agent this is (agents/dds/roster.h). A fresh participant, a fresh watch of its handshakes.
    if (roster_.secured()) {
      watch_ = std::make_unique<dds::HandshakeWatch>(
          [this](const std::string& name) { return roster_.idOfParticipant(name); });
    }
    participant_ = std::make_unique<dds::Participant>(options_.domain, roster_.participantNameOf(options_.id),
                                                      roster_.securityFilesOf(options_.id), watch_.get(),
                                                      dds::Announce::kToThoseHeard);
    scenario_reader_ = participant_->createReader(dds::TopicKind::kScenario);
    state_reader_ = participant_->createReader(dds::TopicKind::kWorldState, {}, 1, false, options_.reliability);
    const std::string partition = roster_.partitionOf(options_.id);
    command_writer_ = participant_->createWriter(dds::TopicKind::kCommand, partition, 16);
    diagnostics_writer_ = participant_->createWriter(dds::TopicKind::kDiagnostics, partition);
    heartbeats_ = std::make_unique<dds::OutboxWriter<core::CommandMessage, msg::Command>>(command_writer_);
    scenario_waiter_ = std::make_unique<dds::DataWaiter>(scenario_reader_);
    {
      std::lock_guard<std::mutex> lock(write_mutex_);
      connected_ = true;
    }
    state_reader_->set_listener(this);
  }

  // A fresh participant (core::agent_action::Reconnect), or the end.
  void disconnect() {
    if (!participant_) return;
    state_reader_->set_listener(nullptr);
    {
      // Waits for a write the listener may be in; later callbacks write nothing.
      std::lock_guard<std::mutex> lock(write_mutex_);
      connected_ = false;
    }
    heartbeats_.reset();
    scenario_waiter_.reset();
    participant_.reset();
    watch_.reset();
  }

  // What the middleware says: secured, how long the world's handshake has been pending.
  core::AgentLinkStatus linkStatus() const {
    core::AgentLinkStatus link;
    if (watch_) link.world_unauthenticated_for = std::chrono::duration<double>(watch_->pendingFor("world")).count();
    return link;
  }

  void takeScenarios() {
    msg::ScenarioDescription description;
    fdds::SampleInfo info;
    core::ScenarioAnnouncement announcement;
    while (scenario_reader_->take_next_sample(&description, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      dds::fromWire(description, announcement);
      std::lock_guard<std::mutex> lock(mutex_);
      protocol_.onScenario(announcement, now());
    }
  }

  // Takes what has arrived (without our lock: the middleware locks the reader itself) and gives
  // the protocol the newest state of each batch (older ones are overtaken).
  void takeStates() {
    thread_local msg::WorldState message, newest_message;
    thread_local core::WorldStateMessage newest;
    fdds::SampleInfo info;
    bool have = false;
    while (state_reader_ && state_reader_->take_next_sample(&message, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::swap(newest_message, message);
      have = true;
    }
    if (!have) return;
    dds::fromWire(newest_message, newest);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      protocol_.onWorldState(newest, now());
    }
    dispatch(Sender::kListener);
  }

  // Carries out the protocol's actions.
  void dispatch(Sender sender) {
    std::vector<core::AgentAction> actions;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      actions = protocol_.takeActions();
    }
    for (core::AgentAction& action : actions) {
      if (const auto* c = std::get_if<core::agent_action::SendCommand>(&action)) {
        sendCommand(c->message, sender);
      } else if (const auto* d = std::get_if<core::agent_action::SendDiagnostics>(&action)) {
        std::lock_guard<std::mutex> lock(write_mutex_);
        if (!connected_) continue;
        dds::toWire(d->message, diagnostics_);
        diagnostics_writer_->write(&diagnostics_);
      } else if (const auto* l = std::get_if<core::agent_action::Log>(&action)) {
        std::cerr << "herd_" << options_.id << ": " << l->text << std::endl;
        if (l->event) events_.write(*l->event, l->text);
      } else if (std::get_if<core::agent_action::Reconnect>(&action)) {
        // Only the main loop makes participants; the listener leaves it the request. In order,
        // so what is said after ("waiting for a new world") is true when it is said.
        if (sender == Sender::kMainLoop) {
          disconnect();
          connect();
        } else {
          reconnect_ = true;
        }
      } else if (const auto* x = std::get_if<core::agent_action::Exit>(&action)) {
        std::lock_guard<std::mutex> lock(mutex_);
        exit_code_ = x->code;
      }
    }
    if (sender == Sender::kMainLoop && reconnect_) {
      reconnect_ = false;
      disconnect();
      connect();
    }
  }

  void sendCommand(const core::CommandMessage& c, Sender sender) {
    if (sender == Sender::kMainLoop) {
      heartbeats_->post(c, core::Delivery::kNewestOnly);
      return;
    }
    // A write into a port whose lock a killed process holds waits about a second (Fast DDS 2.9),
    // and this thread takes no state meanwhile: within the 1.25 s the world's silence may last.
    std::lock_guard<std::mutex> lock(write_mutex_);
    if (!connected_) return;
    dds::toWire(c, command_);
    command_writer_->write(&command_);
  }

  AgentOptions options_;
  const std::atomic<bool>& stop_;
  dds::Roster roster_;  // this agent's names on the wire
  EventLog events_;     // --log-json
  std::mutex mutex_;    // guards protocol_: the listener and the main loop both feed it
  core::AgentProtocol protocol_;
  std::unique_ptr<dds::HandshakeWatch> watch_;  // secured: the participant's listener
  std::unique_ptr<dds::Participant> participant_;
  fdds::DataReader* scenario_reader_ = nullptr;
  fdds::DataReader* state_reader_ = nullptr;
  fdds::DataWriter* command_writer_ = nullptr;
  fdds::DataWriter* diagnostics_writer_ = nullptr;
  std::unique_ptr<dds::OutboxWriter<core::CommandMessage, msg::Command>> heartbeats_;
  std::unique_ptr<dds::DataWaiter> scenario_waiter_;
  std::mutex write_mutex_;  // the listener's writes and connected_
  bool connected_ = false;
  msg::Command command_;
  msg::Diagnostics diagnostics_;
  std::atomic<bool> reconnect_{false};
  std::atomic<bool> listening_{false};  // the listener is in a callback
  std::optional<int> exit_code_;        // under mutex_
};

}  // namespace

int runAgent(const AgentOptions& options, const std::atomic<bool>& stop) {
  AgentNode agent(options, stop);
  return agent.run();
}

}  // namespace herding::agents
