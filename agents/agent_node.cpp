#include "agents/agent_node.h"

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <iostream>
#include <memory>
#include <optional>
#include <random>

#include "agents/dds_entities.h"
#include "agents/translators.h"
#include "common/agent_brains.h"
#include "common/herding_model.h"
#include "common/scenario_loader.h"
#include "herding.h"

namespace herding::agents {

namespace {

using Clock = std::chrono::steady_clock;
using Seconds = std::chrono::duration<double>;
namespace fdds = eprosima::fastdds::dds;

// States are answered on the middleware's receive thread (a listener): one wake-up per step.
class Agent : public fdds::DataReaderListener {
 public:
  Agent(const AgentOptions& options, const std::atomic<bool>& stop) : options_(options), stop_(stop) {
    std::random_device device;
    while (owner_ == 0) owner_ = (static_cast<std::uint64_t>(device()) << 32) ^ device();
    connect();
  }

  ~Agent() override { disconnect(); }

  void on_data_available(fdds::DataReader*) override { pollStates(); }

  int run() {
    while (true) {
      const int received = receiveScenario();
      if (received != kAgentExitDone) return received;
      const int code = session();
      if (code != kWorldLost) return code;
      if (!options_.wait_for_world) return kAgentExitNoWorld;
      // A fresh participant: the old one would keep sending to the dead world's locators (its
      // shared-memory port among them) and may not reach a new world that reuses them.
      disconnect();
      connect();
      log("waiting for a new world (--wait-for-world)");
    }
  }

 private:
  static constexpr int kWorldLost = -100;
  static constexpr std::chrono::seconds kRenewalSecured{10};

  void connect() {
    participant_ = std::make_unique<dds::Participant>(options_.domain, dds::agentParticipantName(options_.id),
                                                      dds::securityFilesIn(options_.security_dir, options_.id),
                                                      nullptr, dds::Announce::kToThoseHeard);
    scenario_reader_ = participant_->createReader(dds::TopicKind::kScenario);
    state_reader_ = participant_->createReader(dds::TopicKind::kWorldState, {}, 1, false, options_.reliability);
    command_writer_ = participant_->createWriter(dds::TopicKind::kCommand, options_.id, 16);
    diagnostics_writer_ = participant_->createWriter(dds::TopicKind::kDiagnostics, options_.id);
    scenario_waiter_ = std::make_unique<dds::DataWaiter>(scenario_reader_);
    state_reader_->set_listener(this);
    connected_at_ = Clock::now();
  }

  void disconnect() {
    if (!participant_) return;
    state_reader_->set_listener(nullptr);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ready_ = false;
    }
    scenario_waiter_.reset();
    participant_.reset();
  }

  // One run with one world: join, answer every state, until the end of the run or the world is lost.
  int session() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      sendCommand(-1, core::Vec2::Zero());  // join request
      last_world_heard_ = Clock::now();
      world_running_ = false;
      ready_ = true;
    }
    flush();
    bool world_gone = false;
    pollStates();  // whatever arrived before
    // The main loop never holds mutex_ while it calls into the middleware: the listener runs with
    // the reader's own lock held, and the two locks must not be taken in both orders.
    while (!stop_) {
      Clock::time_point heard;
      bool heard_any = false;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        if (exit_code_ < 0) wake_.wait_for(lock, std::chrono::milliseconds(50));
        if (exit_code_ >= 0) return exit_code_;
        heard = last_world_heard_;
        heard_any = world_running_;
      }
      pollStates();  // a fallback, should a listener notification ever be missed
      const auto now = Clock::now();
      // Until the run starts, the world is not silent but busy matching: each endpoint of a
      // secured participant needs its own key exchange (the first state came 1.5 s after the
      // scenario on 2 cores), and 100 agents joining kept it from publishing for over 1.5 s.
      // Give it the join timeout; once it runs, the 0.75 s silence rule holds.
      if (!heard_any) {
        if (Seconds(now - heard).count() > options_.join_timeout) {
          log("the world's scenario came, but it did not start the run within " +
              core::formatDouble(options_.join_timeout) + " s");
          std::lock_guard<std::mutex> lock(mutex_);
          ready_ = false;
          return kWorldLost;
        }
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (now - last_sent_ > dds::kHeartbeatPeriod) sendCommand(-1, last_command_);
        }
        flush();
        continue;
      }
      // The world publishes at least every 150 ms while it runs (its heartbeat).
      const auto silent = now - heard;
      if (silent > dds::kSilenceLimit) {
        if (!world_gone) {
          world_gone = true;
          log("the world is gone (silent for " + core::formatDouble(Seconds(silent).count()) + " s); waiting " +
              core::formatDouble(options_.world_timeout) + " s for it");
        }
        if (Seconds(silent).count() > Seconds(dds::kSilenceLimit).count() + options_.world_timeout) {
          log("the world vanished at step " + std::to_string(last_step_) + " and did not come back within " +
              core::formatDouble(options_.world_timeout) + " s");
          std::lock_guard<std::mutex> lock(mutex_);
          ready_ = false;
          return kWorldLost;
        }
      } else {
        world_gone = false;
      }
      // Our heartbeat: the join request until the world took it, then the last command again
      // (the world ignores answers to old steps, and knows we are alive). Not to a world silent
      // for two of its heartbeats: once a killed world's shared-memory port is full (our reliable
      // writer's 10 ms RTPS heartbeats fill it in about a second), each write blocks for Fast DDS's
      // 1 s port health check, and that held an agent's notice of a killed world to 3-4 s.
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (silent < 2 * dds::kHeartbeatPeriod && now - last_sent_ > dds::kHeartbeatPeriod) {
          sendCommand(joined_ ? last_step_ : -1, last_command_);
        }
      }
      flush();
    }
    return kAgentExitInterrupted;
  }

  void log(const std::string& text) { std::cerr << "herd_" << options_.id << ": " << text << std::endl; }

  int receiveScenario() {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(Seconds(options_.join_timeout));
    msg::ScenarioDescription description;
    fdds::SampleInfo info;
    while (!stop_) {
      if (scenario_reader_->take_next_sample(&description, &info) == ReturnCode_t::RETCODE_OK &&
          info.valid_data && description.run_id() != run_id_) {
        try {
          scenario_ = dds::scenarioFromMessage(description);
        } catch (const core::ScenarioError& e) {
          for (const std::string& m : e.messages()) log(m);
          return kAgentExitBadInput;
        }
        {
          std::lock_guard<std::mutex> lock(mutex_);
          run_id_ = description.run_id();
          exit_code_ = -1;
          joined_ = false;
          last_step_ = -1;
          last_command_ = core::Vec2::Zero();
        }
        return setUp();
      }
      if (Clock::now() > until) {
        log("no world appeared on domain " + std::to_string(options_.domain) + " within " +
            core::formatDouble(options_.join_timeout) + " s");
        return kAgentExitNoWorld;
      }
      // With DDS Security, Fast DDS 2.9 now and then never completes the handshake of one pair of
      // participants (3 times in about 40 secured runs: the world never hears of this agent). A
      // fresh participant means a fresh handshake; a secured join takes 0.4-1.3 s here, so after
      // 10 s without a world, renew. (Unsecured, renewing did not help the agents that never got
      // the scenario with 100 agents on 2 cores, and once hit an assertion in Fast DDS's PDP.)
      if (!options_.security_dir.empty() && Clock::now() - connected_at_ > kRenewalSecured) {
        log("no world after " + core::formatDouble(Seconds(kRenewalSecured).count()) +
            " s (secured); renewing our participant");
        disconnect();
        connect();
      }
      scenario_waiter_->wait(std::chrono::milliseconds(100));
    }
    return kAgentExitInterrupted;
  }

  int setUp() {
    const int index = dds::agentIndex(options_.id, scenario_.defenderCount());
    if (index == -2) {
      log("unknown agent id '" + options_.id + "': scenario '" + scenario_.name + "' has the attacker and d1..d" +
          std::to_string(scenario_.defenderCount()));
      return kAgentExitBadInput;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    slot_ = static_cast<std::size_t>(index + 1);
    attacker_.reset();
    defender_.reset();
    model_ = std::make_unique<core::HerdingModel>(core::buildHerdingModel(scenario_));
    if (index == -1) attacker_ = std::make_unique<core::AttackerBrain>(*model_);
    else defender_ = std::make_unique<core::DefenderBrain>(*model_, index);
    log("joining scenario '" + scenario_.name + "'");
    return kAgentExitDone;
  }

  // Takes what has arrived (without our lock: the middleware locks the reader itself) and answers
  // the newest state of this run under mutex_. Called by the listener and by the main loop.
  void pollStates() {
    thread_local msg::WorldState message, newest;
    fdds::SampleInfo info;
    bool have = false;
    const std::uint64_t run = run_id_.load();
    while (state_reader_->take_next_sample(&message, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && message.run_id() == run) {
        have = true;
        std::swap(newest, message);
      }
    }
    if (!have) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!ready_ || exit_code_ >= 0 || run != run_id_.load()) return;
      last_world_heard_ = Clock::now();
      if (newest.phase() != msg::PHASE_JOINING) world_running_ = true;
      const int code = handleState(newest);
      if (code >= 0) {
        exit_code_ = code;
        wake_.notify_one();
      }
    }
    flush();
  }

  // -1 to go on, or the exit code.
  int handleState(const msg::WorldState& message) {
    if (slot_ < message.agents().size()) {
      const msg::AgentStatus& me = message.agents()[slot_];
      joined_ = me.owner() == owner_;
      if (!joined_ && me.owner() != 0 && me.alive()) {
        log("agent id '" + options_.id + "' is already held by another process; refused");
        return kAgentExitBadInput;
      }
      // Not ours yet (the world has not taken our join, or a dead predecessor still holds the
      // slot): keep asking, answer nothing.
      if (!joined_ && message.phase() != msg::PHASE_FINISHED) return -1;
    }
    if (message.phase() == msg::PHASE_FINISHED) {
      log("the run ended (world exit code " + std::to_string(message.outcome()) + ")");
      return kAgentExitDone;
    }
    if (message.phase() != msg::PHASE_RUNNING) return -1;
    if (message.step() == last_step_) {
      sendCommand(last_step_, last_command_);  // a repeated state: the same answer
      return -1;
    }
    if (message.step() < last_step_) return -1;
    std::string why;
    if (!dds::stateFromMessage(message, scenario_.defenderCount(), state_, why)) {
      if (rejected_states_++ < 5) log("rejected a malformed world state: " + why);
      return -1;
    }
    if (attacker_) {
      last_command_ = attacker_->command(state_);
    } else {
      const core::DefenderCommand c = defender_->command(state_);
      last_command_ = c.velocity;
      publishDiagnostics(c);
    }
    last_step_ = state_.step;
    sendCommand(last_step_, last_command_);
    return -1;
  }

  // What to write next, decided under mutex_ and written by flush() without it: a write can block
  // (for 1 s, Fast DDS's health check of a dead world's full shared-memory port), and the main loop
  // must still take mutex_ to notice a killed world on time.
  struct Outbox {
    bool command = false;
    std::int64_t step = -1;
    core::Vec2 velocity{0.0, 0.0};
    bool diagnostics = false;
    std::int64_t diagnostics_step = -1;
    core::DefenderCommand defender;
  };

  // Called with mutex_ held.
  void sendCommand(std::int64_t step, const core::Vec2& v) {
    last_sent_ = Clock::now();
    outbox_.command = true;
    outbox_.step = step;
    outbox_.velocity = v;
  }

  // Called with mutex_ held.
  void publishDiagnostics(const core::DefenderCommand& c) {
    outbox_.diagnostics = true;
    outbox_.diagnostics_step = state_.step;
    outbox_.defender = c;
  }

  // Writes what the outbox holds; never called with mutex_ held.
  void flush() {
    Outbox out;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      std::swap(out, outbox_);
    }
    if (!out.command && !out.diagnostics) return;
    std::lock_guard<std::mutex> lock(write_mutex_);
    if (out.command) {
      command_.agent_id(options_.id);
      command_.run_id(run_id_);
      command_.owner(owner_);
      command_.step(out.step);
      command_.velocity().x(out.velocity.x());
      command_.velocity().y(out.velocity.y());
      command_writer_->write(&command_);
    }
    if (out.diagnostics) {
      const core::DefenderCommand& c = out.defender;
      diagnostics_.agent_id(options_.id);
      diagnostics_.run_id(run_id_);
      diagnostics_.step(out.diagnostics_step);
      diagnostics_.psi(c.psi);
      diagnostics_.psi_prime(c.psi_prime);
      diagnostics_.psi_prime_rate(c.psi_prime_rate);
      diagnostics_.goal().x(c.goal.x());
      diagnostics_.goal().y(c.goal.y());
      diagnostics_.mode(core::toString(c.mode));
      diagnostics_writer_->write(&diagnostics_);
    }
  }

  AgentOptions options_;
  const std::atomic<bool>& stop_;
  std::unique_ptr<dds::Participant> participant_;
  std::uint64_t owner_ = 0;
  std::atomic<std::uint64_t> run_id_{0};
  fdds::DataReader* scenario_reader_ = nullptr;
  fdds::DataReader* state_reader_ = nullptr;
  fdds::DataWriter* command_writer_ = nullptr;
  fdds::DataWriter* diagnostics_writer_ = nullptr;
  std::unique_ptr<dds::DataWaiter> scenario_waiter_;
  std::mutex mutex_;  // the listener and the main loop share the agent's state
  std::mutex write_mutex_;  // command_ and diagnostics_, written by either thread in flush()
  Outbox outbox_;
  std::condition_variable wake_;
  bool ready_ = false;
  int exit_code_ = -1;
  core::Scenario scenario_;
  std::unique_ptr<core::HerdingModel> model_;
  std::unique_ptr<core::AttackerBrain> attacker_;
  std::unique_ptr<core::DefenderBrain> defender_;
  core::WorldState state_;
  std::size_t slot_ = 0;
  std::int64_t last_step_ = -1;
  core::Vec2 last_command_{0.0, 0.0};
  bool joined_ = false;
  Clock::time_point last_world_heard_{};
  bool world_running_ = false;  // a running (or final) state of this run came since the join request
  Clock::time_point connected_at_{};
  Clock::time_point last_sent_{};
  int rejected_states_ = 0;
  msg::Command command_;
  msg::Diagnostics diagnostics_;
};

}  // namespace

int runAgent(const AgentOptions& options, const std::atomic<bool>& stop) {
  Agent agent(options, stop);
  return agent.run();
}

}  // namespace herding::agents
