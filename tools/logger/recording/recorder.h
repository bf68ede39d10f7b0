#pragma once
// herd_logger record: the chosen topics of a run into an MCAP file, each sample as its CDR bytes,
// and a scene channel drawn from them (docs/architecture.md, "Recordings").
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "agents/dds/dds_entities.h"
#include "agents/dds/handshake_watch.h"
#include "agents/dds/roster.h"
#include "common/protocol/state_read_gate.h"
#include "tools/logger/mcap/mcap_file.h"
#include "tools/logger/recording/step_coverage.h"
#include "tools/logger/wire/taps.h"
#include "tools/logger/wire/wire_samples.h"

namespace herding::logger {

class SceneRecorder;

class Recorder {
 public:
  struct Options {
    int domain = 0;
    std::string path;
    std::vector<TopicInfo> topics;
    double duration = 0.0;  // s; 0: until the end of the run
  };
  // Opens the file: mcap::McapError if it cannot. The roster names the logger and its peers.
  Recorder(Options options, const dds::Roster& roster);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Records until the end of the run and the leaving of its writers, `stop()` or the duration,
  // then closes the file. Returns what was recorded, as one line for the user.
  std::string run(const std::function<bool()>& stop);

 private:
  using Clock = std::chrono::steady_clock;
  void onSamples(std::vector<RawSample>& samples);  // on the middleware's thread
  void noteScenario(const RawSample& s);            // under mutex_
  void join();
  // The world state is read once every agent's command writer is matched (core::StateReadGate).
  void readStatesWhenReady();
  void writeToFile(const std::vector<RawSample>& samples);
  std::string missingStates() const;  // a warning naming the run's missing states, or ""
  bool runOver(Clock::time_point start);

  Options options_;
  const dds::Roster& roster_;
  std::unique_ptr<mcap::Writer> writer_;
  std::map<dds::TopicKind, std::uint16_t> channel_;
  std::unique_ptr<SceneRecorder> scene_;  // with the scenario and the states only

  std::mutex mutex_;  // what the middleware's thread hands over: the members down to last_scenario_
  std::condition_variable wake_;
  std::vector<RawSample> pending_;
  std::uint64_t received_ = 0;
  std::optional<std::uint32_t> agent_count_;  // of the latest scenario recorded
  std::vector<std::uint8_t> last_scenario_;   // its CDR: a renewed participant gets it again
  std::atomic<bool> finished_{false};
  std::optional<Clock::time_point> finished_at_;

  bool defer_states_ = false;
  bool states_read_ = true;
  std::vector<TopicInfo> first_topics_;  // without the world state while it is deferred
  core::StateReadGate gate_;
  std::uint64_t covered_run_ = 0;  // the run whose steps coverage_ holds (the latest state's)
  StepCoverage coverage_;
  // In this order so that the taps go before their participant, the participant before the
  // listener it reports to. Secured, a watch on the handshakes tells a stuck one.
  std::unique_ptr<dds::HandshakeWatch> watch_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<Taps> taps_;
};

}  // namespace herding::logger
