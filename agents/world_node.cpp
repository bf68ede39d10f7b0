#include "agents/world_node.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <random>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include "agents/dds_entities.h"
#include "agents/translators.h"
#include "agents/writer_partitions.h"
#include "common/herding_model.h"
#include "common/run_output.h"
#include "common/safety_metrics.h"
#include "common/scenario_loader.h"
#include "common/world.h"
#include "herding.h"

namespace herding::agents {

namespace {

using Clock = std::chrono::steady_clock;
using Seconds = std::chrono::duration<double>;

std::uint64_t randomNonce() {
  std::random_device device;
  std::uint64_t value = 0;
  while (value == 0) value = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  return value;
}

// Commands are taken on the middleware's receive thread (a listener) so that a lockstep step wakes
// the world once, when the last answer is in, instead of once per agent.
class World : public eprosima::fastdds::dds::DataReaderListener {
 public:
  World(const core::Scenario& scenario, const WorldOptions& options, const std::atomic<bool>& stop)
      : scenario_(scenario),
        options_(options),
        stop_(stop),
        model_(core::buildHerdingModel(scenario_)),
        state_(core::initialState(scenario_)),
        monitor_(scenario_, model_),
        participant_(options.domain, "herd_world", dds::securityFilesIn(options.security_dir, "world"),
                     &writer_partitions_),
        run_id_(randomNonce()) {
    const int n = scenario_.defenderCount();
    ids_.push_back(core::kAttackerId);
    for (int j = 0; j < n; ++j) ids_.push_back(core::defenderId(j));
    owners_.assign(ids_.size(), 0);
    latest_step_.assign(ids_.size(), kNone);
    latest_command_.assign(ids_.size(), core::Vec2::Zero());
    last_heard_.assign(ids_.size(), Clock::now());
    commands_.defenders.assign(static_cast<std::size_t>(n), core::Vec2::Zero());
    const int readers = std::max(static_cast<int>(ids_.size()), options.wait_readers);  // agents and recorders
    scenario_writer_ = participant_.createWriter(dds::TopicKind::kScenario, "", 1, readers);
    // A deeper history than the agents need: a recorder that falls behind under load can still
    // have a dropped state repaired (agents only ever answer the newest). When a recorder must see
    // the whole run (--wait-readers), deeper still: a secured recorder fell more than 64 states
    // behind and lost 13 of 15,001.
    state_writer_ = participant_.createWriter(dds::TopicKind::kWorldState, "", options.wait_readers > 0 ? 1024 : 64,
                                              readers);
    // Each agent writes in the partition named after it; the world listens to all of them.
    command_reader_ = participant_.createReader(dds::TopicKind::kCommand, ids_, static_cast<int>(ids_.size()),
                                                false, options.reliability);
  }

  ~World() override {
    command_reader_->set_listener(nullptr);
    participant_.get()->set_listener(nullptr);
  }

  void on_data_available(eprosima::fastdds::dds::DataReader*) override { pollCommands(); }

  // Takes what has arrived (without our lock: the middleware locks the reader itself), then
  // records it under mutex_. Called by the listener and, as a fallback should a notification
  // ever be missed, by the main thread whenever a wait times out.
  void pollCommands() {
    thread_local std::vector<msg::Command> taken;
    taken.clear();
    msg::Command command;
    eprosima::fastdds::dds::SampleInfo info;
    std::size_t outside = 0;
    while (command_reader_->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      // Agent X's commands count only from a writer in partition X (what access control enforces).
      // A writer not yet known is skipped, not counted: agents repeat themselves every 150 ms.
      using Verdict = dds::WriterPartitions::Verdict;
      const Verdict verdict = writer_partitions_.check(info.sample_identity.writer_guid(), command.agent_id());
      if (verdict != Verdict::kInside) {
        outside += verdict == Verdict::kOutside;
        continue;
      }
      taken.push_back(command);
    }
    if (taken.empty() && outside == 0) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (outside > 0) {
      monitor_.countRejected(static_cast<int>(outside));
      if (refused_ids_.insert("#outside-partition").second) {
        log("refused commands written outside the partition of the agent they name (counted as rejected)");
      }
    }
    const std::size_t before = joinedCount();
    const auto now = Clock::now();
    for (const msg::Command& c : taken) recordCommand(c, now);
    if (allAnswered() || joinedCount() != before || rejoined_) wake_.notify_one();
  }

  int run() {
    command_reader_->set_listener(this);
    dds::describeScenario(scenario_, run_id_, scenario_msg_);
    scenario_writer_->write(&scenario_msg_);
    log("scenario '" + scenario_.name + "' published on domain " + std::to_string(options_.domain) +
        ", waiting for " + std::to_string(ids_.size()) + " agents");
    const int joined = join();
    if (joined != kExitSuccess) return joined;

    std::unique_ptr<core::TrajectoryWriter> trajectory;
    if (!options_.out_dir.empty()) {
      core::makeDirectories(options_.out_dir);
      trajectory = std::make_unique<core::TrajectoryWriter>(options_.out_dir + "/trajectory.csv");
      trajectory->write(state_);
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      monitor_.observeState(state_);
    }
    const std::int64_t steps = scenario_.stepCount();
    const auto started = Clock::now();
    int code = kExitSuccess;
    const double rate = options_.rate_hz > 0.0 ? options_.rate_hz : 1.0 / scenario_.dt;
    const auto period = std::chrono::duration_cast<Clock::duration>(Seconds(1.0 / rate));
    auto deadline = Clock::now();
    auto previous_start = deadline;
    step_seconds_.reserve(static_cast<std::size_t>(steps));
    for (std::int64_t k = 0; k < steps; ++k) {
      const auto step_start = Clock::now();
      publishState(msg::PHASE_RUNNING);
      if (options_.mode == ClockMode::kRealtime && k > 0) {
        // Real time: how far each period between two published states is from the nominal one.
        step_seconds_.push_back(std::abs(Seconds(step_start - previous_start).count() - Seconds(period).count()));
      }
      previous_start = step_start;
      if (options_.mode == ClockMode::kLockstep) {
        code = awaitCommands();
        step_seconds_.push_back(Seconds(Clock::now() - step_start).count());
      } else {
        deadline += period;
        // Fell behind by more than a period (a busy machine): go on from now rather than
        // publishing a burst of steps to catch up; the rate stays at most the nominal one.
        if (Clock::now() > deadline + period) deadline = Clock::now() + period;
        code = collectUntil(deadline);
      }
      if (code != kExitSuccess) break;
      applyCommands();
      if (trajectory) trajectory->write(state_);
    }
    const double wall = Seconds(Clock::now() - started).count();
    core::RunSummary summary;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      summary = monitor_.summary();
    }
    const int outcome = code != kExitSuccess ? code : (summary.success ? kExitSuccess : kExitNotSuccess);
    publishState(msg::PHASE_FINISHED, outcome);  // first, so agents leave while the files are written
    if (trajectory) trajectory->close();
    if (!options_.out_dir.empty()) core::writeSummaryFile(options_.out_dir + "/summary.json", summary);
    std::ostringstream line;
    line << core::summaryLine(summary) << "; " << state_.step << " steps in " << wall << " s ("
         << (wall > 0 ? static_cast<double>(state_.step) / wall : 0.0) << " steps/s)";
    if (summary.rejected_commands) line << ", " << summary.rejected_commands << " commands rejected";
    if (options_.mode == ClockMode::kRealtime) {
      line << ", late " << summary.late_commands << ", missing " << summary.missing_commands;
      const double answers = static_cast<double>(state_.step) * static_cast<double>(ids_.size());
      if (answers > 0) line << " (" << 100.0 * static_cast<double>(summary.late_commands) / answers << "% late)";
      if (!step_seconds_.empty()) {
        line << ", period jitter median " << percentile(0.5) * 1e6 << " us, p99 " << percentile(0.99) * 1e6 << " us";
      }
    } else if (!step_seconds_.empty()) {
      line << ", step latency median " << percentile(0.5) * 1e6 << " us, p99 "
           << percentile(0.99) * 1e6 << " us, max " << percentile(1.0) * 1e6 << " us";
    }
    std::cout << line.str() << std::endl;
    awaitEnd(outcome);
    return outcome;
  }

 private:
  static constexpr std::int64_t kNone = -2;  // no command yet; -1 is the join request

  void log(const std::string& text) { std::cerr << "herd_world: " << text << std::endl; }

  // Of the lockstep steps' wall time (publish the state, get every answer), or in real time of
  // each period's distance from the nominal one.
  double percentile(double q) {
    std::vector<double> sorted = step_seconds_;
    const std::size_t i = std::min(sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(i), sorted.end());
    return sorted[i];
  }

  void publishState(msg::RunPhase phase, int outcome = -1) {
    dds::StateExtras extras;
    extras.run_id = run_id_;
    extras.phase = phase;
    extras.outcome = outcome;
    extras.owners = &owners_;
    dds::fillStateMessage(state_, extras, state_msg_);
    state_writer_->write(&state_msg_);
    last_publish_ = Clock::now();
  }

  // After the FINISHED state: waits until every agent has seen it (without this wait, one CI run's
  // attacker missed the last state and waited out its 30 s). Reliable readers acknowledge it; a
  // best-effort reader may miss it, so it is said again every 100 ms while agents' command
  // writers are still matched (an agent leaves when it sees the end), for at most 2 s.
  void awaitEnd(int outcome) {
    const auto until = Clock::now() + std::chrono::seconds(2);
    const eprosima::fastrtps::Duration_t repeat(0, 100000000);
    while (true) {
      const auto round = Clock::now();
      const bool acknowledged = state_writer_->wait_for_acknowledgments(repeat) == ReturnCode_t::RETCODE_OK;
      eprosima::fastdds::dds::SubscriptionMatchedStatus matched;
      command_reader_->get_subscription_matched_status(matched);
      if ((acknowledged && matched.current_count == 0) || Clock::now() >= until) return;
      std::this_thread::sleep_until(round + std::chrono::milliseconds(100));
      if (matched.current_count > 0) publishState(msg::PHASE_FINISHED, outcome);
    }
  }

  std::size_t joinedCount() const {
    std::size_t joined = 0;
    for (std::uint64_t owner : owners_) joined += owner != 0;
    return joined;
  }

  // Records what one command says. Holds mutex_.
  void recordCommand(const msg::Command& command, Clock::time_point now) {
    if (command.run_id() != run_id_) return;  // an agent still answering an older world
    const int index = dds::agentIndex(command.agent_id(), scenario_.defenderCount());
    if (index == -2) {
      if (refused_ids_.insert(command.agent_id()).second) {
        log("refused commands from unknown agent id '" + command.agent_id() + "'");
      }
      monitor_.countRejected(1);
      return;
    }
    const std::size_t slot = static_cast<std::size_t>(index + 1);
    if (owners_[slot] == 0) {
      owners_[slot] = command.owner();
      log(ids_[slot] + " joined");
    } else if (owners_[slot] != command.owner() && !alive(slot) && command.step() == -1) {
      // A dead agent restarted with the same id: it takes its place again.
      owners_[slot] = command.owner();
      latest_step_[slot] = kNone;
      setAlive(slot, true);
      monitor_.rejoinAgent(ids_[slot], state_.time);
      log(ids_[slot] + " rejoined at step " + std::to_string(state_.step));
      rejoined_ = true;
    } else if (owners_[slot] == command.owner() && !alive(slot)) {
      // Declared dead but still there (its liveliness came back): it takes its place again.
      setAlive(slot, true);
      latest_step_[slot] = kNone;
      monitor_.rejoinAgent(ids_[slot], state_.time);
      log(ids_[slot] + " is back (liveliness regained) at step " + std::to_string(state_.step));
      rejoined_ = true;
    } else if (owners_[slot] != command.owner()) {
      if (refused_ids_.insert(command.agent_id() + "#" + std::to_string(command.owner())).second) {
        log("refused a second process claiming agent id '" + command.agent_id() +
            "' (the first one holds it)");
      }
      return;
    }
    last_heard_[slot] = now;
    if (command.step() == -1) return;  // a repeated join request
    if (command.step() > state_.step || command.step() < -1) {
      monitor_.countRejected(1);  // an answer to a state never published: malformed
      return;
    }
    if (command.step() < latest_step_[slot]) return;  // stale
    latest_step_[slot] = command.step();
    // Non-finite velocities are kept: advanceWorld rejects and counts them, and holds the agent.
    latest_command_[slot] = {command.velocity().x(), command.velocity().y()};
  }

  std::string missingJoins() const {
    std::string names;
    for (std::size_t i = 0; i < ids_.size(); ++i) {
      if (owners_[i] == 0) names += (names.empty() ? "" : ", ") + ids_[i];
    }
    return names;
  }

  int join() {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(Seconds(options_.join_timeout));
    std::size_t published = 0;
    publishState(msg::PHASE_JOINING);
    // The listener was set before the scenario went out, so nothing came before it. The main
    // thread never calls into the middleware while it holds mutex_ (the listener takes the
    // reader's lock, then mutex_).
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      const std::size_t joined = joinedCount();
      if (joined == ids_.size() && !joined_at_) {
        joined_at_ = true;
        last_heard_.assign(ids_.size(), Clock::now());  // silence counts from the start of the run
        log("all " + std::to_string(ids_.size()) + " agents joined in " +
            core::formatDouble(std::round(Seconds(Clock::now() - started_).count() * 1000.0) / 1000.0) + " s");
      }
      if (joined != published || Clock::now() - last_publish_ > dds::kHeartbeatPeriod) {
        published = joined;
        lock.unlock();
        publishState(msg::PHASE_JOINING);  // owners are part of the state
        lock.lock();
      }
      if (joined == ids_.size()) {
        lock.unlock();
        eprosima::fastdds::dds::PublicationMatchedStatus matched;
        state_writer_->get_publication_matched_status(matched);
        lock.lock();
        if (matched.current_count >= options_.wait_readers) return kExitSuccess;
      }
      if (stop_ || Clock::now() > until) {
        const bool interrupted = stop_;
        const std::string missing = missingJoins();
        std::vector<std::string> missing_why;
        for (std::size_t i = 0; i < ids_.size(); ++i) {
          if (owners_[i] == 0) missing_why.push_back(writer_partitions_.describe(ids_[i]));
        }
        lock.unlock();
        if (!interrupted) {
          log(commandReaderStatus());
          log("join timeout after " + core::formatDouble(options_.join_timeout) + " s: " +
              (missing.empty() ? "fewer than " + std::to_string(options_.wait_readers) +
                                     " readers of the world state (--wait-readers)"
                               : "no agent joined as " + missing));
          for (const std::string& why : missing_why) log("  " + why);
        }
        publishState(msg::PHASE_FINISHED, interrupted ? kExitInterrupted : kExitBadInput);
        awaitEnd(interrupted ? kExitInterrupted : kExitBadInput);
        return interrupted ? kExitInterrupted : kExitBadInput;
      }
      if (wake_.wait_for(lock, std::chrono::milliseconds(50)) == std::cv_status::timeout) {
        lock.unlock();
        pollCommands();
        lock.lock();
      }
    }
  }

  // An agent that sent nothing (not even its heartbeat) for --agent-timeout is lost: its process
  // died or hangs. From the next step on it holds still and lockstep stops waiting for it.
  // Holds mutex_.
  void declareSilentAgentsLost() {
    const auto now = Clock::now();
    const auto limit = std::chrono::duration_cast<Clock::duration>(Seconds(options_.agent_timeout));
    for (std::size_t i = 0; i < ids_.size(); ++i) {
      if (!alive(i) || now - last_heard_[i] < limit) continue;
      setAlive(i, false);
      monitor_.loseAgent(ids_[i], state_.time);
      log(ids_[i] + " lost (silent for " +
          std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(now - last_heard_[i]).count()) +
          " ms) at step " + std::to_string(state_.step) + ", t = " + core::formatDouble(state_.time) +
          " s; going on without it");
    }
  }

  // What the middleware says of the command reader, for the messages that say agents went silent.
  std::string commandReaderStatus() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus matched;
    eprosima::fastdds::dds::SampleLostStatus lost;
    eprosima::fastdds::dds::SampleRejectedStatus rejected;
    command_reader_->get_subscription_matched_status(matched);
    command_reader_->get_sample_lost_status(lost);
    command_reader_->get_sample_rejected_status(rejected);
    return "the command reader has " + std::to_string(matched.current_count) + " writers matched, " +
           std::to_string(lost.total_count) + " samples lost, " + std::to_string(rejected.total_count) +
           " rejected for its resource limits";
  }

  bool allAnswered() const {
    for (std::size_t i = 0; i < ids_.size(); ++i) {
      if (alive(i) && latest_step_[i] != state_.step) return false;
    }
    return true;
  }

  bool alive(std::size_t slot) const {
    return slot == 0 ? state_.attacker.alive : state_.defenders[slot - 1].alive;
  }
  void setAlive(std::size_t slot, bool value) {
    (slot == 0 ? state_.attacker : state_.defenders[slot - 1]).alive = value;
  }

  // Lockstep: step k+1 only after every live agent answered step k.
  int awaitCommands() {
    const auto started = Clock::now();
    const auto resend = std::chrono::duration_cast<Clock::duration>(Seconds(options_.resend_interval));
    const auto give_up = std::chrono::duration_cast<Clock::duration>(Seconds(options_.command_timeout));
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      declareSilentAgentsLost();
      if (allAnswered()) return kExitSuccess;
      if (stop_) return kExitInterrupted;
      const auto now = Clock::now();
      if (now - started > give_up) {
        std::string silent;
        for (std::size_t i = 0; i < ids_.size(); ++i) {
          if (alive(i) && latest_step_[i] != state_.step) silent += (silent.empty() ? "" : ", ") + ids_[i];
        }
        log("no command for step " + std::to_string(state_.step) + " within " +
            core::formatDouble(options_.command_timeout) + " s from " + silent + "; stopping (" +
            commandReaderStatus() + ")");
        return kExitAgentsSilent;
      }
      // A sample lost before a reader matched is not waited for: publish the state again; agents
      // answer a repeated state with the same command. A rejoined agent needs it at once.
      if (now - last_publish_ > resend || rejoined_) {
        rejoined_ = false;
        lock.unlock();
        publishState(msg::PHASE_RUNNING);
        lock.lock();
        continue;
      }
      if (wake_.wait_for(lock, std::chrono::milliseconds(20)) == std::cv_status::timeout) {
        lock.unlock();
        pollCommands();
        lock.lock();
      }
    }
  }

  // Real time: collect until the tick's deadline, then go on with what arrived.
  int collectUntil(Clock::time_point deadline) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_until(lock, deadline, [&] { return allAnswered() || stop_; });
    }
    if (stop_) return kExitInterrupted;
    // Hold the rest of the period even if every answer is in: the rate is the world's.
    std::this_thread::sleep_until(deadline);
    pollCommands();
    std::lock_guard<std::mutex> lock(mutex_);
    declareSilentAgentsLost();
    int late = 0, missing = 0;
    for (std::size_t i = 0; i < ids_.size(); ++i) {
      if (!alive(i) || latest_step_[i] == state_.step) continue;
      if (latest_step_[i] >= 0) ++late;
      else ++missing;
    }
    monitor_.countLate(late);
    monitor_.countMissing(missing);
    return kExitSuccess;
  }

  void applyCommands() {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto command = [&](std::size_t slot) {
      return latest_step_[slot] >= 0 ? latest_command_[slot] : core::Vec2::Zero();
    };
    commands_.attacker = command(0);
    for (std::size_t j = 0; j < commands_.defenders.size(); ++j) {
      commands_.defenders[j] = command(j + 1);
      if (state_.defenders[j].alive && core::isFinite(commands_.defenders[j])) {
        monitor_.observeDefenderCommand(commands_.defenders[j]);
      }
    }
    monitor_.countRejected(core::advanceWorld(state_, commands_, scenario_));
    monitor_.observeState(state_);
  }

  core::Scenario scenario_;
  WorldOptions options_;
  const std::atomic<bool>& stop_;
  core::HerdingModel model_;
  core::WorldState state_;
  core::RunMonitor monitor_;
  core::StepCommands commands_;
  dds::WriterPartitions writer_partitions_{dds::kCommandTopic};  // before participant_: its listener
  dds::Participant participant_;
  std::uint64_t run_id_;
  eprosima::fastdds::dds::DataWriter* scenario_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* state_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* command_reader_ = nullptr;
  std::mutex mutex_;  // guards what the listener touches: owners, latest commands, monitor, state
  std::condition_variable wake_;
  std::vector<std::string> ids_;
  std::vector<std::uint64_t> owners_;
  std::vector<std::int64_t> latest_step_;
  std::vector<core::Vec2> latest_command_;
  std::set<std::string> refused_ids_;
  msg::ScenarioDescription scenario_msg_;
  msg::WorldState state_msg_;
  Clock::time_point last_publish_;
  std::vector<double> step_seconds_;
  std::vector<Clock::time_point> last_heard_;  // per agent: its last sample of any kind
  bool rejoined_ = false;
  bool joined_at_ = false;
  Clock::time_point started_ = Clock::now();  // discovery time counts from here
};

}  // namespace

int runWorld(const core::Scenario& scenario, const WorldOptions& options,
             const std::atomic<bool>& stop) {
  World world(scenario, options, stop);
  return world.run();
}

}  // namespace herding::agents
