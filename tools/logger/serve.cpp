#include "tools/logger/serve.h"

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "agents/dds/handshake_watch.h"
#include "agents/dds/translators.h"
#include "agents/nodes/process_signals.h"
#include "common/io/scenario_loader.h"
#include "common/protocol/participant_renewal.h"
#include "tools/logger/foxglove/foxglove_server.h"
#include "tools/logger/foxglove/viewer_page.h"
#include "tools/logger/scene/scene.h"
#include "tools/logger/wire/wire_samples.h"

namespace herding::logger {

namespace {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

// The scene is built on a thread of its own: every world state is observed in order (trails and
// teams), in batches at most every kSceneInterval of wall time, and the newest of each batch drawn
// and sent while a client subscribes, since a scene is 30-50 KB of JSON (docs/architecture.md,
// "Scenes at most 20 a second"). States wait for their batch, 4,096 at most: past that the oldest
// go. The DDS listener only copies bytes, and wakes the thread only for a batch's first state: a
// wake-up per state cost more than the work it carried (docs/performance.md).
class SceneWorker {
 public:
  SceneWorker(foxglove::Server& server, std::uint32_t channel) : server_(server), channel_(channel) {
    thread_ = std::thread([this] { loop(); });
  }
  ~SceneWorker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }
  void scenario(const std::vector<std::uint8_t>& cdr) {
    std::lock_guard<std::mutex> lock(mutex_);
    scenario_cdr_ = cdr;
  }
  void diagnostics(const std::vector<std::uint8_t>& cdr) {
    msg::Diagnostics d;
    if (!decode(cdr, d)) return;
    std::lock_guard<std::mutex> lock(mutex_);
    diagnostics_[d.agent_id()] = d;
  }
  void state(const RawSample& s) {
    bool first;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      first = states_.empty();
      states_.push_back(s);
      if (states_.size() > kMaxPendingStates) states_.pop_front();
    }
    if (first) wake_.notify_one();
  }

 private:
  // The newest state of a batch, to draw, with when serve took it from DDS.
  struct Undrawn {
    core::WorldState state;
    std::uint64_t receive_ns = 0;
  };

  void loop() {
    std::optional<core::Scenario> scenario;
    std::uint64_t run_id = 0;
    std::unique_ptr<SceneBuilder> builder;
    Clock::time_point next_batch = Clock::now();
    while (true) {
      std::deque<RawSample> states;
      std::optional<std::vector<std::uint8_t>> scenario_cdr;
      std::map<std::string, msg::Diagnostics> diagnostics;
      std::optional<Undrawn> undrawn;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || !states_.empty(); });  // a batch's first state
        wake_.wait_until(lock, next_batch, [&] { return stop_; });    // and the others until its time
        if (stop_) return;
        next_batch = Clock::now() + kSceneInterval;
        states.swap(states_);
        scenario_cdr.swap(scenario_cdr_);
        diagnostics.swap(diagnostics_);
      }
      if (scenario_cdr) {
        msg::ScenarioDescription d;
        if (decode(*scenario_cdr, d) && (!scenario || d.run_id() != run_id)) {
          try {
            scenario = dds::scenarioFromWire(d);
            run_id = d.run_id();
            builder = std::make_unique<SceneBuilder>(*scenario, run_id);
          } catch (const std::exception& e) {
            std::cerr << "herd_logger: the scenario on the wire is invalid, no scene: " << e.what() << std::endl;
            scenario.reset();
            builder.reset();
          }
        }
      }
      if (!builder) continue;
      for (const auto& [id, d] : diagnostics) {
        if (d.run_id() != run_id) continue;
        core::DiagnosticsMessage plain;
        dds::fromWire(d, plain);
        builder->addDiagnostics(plain);
      }
      for (const RawSample& sample : states) {
        msg::WorldState wire;
        core::WorldStateMessage plain;
        Undrawn next;
        std::string why;
        if (!decode(sample.cdr, wire)) continue;
        dds::fromWire(wire, plain);
        if (plain.run_id != run_id || plain.phase == core::RunPhase::kJoining ||
            !core::readWorldState(plain, *scenario, next.state, why)) {
          continue;
        }
        next.receive_ns = sample.receive_ns;
        builder->setPhase(plain.phase == core::RunPhase::kFinished ? "finished" : "running");
        builder->observe(next.state);
        undrawn = std::move(next);
      }
      if (undrawn && server_.hasSubscribers(channel_)) {
        server_.publish(channel_, undrawn->receive_ns, builder->update(undrawn->state));
      }
    }
  }

  foxglove::Server& server_;
  std::uint32_t channel_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  static constexpr std::size_t kMaxPendingStates = 4096;
  static constexpr std::chrono::milliseconds kSceneInterval{50};  // 20 scenes a second at most
  std::deque<RawSample> states_;
  std::optional<std::vector<std::uint8_t>> scenario_cdr_;
  std::map<std::string, msg::Diagnostics> diagnostics_;
  std::thread thread_;
};

// Readers, keep-last: a serve that falls behind skips samples instead of queueing them. Commands
// are read best effort (no acknowledgments for N + M writers to handle); the world state reliably
// (best effort lost the run's end now and then, which the world says only a few times). The scenario is read from the
// start; every other topic only once a client wants it (add(); the world state for the scene too), and from then on:
// a serve nobody watches costs the run nothing but discovery (docs/architecture.md, "Its DDS side"). The listener
// copies the bytes to the server and the scene worker, and returns.
class Feed : public fdds::DataReaderListener {
 public:
  Feed(dds::Participant& participant, foxglove::Server& server, SceneWorker& scene,
       const std::map<dds::TopicKind, std::uint32_t>& channels)
      : participant_(participant), server_(server), scene_(scene), channels_(channels) {
    add(dds::TopicKind::kScenario);
  }
  ~Feed() override {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [r, kind] : kinds_) r->set_listener(nullptr);
  }
  void add(dds::TopicKind kind) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [r, k] : kinds_) {
        if (k == kind) return;
      }
    }
    const bool keyed = dds::perAgent(kind);
    fdds::DataReader* r = participant_.createReader(
        kind, keyed ? std::vector<std::string>{dds::kAnyAgentPartition} : std::vector<std::string>{}, keyed ? 256 : 1,
        false, kind == dds::TopicKind::kWorldState ? dds::Reliability::kReliable : dds::Reliability::kBestEffort);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      kinds_[r] = kind;
    }
    r->set_listener(this);  // after kinds_ knows it
  }
  void on_data_available(fdds::DataReader* reader) override {
    dds::TopicKind kind;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      kind = kinds_.at(reader);
    }
    std::vector<RawSample> samples;
    takeRaw(reader, kind, samples);
    for (const RawSample& s : samples) {
      server_.publish(channels_.at(kind), s.receive_ns, s.cdr.data(), s.cdr.size(), s.instance);
      if (kind == dds::TopicKind::kScenario) scene_.scenario(s.cdr);
      if (kind == dds::TopicKind::kDiagnostics) scene_.diagnostics(s.cdr);
    }
    if (kind == dds::TopicKind::kWorldState && !samples.empty()) {
      scene_.state(samples.back());
      std::lock_guard<std::mutex> lock(latency_mutex_);
      for (const RawSample& s : samples) {
        if (latency_us_.size() < kLatencySamples && s.receive_ns >= s.publish_ns) {
          latency_us_.push_back(static_cast<double>(s.receive_ns - s.publish_ns) * 1e-3);
        }
      }
    }
    received_ += samples.size();
  }
  std::uint64_t received() const { return received_; }
  // The world states' DDS leg: serve's receive time minus the world's source timestamp.
  std::string latencyLine() {
    std::lock_guard<std::mutex> lock(latency_mutex_);
    if (latency_us_.empty()) return "no world states";
    std::vector<double> v = latency_us_;
    std::sort(v.begin(), v.end());
    const auto at = [&](double q) {
      return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
    };
    char line[160];
    std::snprintf(line, sizeof line,
                  "world state DDS latency (receive - source time) over %zu: median %.0f us, p90 %.0f us, p99 %.0f us",
                  v.size(), at(0.5), at(0.9), at(0.99));
    return line;
  }

 private:
  dds::Participant& participant_;
  foxglove::Server& server_;
  SceneWorker& scene_;
  std::map<dds::TopicKind, std::uint32_t> channels_;
  std::mutex mutex_;  // kinds_: readers are added while others are heard from
  std::map<fdds::DataReader*, dds::TopicKind> kinds_;
  std::atomic<std::uint64_t> received_{0};
  static constexpr std::size_t kLatencySamples = 1 << 21;
  std::mutex latency_mutex_;
  std::vector<double> latency_us_;
};

}  // namespace

int serve(const ParticipantFactory& make_participant, const ServeOptions& options) {
  std::unique_ptr<foxglove::Server> server;
  try {
    server = std::make_unique<foxglove::Server>(
        foxglove::ServerOptions{options.address, options.port, "herd_logger", viewerPage(), options.max_rate});
  } catch (const std::exception& e) {
    std::cerr << "herd_logger: " << e.what() << "\n";
    return 2;
  }
  std::map<dds::TopicKind, std::uint32_t> channels;
  for (const TopicInfo& t : topics()) {
    const bool latched = t.kind == dds::TopicKind::kScenario || t.kind == dds::TopicKind::kWorldState;
    channels[t.kind] = server->addChannel({t.topic, "cdr", t.type_name, idlText(), "omgidl", latched});
  }
  const std::uint32_t scene_channel =
      server->addChannel({kSceneTopic, "json", kSceneSchemaName, sceneUpdateJsonSchema(), "jsonschema", true});
  const std::string host = options.address == "0.0.0.0" || options.address == "::" ? "HOST" : options.address;
  std::cerr << "herd_logger: serving on ws://" << host << ":" << server->port() << "/ (Foxglove) and http://" << host
            << ":" << server->port() << "/ (viewer)" << std::endl;
  {
    SceneWorker scene(*server, scene_channel);
    // Declared in this order so that the feed goes before its participant, the participant before
    // the listener it reports to.
    std::unique_ptr<dds::HandshakeWatch> watch;
    std::unique_ptr<dds::Participant> participant;
    std::unique_ptr<Feed> feed;
    const auto join = [&] {
      if (options.renew_after > 0) watch = std::make_unique<dds::HandshakeWatch>(options.id_of);
      participant = make_participant(watch.get());
      feed = std::make_unique<Feed>(*participant, *server, scene, channels);
    };
    join();
    std::uint64_t received_before = 0;
    core::ParticipantRenewal renewal({options.renew_after, -1});
    const auto renew_after =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.renew_after));
    const auto start = Clock::now();
    while (!agents::stopFlag() &&
           (options.duration <= 0 || std::chrono::duration<double>(Clock::now() - start).count() < options.duration)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (server->hasSubscribers(channels[dds::TopicKind::kWorldState]) || server->hasSubscribers(scene_channel)) {
        feed->add(dds::TopicKind::kWorldState);
      }
      if (server->hasSubscribers(channels[dds::TopicKind::kCommand])) feed->add(dds::TopicKind::kCommand);
      // The scene draws each defender's goal from the diagnostics.
      if (server->hasSubscribers(channels[dds::TopicKind::kDiagnostics]) || server->hasSubscribers(scene_channel)) {
        feed->add(dds::TopicKind::kDiagnostics);
      }
      if (!watch) continue;
      const std::optional<std::string> why = renewal.check(watch->unauthenticatedFor(renew_after));
      if (!why) continue;
      std::cerr << "herd_logger: " << *why << std::endl;
      received_before += feed->received();
      feed.reset();
      participant.reset();
      join();
    }
    const foxglove::ServerStats s = server->stats();
    std::cout << "herd_logger: served " << s.clients_total << " clients (" << s.clients_now << " connected), "
              << received_before + feed->received() << " samples received, " << s.messages_sent << " messages sent, "
              << s.messages_dropped << " dropped for slow clients, " << s.messages_skipped
              << " left out by --max-rate, " << s.publishes_dropped << " dropped behind, " << s.status_sent
              << " status answers, " << s.http_requests << " HTTP requests, " << renewal.renewals()
              << " participant renewals" << std::endl;
    std::cout << "herd_logger: " << feed->latencyLine() << std::endl;
  }
  return 0;
}

}  // namespace herding::logger
