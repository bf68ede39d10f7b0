#include "common/sim/sensing.h"

#include <algorithm>
#include <cmath>

#include "common/math/split_mix.h"

namespace herding::core {

namespace {
// Keys of the draws: a stream per (seed, agent, step), one key per purpose.
constexpr std::uint64_t kLossKey = 0x6C6F7373ull;     // "loss"
constexpr std::uint64_t kNoiseKey = 0x6E6F697365ull;  // "noise"

std::uint64_t streamOf(const SensingSpec& spec, std::size_t slot, std::int64_t step, std::uint64_t purpose) {
  std::uint64_t x = splitMix64(spec.seed ^ purpose);
  x = splitMix64(x ^ static_cast<std::uint64_t>(slot));
  return splitMix64(x ^ static_cast<std::uint64_t>(step));
}

// A uniform draw in (0, 1) from the stream's next value.
double uniform(std::uint64_t& stream) {
  stream = splitMix64(stream);
  return (static_cast<double>(stream >> 11) + 0.5) * 0x1.0p-53;
}
}  // namespace

SensedWorld::SensedWorld(const SensingSpec& spec, std::size_t self_slot, double dt)
    : spec_(spec), self_(self_slot), dt_(dt) {}

bool SensedWorld::lost(const SensingSpec& spec, std::size_t slot, std::int64_t step) {
  if (step <= 0 || spec.state_loss <= 0.0) return false;
  std::uint64_t stream = streamOf(spec, slot, step, kLossKey);
  return uniform(stream) < spec.state_loss;
}

void SensedWorld::takeSnapshot(const WorldState& sent) {
  snapshot_ = sent;
  have_snapshot_ = true;
  if (spec_.position_sigma <= 0.0) return;
  // Box-Muller, two normals per agent, in slot order.
  std::uint64_t stream = streamOf(spec_, self_, sent.step, kNoiseKey);
  for (std::size_t slot = 0; slot < snapshot_.slotCount(); ++slot) {
    const double radius = spec_.position_sigma * std::sqrt(-2.0 * std::log(uniform(stream)));
    const double angle = 2.0 * kPi * uniform(stream);
    if (slot == self_) continue;
    snapshot_.agent(slot).position += radius * Vec2(std::cos(angle), std::sin(angle));
  }
}

void SensedWorld::estimate(std::int64_t now, bool arrived) {
  if (arrived) {
    if (!have_view_) {
      filtered_ = snapshot_;
      arrivals_ = 1;
    } else {
      // A state's velocity is the step's displacement (AgentState::velocity): the prediction
      // from the last arrival is exact but for lost states, and the blend removes only noise.
      // The running mean of the arrivals at first, then the fixed gain.
      ++arrivals_;
      const double gain = spec_.position_sigma > 0.0 ? std::max(kNoiseGain, 1.0 / static_cast<double>(arrivals_)) : 1.0;
      const double since = static_cast<double>(snapshot_.step - filtered_.step) * dt_;
      for (std::size_t slot = 0; slot < filtered_.slotCount(); ++slot) {
        const AgentState& heard = snapshot_.agent(slot);
        AgentState& f = filtered_.agent(slot);
        const Vec2 predicted = f.position + since * heard.velocity;
        f.position = predicted + gain * (heard.position - predicted);
        f.velocity = heard.velocity;
        f.heading = heard.heading;
        f.alive = heard.alive;
      }
      filtered_.step = snapshot_.step;
    }
  }
  // Carried forward from the newest arrival to now.
  if (!have_view_) view_ = filtered_;
  have_view_ = true;
  const double age = static_cast<double>(now - filtered_.step) * dt_;
  for (std::size_t slot = 0; slot < view_.slotCount(); ++slot) {
    const AgentState& f = filtered_.agent(slot);
    AgentState& e = view_.agent(slot);
    e = f;
    e.position += age * f.velocity;
  }
  view_.step = now;
}

const WorldState& SensedWorld::view(const WorldState& truth) {
  // The truth of each of the last delay_steps + 1 steps fed, in its ring slot (assignment keeps
  // the slot's buffers: nothing is allocated from step to step).
  const std::size_t size = static_cast<std::size_t>(spec_.delay_steps) + 1;
  if (ring_.empty()) {
    ring_.resize(size);
    for (WorldState& s : ring_) s.step = -1;  // empty
  }
  WorldState& slot = ring_[static_cast<std::size_t>(truth.step) % size];
  if (slot.step != truth.step) slot = truth;
  // The state sent delay_steps ago; should this agent have missed it, the newest before it, else
  // the oldest kept.
  const std::int64_t wanted = truth.step - spec_.delay_steps;
  const WorldState* sent = nullptr;
  const WorldState* oldest = nullptr;
  for (const WorldState& s : ring_) {
    if (s.step < 0) continue;
    if (s.step <= wanted && (!sent || s.step > sent->step)) sent = &s;
    if (!oldest || s.step < oldest->step) oldest = &s;
  }
  if (!sent) sent = oldest;
  const bool arrived = !have_snapshot_ || (sent->step > snapshot_.step && !lost(spec_, self_, sent->step));
  if (arrived) takeSnapshot(*sent);
  if (!have_view_ || truth.step > view_.step || arrived) estimate(truth.step, arrived);
  WorldState& out = view_;
  out.time = truth.time;
  // Its own state is the truth.
  if (self_ < truth.slotCount()) out.agent(self_) = truth.agent(self_);
  return out;
}

}  // namespace herding::core
