#include "tools/logger/recording/recorder.h"

#include <algorithm>
#include <iostream>
#include <sstream>

#include "agents/dds/translators.h"
#include "common/io/scenario_loader.h"
#include "common/protocol/protocol_messages.h"
#include "tools/logger/scene/scene.h"

namespace herding::logger {
namespace {

// How long a recorder waits, after the end of the run, for the run's writers to leave.
constexpr std::chrono::seconds kLingerAfterEnd{10};
// A chunk at least this often, flushed: a kill -9 loses at most that much.
constexpr std::chrono::milliseconds kFlushEvery{500};

bool chosen(const std::vector<TopicInfo>& topics, dds::TopicKind kind) {
  return std::any_of(topics.begin(), topics.end(), [kind](const TopicInfo& t) { return t.kind == kind; });
}

}  // namespace

// The scene channel of a recording (foxglove.SceneUpdate, JSON): built from the recorded scenario,
// world states and diagnostics of one run, one scene every kSceneEverySteps steps and at the end,
// logged at the time its world state was received so it sits on the recording's own timeline.
class SceneRecorder {
 public:
  explicit SceneRecorder(mcap::Writer& writer) : writer_(writer) {
    const std::uint16_t schema = writer_.addSchema(kSceneSchemaName, "jsonschema", sceneUpdateJsonSchema());
    channel_ = writer_.addChannel(schema, kSceneTopic, "json");
  }

  // A scenario or diagnostics sample (states: takeState).
  void take(const RawSample& s) {
    if (s.kind == dds::TopicKind::kScenario) {
      takeScenario(s);
    } else if (s.kind == dds::TopicKind::kDiagnostics && builder_) {
      msg::Diagnostics d;
      if (!decode(s.cdr, d) || d.run_id() != run_id_) return;
      core::DiagnosticsMessage plain;
      dds::fromWire(d, plain);
      builder_->addDiagnostics(plain);
    }
  }
  // A world state, `w` its decoded sample `s`.
  void takeState(const RawSample& s, const msg::WorldState& w) {
    if (!builder_ || w.run_id() != run_id_) return;
    dds::fromWire(w, plain_);
    std::string why;
    if (plain_.phase == core::RunPhase::kJoining || !core::readWorldState(plain_, *scenario_, state_, why)) return;
    const bool finished = plain_.phase == core::RunPhase::kFinished;
    builder_->setPhase(finished ? "finished" : "running");
    if (state_.step % kSceneEverySteps != 0 && !finished) {
      builder_->observe(state_);
      return;
    }
    const std::string json = builder_->update(state_);
    writer_.write(channel_, s.receive_ns, s.publish_ns, reinterpret_cast<const std::uint8_t*>(json.data()),
                  json.size());
    ++written_;
  }
  std::uint64_t written() const { return written_; }

 private:
  void takeScenario(const RawSample& s) {
    msg::ScenarioDescription d;
    if (!decode(s.cdr, d) || d.run_id() == run_id_) return;
    try {
      scenario_ = dds::scenarioFromWire(d);
    } catch (const core::ScenarioError&) {
      return;  // export says why; the scene just has nothing to draw
    }
    run_id_ = d.run_id();
    builder_ = std::make_unique<SceneBuilder>(*scenario_, run_id_);
  }
  mcap::Writer& writer_;
  std::uint16_t channel_ = 0;
  std::uint64_t run_id_ = 0;
  std::optional<core::Scenario> scenario_;
  std::unique_ptr<SceneBuilder> builder_;
  core::WorldStateMessage plain_;
  core::WorldState state_;
  std::uint64_t written_ = 0;
};

Recorder::Recorder(Options options, const dds::Roster& roster)
    : options_(std::move(options)),
      roster_(roster),
      writer_(std::make_unique<mcap::Writer>(options_.path, mcap::Writer::Options{})) {
  for (const TopicInfo& t : options_.topics) {
    const std::uint16_t schema = writer_->addSchema(t.type_name, "omgidl", idlText());
    channel_[t.kind] = writer_->addChannel(schema, t.topic, "cdr", {{"dds_type", t.type_name}});
  }
  // A scene needs the scenario and the states (docs/architecture.md, "Recordings").
  if (channel_.count(dds::TopicKind::kScenario) && channel_.count(dds::TopicKind::kWorldState)) {
    scene_ = std::make_unique<SceneRecorder>(*writer_);
  }
  defer_states_ = chosen(options_.topics, dds::TopicKind::kWorldState) &&
                  chosen(options_.topics, dds::TopicKind::kCommand) &&
                  chosen(options_.topics, dds::TopicKind::kScenario);
  states_read_ = !defer_states_;
  first_topics_ = options_.topics;
  if (defer_states_) {
    first_topics_.erase(std::remove_if(first_topics_.begin(), first_topics_.end(),
                                       [](const TopicInfo& t) { return t.kind == dds::TopicKind::kWorldState; }),
                        first_topics_.end());
  }
}

Recorder::~Recorder() = default;

void Recorder::onSamples(std::vector<RawSample>& samples) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (RawSample& s : samples) {
    if (s.kind == dds::TopicKind::kWorldState && isEndOfRun(s.cdr)) finished_ = true;
    if (s.kind == dds::TopicKind::kScenario) {
      if (s.cdr == last_scenario_) continue;
      noteScenario(s);
    }
    pending_.push_back(std::move(s));
    ++received_;
  }
  wake_.notify_one();
}

void Recorder::noteScenario(const RawSample& s) {
  last_scenario_ = s.cdr;
  msg::ScenarioDescription d;
  if (!decode(s.cdr, d)) return;
  // Every agent's command writer: the attackers (from the scenario's text) and d1..dN.
  try {
    agent_count_ = static_cast<std::uint32_t>(dds::scenarioFromWire(d).agentCount());
  } catch (const core::ScenarioError&) {
    agent_count_ = d.defender_count() + 1;
  }
}

void Recorder::join() {
  if (roster_.secured()) {
    const dds::Roster& roster = roster_;
    watch_ = std::make_unique<dds::HandshakeWatch>(
        [&roster](const std::string& name) { return roster.idOfParticipant(name); });
  }
  participant_ = std::make_unique<dds::Participant>(options_.domain, roster_.participantNameOf("logger"),
                                                    roster_.securityFilesOf("logger"), watch_.get());
  taps_ = std::make_unique<Taps>(*participant_, first_topics_, [this](std::vector<RawSample>& s) { onSamples(s); });
}

void Recorder::readStatesWhenReady() {
  if (states_read_) return;
  core::StateReadGate::Seen seen;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (agent_count_) seen.agents = static_cast<int>(*agent_count_);
  }
  dds::fdds::SubscriptionMatchedStatus matched;
  taps_->reader(dds::TopicKind::kCommand)->get_subscription_matched_status(matched);
  seen.command_writers = matched.current_count;
  if (watch_) seen.stuck_peers = watch_->unauthenticatedFor(gate_.config().stuck_after);
  switch (gate_.next(seen, Clock::now())) {
    case core::StateReadGate::Action::kWait: return;
    case core::StateReadGate::Action::kRenew:
      std::cerr << "herd_logger: " << gate_.renewalReason() << std::endl;
      taps_.reset();
      participant_.reset();
      join();
      return;
    case core::StateReadGate::Action::kReadStates: break;
  }
  if (!gate_.shortfall().empty()) {
    std::cerr << "herd_logger: warning: " << gate_.shortfall()
              << ": reading the world state anyway; the missing agents' commands are not in the recording" << std::endl;
  }
  taps_->add(*findTopic("world_state"));
  states_read_ = true;
}

void Recorder::writeToFile(const std::vector<RawSample>& samples) {
  for (const RawSample& s : samples) {
    writer_->write(channel_.at(s.kind), s.receive_ns, s.publish_ns, s.cdr.data(), s.cdr.size());
    if (s.kind != dds::TopicKind::kWorldState) {
      if (scene_) scene_->take(s);
      continue;
    }
    msg::WorldState w;
    if (!decode(s.cdr, w)) continue;
    if (w.phase() != msg::PHASE_JOINING) {
      if (w.run_id() != covered_run_) {  // a new run: its own steps
        covered_run_ = w.run_id();
        coverage_ = StepCoverage{};
      }
      coverage_.add(w.step());
    }
    if (scene_) scene_->takeState(s, w);
  }
}

std::string Recorder::missingStates() const {
  const std::string sentence = coverage_.missingSentence(options_.path);
  if (sentence.empty()) return "";
  return "herd_logger: warning: " + sentence +
         ": the world's writer dropped them before this recorder acknowledged them (it fell more than the "
         "writer's history behind); herd_logger export refuses the file";
}

// After the end of the run, until every writer has left (kLingerAfterEnd at most): another
// writer's samples may still be on their way, as a replay's reliable writers run up to a history
// ahead of a recorder that falls behind and leave only once it acknowledged them.
bool Recorder::runOver(Clock::time_point start) {
  if (finished_ && !finished_at_) finished_at_ = Clock::now();
  if (finished_at_ && (taps_->writersMatched() == 0 || Clock::now() - *finished_at_ > kLingerAfterEnd)) return true;
  return options_.duration > 0 && std::chrono::duration<double>(Clock::now() - start).count() >= options_.duration;
}

std::string Recorder::run(const std::function<bool()>& stop) {
  join();
  std::cerr << "herd_logger: recording " << options_.topics.size() << " topics on domain " << options_.domain << " to "
            << options_.path << std::endl;
  const auto start = Clock::now();
  auto last_flush = Clock::now();
  std::vector<RawSample> batch;
  while (!runOver(start) && !stop()) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(states_read_ ? 100 : 10));
      batch.swap(pending_);
    }
    writeToFile(batch);
    batch.clear();
    readStatesWhenReady();
    if (Clock::now() - last_flush > kFlushEvery) {
      writer_->flushChunk();
      last_flush = Clock::now();
    }
  }
  std::uint64_t total = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    writeToFile(pending_);
    pending_.clear();
    total = received_;
  }
  writer_->close();
  if (const std::string missing = missingStates(); !missing.empty()) std::cerr << missing << std::endl;
  const std::uint64_t scenes = scene_ ? scene_->written() : 0;
  std::ostringstream line;
  line << "herd_logger: " << total << " samples received, " << writer_->messagesWritten() - scenes << " written to "
       << options_.path << (finished_ ? " (end of run)" : "") << ", and " << scenes << " scene messages ("
       << kSceneTopic << ")";
  return line.str();
}

}  // namespace herding::logger
