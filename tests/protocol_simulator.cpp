#include "tests/protocol_simulator.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <queue>
#include <random>
#include <set>
#include <sstream>

#include "common/herding/arc_formation.h"
#include "common/io/run_output.h"
#include "common/io/scenario_loader.h"
#include "common/protocol/agent_protocol.h"
#include "common/protocol/outbox.h"

namespace herding::testing {

using namespace herding::core;

core::Scenario loadShippedScenario(const std::string& name) {
  return loadScenarioFile(std::string(HERDING_SOURCE_DIR) + "/scenarios/" + name);
}

std::string formatMillis(double v) { return formatDouble(std::round(v * 1000.0) / 1000.0); }

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr std::size_t kStateHistory = 64;    // herd_world's world-state writer keeps this many
constexpr double kParticipantLease = 20.0;   // Fast DDS's default: a killed process stays matched this long
constexpr std::uint64_t kGhostRun = 0x6a05;  // the run id of the earlier run's samples

struct Payload;

// One simulated process: the world or an agent.
struct Node {
  bool is_world = false;
  std::string id;
  std::unique_ptr<WorldProtocol> world;
  std::unique_ptr<AgentProtocol> agent;
  int world_index = 0;  // worlds: 0 the first, 1 the one started after it, 2 the first's standby
  int record = -1;      // agents: index into SimResult::processes
  bool running = false;
  std::optional<double> killed;
  double paused_until = 0.0;
  double deaf_until = 0.0;  // deliveries wait until then; ticks go on
  double held_until = 0.0;  // the deaf spell the held deliveries belong to
  int held = 0;             // how many it held so far
  std::uint64_t tick_generation = 0;
  double scheduled_tick = kInfinity;
  std::uint64_t epoch = 0;  // a fresh participant drops what was sent to the old one
  double started = 0.0;
  std::int64_t computed_seen = 0;
  std::set<int> saw_finished_from;  // worlds whose FINISHED reached this agent
  // Worlds: the state writer's outbox (the node's writer thread) and until when its writes block.
  Outbox<WorldStateMessage> state_out;
  double write_blocked_until = 0.0;
  bool resume_scheduled = false;
  double reads_states_from = 0.0;                     // a standby's state reader matched then (plan.standby_late_match)
  std::shared_ptr<const Payload> last_primary_state;  // a standby's: the first world's newest it heard
  bool took_over = false;                             // a standby's: it became the primary
  std::uint64_t writer_guid = 0;                      // worlds: their state writer's, which breaks a tie of two writers
};

struct Payload {
  std::optional<CommandMessage> command;
  std::optional<WorldStateMessage> state;
  std::optional<ScenarioAnnouncement> scenario;
  int from_world = -1;  // the sending world's node, for states
  int from_node = -1;   // the sender (a world or an agent), for the order of reliable links
};

enum class EventType {
  kDeliver,
  kTick,
  kStartWorld,
  kStartAgent,
  kGhost,
  kWriterResumes,
  kRecord,
  kStateReaderMatches
};

struct Event {
  double time = 0.0;
  std::uint64_t seq = 0;
  EventType type = EventType::kTick;
  int node = -1;
  std::uint64_t tag = 0;  // ticks: the generation; deliveries: the receiver's epoch
  std::shared_ptr<const Payload> payload;
  std::string id;  // kStartAgent: which agent
  bool claimant = false;
  bool repaired = false;  // kRecord: arrives only if its writer still lives (a repair)
  bool operator>(const Event& o) const { return time != o.time ? time > o.time : seq > o.seq; }
};

class Simulation {
 public:
  Simulation(const SimPlan& plan, std::uint64_t seed)
      : plan_(plan), rng_(seed), recorder_rng_(seed ^ 0x7265636f7264ULL) {}

  SimResult run() {
    const double spread = plan_.start_spread;
    push(uniform(0.0, spread), EventType::kStartWorld, -1);
    if (plan_.standby) {
      Event e = make(uniform(0.0, spread), EventType::kStartWorld, -1);
      e.id = "standby";
      events_.push(e);
    }
    for (std::size_t slot = 0; slot < plan_.scenario.agentCount(); ++slot) {
      Event e = make(uniform(0.0, spread), EventType::kStartAgent, -1);
      e.id = slotId(slot, plan_.scenario);
      events_.push(e);
    }
    const double limit = 900.0 + static_cast<double>(plan_.scenario.stepCount()) * 0.2;
    std::uint64_t handled = 0;
    while (!events_.empty()) {
      Event e = events_.top();
      events_.pop();
      if (e.time > limit || ++handled > 400000000ULL) {
        result_.hung = true;
        break;
      }
      now_ = e.time;
      handle(e);
    }
    for (const Node& n : nodes_) {
      if (n.running) result_.hung = true;
    }
    if (result_.ended_by.empty()) result_.trajectory = trajectories_[0];
    result_.end_time = now_;
    return std::move(result_);
  }

 private:
  // ---- randomness and events ----
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  bool chance(double p) { return p > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }
  std::uint64_t nonce() {
    std::uint64_t v = 0;
    while (v == 0 || v == kGhostRun) v = rng_();
    return v;
  }

  Event make(double time, EventType type, int node) {
    Event e;
    e.time = time;
    e.seq = next_seq_++;
    e.type = type;
    e.node = node;
    return e;
  }
  void push(double time, EventType type, int node) { events_.push(make(time, type, node)); }

  // Sends one sample with the plan's faults. `reliable`: lost samples are repaired (later).
  void transmit(int to, const std::shared_ptr<const Payload>& payload, bool reliable, bool may_duplicate = true) {
    const LinkFaults& f = plan_.faults;
    const int copies = may_duplicate && chance(f.duplicate) ? 2 : 1;
    for (int c = 0; c < copies; ++c) {
      double delay = uniform(f.delay_min, f.delay_max);
      if (chance(f.spike)) delay += uniform(0.0, f.spike_delay);
      if (chance(f.loss)) {
        if (!(reliable || f.repair)) continue;
        delay += uniform(0.001, std::max(0.002, f.repair_delay));
      }
      double at = now_ + delay;
      // A reliable reader gets a writer's samples in order (a lost one is repaired first).
      if (reliable || f.repair) {
        double& last = fifo_[{payload->from_world >= 0 ? payload->from_world : payload->from_node, to}];
        at = std::max(at, last + 1e-7);
        last = at;
      }
      Event e = make(at, EventType::kDeliver, to);
      e.tag = nodes_[static_cast<std::size_t>(to)].epoch;
      e.payload = payload;
      events_.push(std::move(e));
    }
  }

  // ---- processes ----
  int addWorld(int index) {
    Node n;
    n.is_world = true;
    n.id = index == 0 ? "world" : index == 1 ? "world2" : "standby";
    n.world_index = index;
    const std::uint64_t run_id = nonce();
    // As arbitrary as a Fast DDS GUID is to the worlds' order (from the seed, drawing nothing more).
    n.writer_guid = run_id * 0x9E3779B97F4A7C15ULL;
    std::function<void(const WorldState&)> on_state;
    if (index != 1) on_state = [this, index](const WorldState& s) { trajectories_[index].push_back(s); };
    WorldProtocolConfig config = plan_.world;
    config.standby = index == 2;
    n.world = std::make_unique<WorldProtocol>(plan_.scenario, config, run_id, std::move(on_state));
    n.running = true;
    n.started = now_;
    nodes_.push_back(std::move(n));
    const int node = static_cast<int>(nodes_.size()) - 1;
    world_nodes_.push_back(node);
    nodes_[static_cast<std::size_t>(node)].world->start(now_);
    if (index == 2) {
      nodes_[static_cast<std::size_t>(node)].reads_states_from = now_ + plan_.standby_late_match;
      catchUp(node);  // a standby gets the primary's scenario and state as agents do
      if (plan_.standby_late_match > 0.0) push(now_ + plan_.standby_late_match, EventType::kStateReaderMatches, node);
    }
    afterEvent(node);
    return node;
  }

  int addAgent(const std::string& id, bool claimant) {
    Node n;
    n.id = id;
    AgentProtocolConfig config;
    config.id = id;
    config.owner = nonce();
    config.world_timeout = plan_.world_timeout;
    config.wait_for_world = plan_.wait_for_world;
    config.where = "on the simulated domain";
    config.allowances = plan_.world.allowances;
    if (plan_.stuck_handshake) config.renew_after = config.allowances.join_renewal_after;  // secured
    n.agent = std::make_unique<AgentProtocol>(config);
    n.running = true;
    n.started = now_;
    ProcessRecord record;
    record.id = id;
    record.claimant = claimant;
    record.started = now_;
    for (const ProcessRecord& r : result_.processes) record.instance += r.id == id;
    result_.processes.push_back(record);
    n.record = static_cast<int>(result_.processes.size()) - 1;
    nodes_.push_back(std::move(n));
    const int node = static_cast<int>(nodes_.size()) - 1;
    nodes_[static_cast<std::size_t>(node)].agent->start(now_);
    catchUp(node);
    afterEvent(node);
    return node;
  }

  // Transient-local topics: a new participant gets each (other) world's scenario and latest state.
  void catchUp(int agent) {
    for (int w : world_nodes_) {
      const Node& world = nodes_[static_cast<std::size_t>(w)];
      if (w == agent || !world.running || !latest_scenario_.count(w)) continue;
      auto scenario = std::make_shared<Payload>();
      scenario->scenario = latest_scenario_[w];
      scenario->from_world = w;
      const double at = now_ + plan_.discovery_delay * uniform(0.5, 1.5);
      Event e = make(at, EventType::kDeliver, agent);
      e.tag = nodes_[static_cast<std::size_t>(agent)].epoch;
      e.payload = scenario;
      events_.push(e);
      if (nodes_[static_cast<std::size_t>(agent)].is_world) {
        if (nodes_[static_cast<std::size_t>(agent)].reads_states_from <= now_) deliverHistory(agent, at, w);
      } else if (latest_state_.count(w)) {
        Event s = make(at + 0.0001, EventType::kDeliver, agent);
        s.tag = e.tag;
        s.payload = latest_state_[w];
        events_.push(s);
      }
    }
  }

  // The world's writer thread: everything its outbox holds goes out at once, unless its writes
  // block (then at the end of the stall, in a burst, with what the outbox replaced meanwhile gone).
  void writeStates(int node) {
    Node& n = nodes_[static_cast<std::size_t>(node)];
    if (n.write_blocked_until > now_) {
      if (!n.resume_scheduled) {
        n.resume_scheduled = true;
        push(n.write_blocked_until, EventType::kWriterResumes, node);
      }
      return;
    }
    while (std::optional<WorldStateMessage> message = n.state_out.take()) {
      auto payload = std::make_shared<Payload>();
      payload->state = std::move(*message);
      payload->from_world = node;
      latest_state_[node] = payload;
      history_[node].push_back(payload);
      if (history_[node].size() > kStateHistory) history_[node].pop_front();
      noteStatePublished(nodes_[static_cast<std::size_t>(node)], *payload->state);
      record(node, payload);
      for (std::size_t i = 0; i < nodes_.size(); ++i) {
        if (!nodes_[i].running || static_cast<int>(i) == node) continue;
        if (isAgent(nodes_[i]))
          transmit(static_cast<int>(i), payload, false);
        else if (worldsReach(node, static_cast<int>(i)))
          transmit(static_cast<int>(i), payload, true);
      }
      if (nodes_[static_cast<std::size_t>(node)].world_index != 1 && payload->state->phase == RunPhase::kRunning) {
        onWorldStep(payload->state->step);
      }
      if (nodes_[static_cast<std::size_t>(node)].killed) return;  // by a fault this state triggered
    }
  }

  // A recorder of the first world's run (herd_logger record): a reliable reader whose lost samples
  // are repaired only by a writer that was not killed first.
  void record(int world, const std::shared_ptr<const Payload>& payload) {
    const Node& n = nodes_[static_cast<std::size_t>(world)];
    if (n.world_index == 1 || payload->state->phase != RunPhase::kRunning) return;
    // Its own generator: the recorder changes nothing of what the seed does to the processes.
    const LinkFaults& f = plan_.faults;
    const auto u = [this](double a, double b) { return std::uniform_real_distribution<double>(a, b)(recorder_rng_); };
    Event e = make(now_ + u(f.delay_min, f.delay_max), EventType::kRecord, world);
    if (u(0.0, 1.0) < std::max(f.loss, 0.02)) {  // a recorder under load drops some samples at least
      e.repaired = true;
      e.time += u(0.001, std::max(0.002, f.repair_delay));
    }
    e.payload = payload;
    events_.push(e);
  }

  // A world's state reader keeps all: when it matches it gets each other world's history
  // (kStateHistory states), then what the writer sends after, in order. `only`: one writer.
  void deliverHistory(int reader, double at, int only = -1) {
    for (int w : world_nodes_) {
      if (w == reader || (only >= 0 && w != only) || !nodes_[static_cast<std::size_t>(w)].running) continue;
      double t = at;
      for (const auto& state : history_[w]) {
        t += 0.0001;
        Event s = make(t, EventType::kDeliver, reader);
        s.tag = nodes_[static_cast<std::size_t>(reader)].epoch;
        s.payload = state;
        events_.push(s);
      }
      fifo_[{w, reader}] = t;
    }
  }

  bool isAgent(const Node& n) const { return !n.is_world; }
  int firstWorld() const {
    for (int w : world_nodes_) {
      if (nodes_[static_cast<std::size_t>(w)].world_index == 0) return w;
    }
    return world_nodes_.front();
  }

  WorldLinkStatus linkStatus(int world) const {
    WorldLinkStatus link;
    int matched = 0, finished = 0;
    for (const Node& n : nodes_) {
      if (!isAgent(n)) continue;
      if (n.running || (n.killed && now_ - *n.killed < kParticipantLease)) {
        ++matched;
        finished += n.saw_finished_from.count(world) ? 1 : 0;
      }
    }
    // The standby's state reader, once matched (--wait-readers counts it, as herd_launch's does).
    int standby_readers = 0;
    for (const Node& n : nodes_) {
      if (n.is_world && n.world_index == 2 && n.running && n.reads_states_from <= now_ &&
          &n != &nodes_[static_cast<std::size_t>(world)]) {
        ++standby_readers;
      }
    }
    link.state_readers = matched + standby_readers;
    link.reading_states = nodes_[static_cast<std::size_t>(world)].reads_states_from <= now_;
    link.command_writers = 0;
    for (const Node& n : nodes_) {
      if (isAgent(n) && (n.running || (n.killed && now_ - *n.killed < kParticipantLease))) ++link.command_writers;
    }
    // Best-effort readers do not acknowledge; reliable ones do once the end reached them.
    link.end_acknowledged = !plan_.faults.repair || finished == matched;
    return link;
  }

  void stop(Node& n) {
    n.running = false;
    n.tick_generation++;
  }

  // ---- event handling ----
  void handle(const Event& e) {
    if (e.type == EventType::kStartWorld) {
      addWorld(e.id == "standby" ? 2 : first_world_started_ ? 1 : 0);
      if (e.id != "standby") first_world_started_ = true;
      return;
    }
    if (e.type == EventType::kStartAgent) {
      addAgent(e.id, e.claimant);
      return;
    }
    if (e.type == EventType::kGhost) {
      ghost();
      return;
    }
    if (e.type == EventType::kRecord) {
      const Node& writer = nodes_[static_cast<std::size_t>(e.node)];
      // A world that ends the run waits for its reliable readers' acknowledgments: only a killed
      // one leaves a repair undone.
      if (!e.repaired || !writer.killed) result_.recorded_steps.insert(e.payload->state->step);
      return;
    }
    if (e.type == EventType::kStateReaderMatches) {
      if (nodes_[static_cast<std::size_t>(e.node)].running) deliverHistory(e.node, now_);
      return;
    }
    if (e.type == EventType::kWriterResumes) {
      Node& world = nodes_[static_cast<std::size_t>(e.node)];
      world.resume_scheduled = false;
      if (!world.killed) writeStates(e.node);
      if (world.running) afterEvent(e.node);
      return;
    }
    handleAtNode(e);
  }

  // A tick or a delivery at its node: it waits while the node is deaf (deliveries) or paused; then the node
  // acts on what it took.
  void handleAtNode(const Event& e) {
    Node& n = nodes_[static_cast<std::size_t>(e.node)];
    if (!n.running) return;
    if (e.type == EventType::kDeliver && n.deaf_until > now_) {
      holdUntilHearing(e, n);
      return;
    }
    if (n.paused_until > now_) {
      postponeUntilRunning(e, n);
      return;
    }
    const bool taken = e.type == EventType::kTick ? fireTick(e, n) : deliver(e, n);
    if (taken) afterEvent(e.node);
  }

  // A delivery to a deaf node comes once it hears again, after those held before it.
  void holdUntilHearing(const Event& e, Node& n) {
    // What waited comes in one after another (1 ms apart, in order), not all at one instant:
    // the node's timers may fire in the middle of it.
    Event later = e;
    n.held = n.held_until == n.deaf_until ? n.held + 1 : 0;
    n.held_until = n.deaf_until;
    later.time = n.deaf_until + 0.001 * n.held;
    later.seq = next_seq_++;
    events_.push(later);
  }

  // What reaches a paused node waits until it runs again; its timer goes first (the harsher order:
  // everyone's samples look late).
  void postponeUntilRunning(const Event& e, const Node& n) {
    Event later = e;
    later.time = n.paused_until + (e.type == EventType::kTick ? 0.0 : 1e-6);
    later.seq = next_seq_++;
    events_.push(later);
  }

  // The node's timer fires; false for a tick a later schedule replaced.
  bool fireTick(const Event& e, Node& n) {
    if (e.tag != n.tick_generation) return false;
    n.scheduled_tick = kInfinity;
    if (n.is_world)
      n.world->onTick(now_, linkStatus(e.node));
    else
      n.agent->onTick(now_, agentLinkStatus(e.node));
    return true;
  }

  // A sample reaches the node's process; false if the process never takes it.
  bool deliver(const Event& e, Node& n) {
    if (e.tag != n.epoch) return false;  // sent to a participant this process has since replaced
    const Payload& p = *e.payload;
    if (handshakeStuck(p.from_world >= 0 ? p.from_world : p.from_node, e.node)) return false;
    if (n.is_world) return deliverToWorld(e, n);
    deliverToAgent(n, p);
    return true;
  }

  // A sample reaches a world; false for a state that comes before its state reader matched.
  bool deliverToWorld(const Event& e, Node& n) {
    const Payload& p = *e.payload;
    if (p.state && n.reads_states_from > now_) return false;  // its state reader has not matched yet
    if (p.state) {
      if (n.world_index == 2 && p.from_world == firstWorld()) n.last_primary_state = e.payload;
      // herd_world's rule: the writer with the greater GUID wins a tie.
      const bool outranks = nodes_[static_cast<std::size_t>(p.from_world)].writer_guid > n.writer_guid;
      n.world->onWorldState(*p.state, outranks, now_);
    }
    if (p.scenario) n.world->onScenario(*p.scenario, now_);
    if (p.command) {
      n.world->onCommand(*p.command, CommandOrigin::kOwnPartition, now_);
      const auto slot = agentSlot(p.command->agent_id, plan_.scenario);
      if (n.world_index != 1 && slot && p.command->run_id == n.world->runId() &&
          p.command->owner == n.world->ownerOf(*slot)) {
        last_heard_[e.node][p.command->agent_id] = now_;
      }
    }
    return true;
  }

  // A sample reaches an agent.
  void deliverToAgent(Node& n, const Payload& p) const {
    if (p.scenario) n.agent->onScenario(*p.scenario, now_);
    if (p.state) {
      if (p.state->phase == RunPhase::kFinished && p.from_world >= 0) n.saw_finished_from.insert(p.from_world);
      n.agent->onWorldState(*p.state, now_);
    }
  }

  void afterEvent(int node) {
    Node& n = nodes_[static_cast<std::size_t>(node)];
    if (n.is_world)
      worldActions(node);
    else
      agentActions(node);
    Node& again = nodes_[static_cast<std::size_t>(node)];
    if (!again.running) return;
    double next = again.is_world ? again.world->nextTick() : again.agent->nextTick();
    if (!std::isfinite(next)) return;
    next = std::max(next, now_ + 1e-6);
    if (next == again.scheduled_tick) return;
    again.scheduled_tick = next;
    Event t = make(next, EventType::kTick, node);
    t.tag = ++again.tick_generation;
    events_.push(t);
  }

  void worldActions(int node) {
    Node& n = nodes_[static_cast<std::size_t>(node)];
    for (std::vector<WorldAction> batch = n.world->takeActions(); !batch.empty() && n.running;
         batch = n.world->takeActions()) {
      for (WorldAction& action : batch) {
        if (!n.running) break;  // killed by a fault this batch triggered
        if (auto* a = std::get_if<world_action::PublishScenario>(&action)) {
          latest_scenario_[node] = a->message;
          auto payload = std::make_shared<Payload>();
          payload->scenario = a->message;
          payload->from_world = node;
          for (std::size_t i = 0; i < nodes_.size(); ++i) {
            if (!nodes_[i].running || static_cast<int>(i) == node) continue;
            if (isAgent(nodes_[i]) || worldsReach(node, static_cast<int>(i)))
              transmit(static_cast<int>(i), payload, true);
          }
        } else if (auto* s = std::get_if<world_action::PublishState>(&action)) {
          // To the writer thread, as herd_world does; it takes its turn after the batch.
          n.state_out.post(std::move(s->message), s->delivery);
        } else if (auto* l = std::get_if<world_action::Log>(&action)) {
          worldLog(n, l->text);
          if (plan_.stuck_handshake && n.world_index == 0 && l->text == *plan_.stuck_handshake + " joined")
            noteStuckAgentJoined(n);
        } else if (auto* j = std::get_if<world_action::JoinTimedOut>(&action)) {
          worldLog(n, j->text);
        } else if (auto* c = std::get_if<world_action::CommandsTimedOut>(&action)) {
          worldLog(n, c->text);
        } else if (auto* r = std::get_if<world_action::RunEnded>(&action)) {
          worldLog(n, r->line);
          if (n.world_index != 1) {
            result_.summary = r->summary;
            result_.run_ended_time = now_;
            result_.ended_by = n.id;
            result_.trajectory = trajectories_[n.world_index];
          } else {
            result_.second_summary = r->summary;
          }
        } else if (std::get_if<world_action::FollowedToTheEnd>(&action)) {
          worldLog(n, "(followed the run to its end)");
        } else if (auto* x = std::get_if<world_action::Exit>(&action)) {
          result_.world_exits[n.id] = x->code;
          if (n.world_index == 1) {
            result_.second_world_exit = x->code;
            result_.second_world_exit_time = now_;
          } else if (result_.ended_by.empty() || result_.ended_by == n.id) {
            result_.world_exit = x->code;
            result_.world_exit_time = now_;
          }
          stop(n);
        }
      }
      // Its writer writes what is left before the process ends (herd_world does); a killed one not.
      if (!nodes_[static_cast<std::size_t>(node)].killed) writeStates(node);
    }
    if (n.world_index != 1 && n.world && n.world->role() == WorldRole::kPrimary) noteLosses(node);
    if (n.world_index == 2 && n.world && n.world->role() == WorldRole::kPrimary && !n.took_over) {
      n.took_over = true;
      sendLastPrimaryStateAgain(node);
    }
  }

  // plan.world_end->last_state_again_after: the dead primary's last state, once more, after the takeover.
  void sendLastPrimaryStateAgain(int node) {
    Node& n = nodes_[static_cast<std::size_t>(node)];
    if (!plan_.world_end || plan_.world_end->last_state_again_after <= 0.0 || !n.last_primary_state) return;
    if (!nodes_[static_cast<std::size_t>(firstWorld())].killed) return;
    Event e = make(now_ + plan_.world_end->last_state_again_after, EventType::kDeliver, node);
    e.tag = n.epoch;
    e.payload = n.last_primary_state;
    events_.push(std::move(e));
  }

  // Between the first world and the first participant of plan.stuck_handshake's agent.
  bool handshakeStuck(int a, int b) const {
    if (!plan_.stuck_handshake || a < 0 || b < 0) return false;
    const Node& x = nodes_[static_cast<std::size_t>(a)];
    const Node& y = nodes_[static_cast<std::size_t>(b)];
    const Node& world = x.is_world ? x : y;
    const Node& agent = x.is_world ? y : x;
    if (!world.is_world || world.world_index != 0 || agent.is_world || agent.id != *plan_.stuck_handshake) return false;
    return agent.epoch == 0 && result_.processes[static_cast<std::size_t>(agent.record)].instance == 0;
  }

  // What an agent's handshake watch says: how long the first world was discovered and not
  // authenticated, for the agent of plan.stuck_handshake; every other pair authenticates at once.
  AgentLinkStatus agentLinkStatus(int node) const {
    AgentLinkStatus link;
    if (!plan_.stuck_handshake || world_nodes_.empty()) return link;
    const int world = firstWorld();
    if (world < 0 || !handshakeStuck(world, node) || !nodes_[static_cast<std::size_t>(world)].running) return link;
    const double discovered =
        std::max(nodes_[static_cast<std::size_t>(node)].started, nodes_[static_cast<std::size_t>(world)].started) +
        plan_.discovery_delay;
    link.world_unauthenticated_for = std::max(0.0, now_ - discovered);
    return link;
  }

  // The primary and its standby reach each other, unless a partition keeps them apart.
  bool worldsReach(int a, int b) const {
    if (nodes_[static_cast<std::size_t>(a)].world_index == 1 || nodes_[static_cast<std::size_t>(b)].world_index == 1)
      return true;
    return !(partition_until_ > now_);
  }

  // No step published twice with different positions: what an agent computes from is the same.
  void noteStatePublished(const Node& world, const WorldStateMessage& m) {
    if (m.phase != RunPhase::kRunning || world.world_index == 1) return;
    std::vector<double> positions;
    for (const AgentStatus& a : m.agents) {
      positions.push_back(a.position.x());
      positions.push_back(a.position.y());
    }
    const std::size_t writer = world.world_index == 0 ? 0 : 1;
    last_running_write_[writer] = now_;
    if (last_running_write_[1 - writer] && now_ - *last_running_write_[1 - writer] <= 2.0 * kHeartbeatPeriod) {
      result_.both_writing_at = now_;
    }
    auto [it, fresh] = published_.emplace(m.step, std::make_pair(world.id, positions));
    if (!fresh && it->second.second != positions && result_.conflicting_states.size() < 5) {
      result_.conflicting_states.push_back("step " + std::to_string(m.step) + ": " + it->second.first + " / " +
                                           world.id);
    }
  }

  // The first join of plan.stuck_handshake's agent, from when its first participant and the
  // world discovered each other.
  void noteStuckAgentJoined(const Node& world) {
    if (result_.stuck_agent_join_delay) return;
    for (const Node& agent : nodes_) {
      if (agent.is_world || agent.id != *plan_.stuck_handshake) continue;
      if (result_.processes[static_cast<std::size_t>(agent.record)].instance != 0) continue;
      result_.stuck_agent_join_delay = now_ - (std::max(agent.started, world.started) + plan_.discovery_delay);
    }
  }

  void noteWorldsApartUntil(double until) {
    result_.worlds_reunited_at = std::max(result_.worlds_reunited_at.value_or(until), until);
  }

  void worldLog(const Node& n, const std::string& text) {
    result_.world_log.push_back({now_, (n.world_index == 0 ? "" : "[" + n.id + "] ") + text});
  }

  void noteLosses(int node) {
    const WorldState& s = nodes_[static_cast<std::size_t>(node)].world->state();
    for (std::size_t slot = 0; slot < s.slotCount(); ++slot) {
      const bool alive = s.agent(slot).alive;
      const std::string id = slotId(slot, plan_.scenario);
      if (!alive && !result_.lost_at.count(id)) {
        result_.lost_at[id] = now_;
        result_.silence_at_loss[id] = now_ - last_heard_[node][id];
      }
    }
  }

  void agentActions(int node) {
    Node& n = nodes_[static_cast<std::size_t>(node)];
    ProcessRecord& record = result_.processes[static_cast<std::size_t>(n.record)];
    const bool hostile = plan_.hostile && plan_.hostile->id == n.id && !record.claimant;
    for (AgentAction& action : n.agent->takeActions()) {
      if (auto* c = std::get_if<agent_action::SendCommand>(&action)) {
        auto payload = std::make_shared<Payload>();
        payload->command = c->message;
        payload->from_node = node;
        if (hostile && c->message.step >= 0) corrupt(*payload->command, node);
        for (int w : world_nodes_) {
          // A standby reads commands reliably whatever the plan's choice (herd_world --standby).
          if (nodes_[static_cast<std::size_t>(w)].running)
            transmit(w, payload, nodes_[static_cast<std::size_t>(w)].world_index == 2);
        }
      } else if (auto* d = std::get_if<agent_action::SendDiagnostics>(&action)) {
        if (!record.claimant) result_.diagnostics[n.id].push_back(d->message);
      } else if (auto* l = std::get_if<agent_action::Log>(&action)) {
        record.log.push_back(l->text);
      } else if (std::get_if<agent_action::Reconnect>(&action)) {
        ++n.epoch;
        catchUp(node);
      } else if (auto* x = std::get_if<agent_action::Exit>(&action)) {
        record.exited = now_;
        record.exit_code = x->code;
        stop(n);
      }
    }
    if (n.agent && n.agent->computedSteps() != n.computed_seen) {
      n.computed_seen = n.agent->computedSteps();
      record.computed.push_back({n.agent->runId(), n.agent->lastComputedStep()});
    }
  }

  // The hostile agent: NaN on every nan_every-th step, and once an answer to a step far ahead.
  void corrupt(CommandMessage& c, int node) {
    const Hostile& h = *plan_.hostile;
    if (c.step % h.nan_every == 0) {
      c.velocity = Vec2(std::numeric_limits<double>::quiet_NaN(), 0.0);
      if (nan_steps_.insert(c.step).second) result_.nan_steps.push_back(c.step);
      result_.nan_commands_sent = static_cast<std::int64_t>(nan_steps_.size());
    }
    if (c.step == h.future_at && !future_sent_) {
      future_sent_ = true;
      result_.future_commands_sent = 1;
      auto ahead = std::make_shared<Payload>();
      ahead->command = c;
      ahead->command->step = c.step + 1000;
      ahead->command->velocity = Vec2(1.0, 0.0);
      for (int w : world_nodes_) {
        if (nodes_[static_cast<std::size_t>(w)].running) transmit(w, ahead, true, false);
      }
    }
    (void)node;
  }

  // Samples of an earlier run, every 50 ms from the start: states to the agents, and commands to
  // the worlds from the very processes that hold the ids now (an agent that moved on to a new
  // world keeps its nonce), for the step under way.
  void ghost() {
    auto state = std::make_shared<Payload>();
    WorldStateMessage m;
    describeWorldState(plan_.scenario, initialState(plan_.scenario), kGhostRun, RunPhase::kRunning, -1, {}, m);
    m.step = static_cast<std::int64_t>(rng_() % 1000);
    for (AgentStatus& a : m.agents) a.position += Vec2(uniform(-5, 5), uniform(-5, 5));
    state->state = std::move(m);
    auto command = std::make_shared<Payload>();
    CommandMessage c;
    const std::size_t slot = rng_() % plan_.scenario.agentCount();
    c.agent_id = slotId(slot, plan_.scenario);
    c.run_id = kGhostRun;
    const Node& world = nodes_[static_cast<std::size_t>(firstWorld())];
    c.owner = world.world->ownerOf(slot);
    c.step = world.world->state().step;
    c.velocity = Vec2(uniform(-3, 3), uniform(-3, 3));
    command->command = std::move(c);
    bool anyone = false;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (!nodes_[i].running) continue;
      anyone = true;
      transmit(static_cast<int>(i), nodes_[i].is_world ? command : state, false);
    }
    if (anyone || now_ < 1.0) push(now_ + 0.05, EventType::kGhost, -1);
  }

  // Process faults that wait for a step of the first world.
  void onWorldStep(std::int64_t step) {
    if (step == 1 && plan_.ghost && !ghost_started_) {
      ghost_started_ = true;
      push(now_, EventType::kGhost, -1);
    }
    killAgentsDue(step);
    startClaimantsDue(step);
    pauseProcessesDue(step);
    if (plan_.kill_all_at && !kill_all_fired_ && step >= *plan_.kill_all_at) killEveryAgent();
    if (plan_.world_partition && !partition_fired_ && step >= plan_.world_partition->at_step) partitionWorlds();
    if (plan_.world_end && !world_end_fired_ && step >= plan_.world_end->at_step) endFirstWorld();
  }

  // kill -9 of an agent's process.
  void killAgent(Node& n) {
    n.killed = now_;
    result_.processes[static_cast<std::size_t>(n.record)].killed = now_;
    if (!result_.killed_at.count(n.id)) result_.killed_at[n.id] = now_;
    stop(n);
  }

  // The plan's kills due by `step`, once each: the holder's process of the id (no claimant), maybe restarted.
  void killAgentsDue(std::int64_t step) {
    for (std::size_t k = 0; k < plan_.kills.size(); ++k) {
      const AgentKill& kill = plan_.kills[k];
      if (fired_kills_.count(k) || step < kill.at_step) continue;
      fired_kills_.insert(k);
      for (Node& n : nodes_) {
        if (!isAgent(n) || !n.running || n.id != kill.id) continue;
        if (result_.processes[static_cast<std::size_t>(n.record)].claimant) continue;
        killAgent(n);
      }
      if (kill.restart_after) {
        Event e = make(now_ + *kill.restart_after, EventType::kStartAgent, -1);
        e.id = kill.id;
        events_.push(e);
      }
    }
  }

  // The plan's claimants due by `step` start, once each.
  void startClaimantsDue(std::int64_t step) {
    for (std::size_t k = 0; k < plan_.claimants.size(); ++k) {
      if (fired_claimants_.count(k) || step < plan_.claimants[k].at_step) continue;
      fired_claimants_.insert(k);
      Event e = make(now_, EventType::kStartAgent, -1);
      e.id = plan_.claimants[k].id;
      e.claimant = true;
      events_.push(e);
    }
  }

  // The plan's pauses due by `step`, once each: the process stops (or only its intake) for the pause's length.
  void pauseProcessesDue(std::int64_t step) {
    for (std::size_t k = 0; k < plan_.pauses.size(); ++k) {
      const Pause& p = plan_.pauses[k];
      if (fired_pauses_.count(k) || step < p.at_step) continue;
      fired_pauses_.insert(k);
      for (Node& n : nodes_) {
        if (!n.running || n.id != p.who || (n.is_world && n.world_index != 0)) continue;
        (p.intake_only ? n.deaf_until : n.paused_until) = now_ + p.length;
        if (n.is_world) noteWorldsApartUntil(now_ + p.length);  // deaf or stopped, it cannot hear the other
      }
    }
  }

  // kill -9 of every running agent process at once.
  void killEveryAgent() {
    kill_all_fired_ = true;
    for (Node& n : nodes_) {
      if (!isAgent(n) || !n.running) continue;
      killAgent(n);
    }
  }

  // The primary and its standby cannot reach each other for the partition's length.
  void partitionWorlds() {
    partition_fired_ = true;
    partition_until_ = now_ + plan_.world_partition->length;
    noteWorldsApartUntil(partition_until_);
  }

  // The first world's end: kill -9 (a standby maybe deaf or its writes blocked from then on) or SIGINT; maybe a
  // second world later.
  void endFirstWorld() {
    world_end_fired_ = true;
    Node& world = nodes_[static_cast<std::size_t>(firstWorld())];
    if (plan_.world_end->kill) {
      world.killed = now_;
      result_.killed_at["world"] = now_;
      stop(world);
      for (Node& n : nodes_) {
        if (n.running && n.is_world && n.world_index == 2 && plan_.world_end->standby_deaf > 0.0) {
          n.deaf_until = now_ + plan_.world_end->standby_deaf;
        }
        if (n.running && n.is_world && n.world_index == 2 && plan_.world_end->standby_write_stall > 0.0) {
          n.write_blocked_until = now_ + plan_.world_end->standby_write_stall;
        }
      }
    } else {
      world.world->onStop(now_);  // SIGINT: its actions are taken with this batch's
    }
    if (plan_.world_end->second_world_after) {
      push(now_ + *plan_.world_end->second_world_after, EventType::kStartWorld, -1);
    }
  }

  const SimPlan& plan_;
  std::mt19937_64 rng_;
  std::mt19937_64 recorder_rng_;
  std::priority_queue<Event, std::vector<Event>, std::greater<Event>> events_;
  std::uint64_t next_seq_ = 0;
  double now_ = 0.0;
  std::vector<Node> nodes_;
  std::vector<int> world_nodes_;
  std::map<std::pair<int, int>, double> fifo_;               // reliable links: the last delivery time
  std::map<int, std::map<std::string, double>> last_heard_;  // per world: its last sample of each holder
  std::map<int, ScenarioAnnouncement> latest_scenario_;
  std::map<int, std::shared_ptr<const Payload>> latest_state_;
  std::map<int, std::deque<std::shared_ptr<const Payload>>> history_;  // the world-state writer's
  SimResult result_;
  std::set<std::size_t> fired_kills_, fired_claimants_, fired_pauses_;
  bool world_end_fired_ = false;
  bool kill_all_fired_ = false;
  bool partition_fired_ = false;
  double partition_until_ = 0.0;
  std::optional<double> last_running_write_[2];  // the first world's, its standby's
  bool first_world_started_ = false;
  std::map<int, std::vector<WorldState>> trajectories_;                            // by world index
  std::map<std::int64_t, std::pair<std::string, std::vector<double>>> published_;  // step -> first publisher
  bool ghost_started_ = false;
  bool future_sent_ = false;
  std::set<std::int64_t> nan_steps_;
};

}  // namespace

SimResult simulate(const SimPlan& plan, std::uint64_t seed) { return Simulation(plan, seed).run(); }

}  // namespace herding::testing
