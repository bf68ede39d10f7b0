#include "common/sim/agent_dynamics.h"

#include <algorithm>
#include <cmath>

#include "common/math/angles.h"

namespace herding::core {

namespace {
double bounded(double value, double bound, std::int64_t* count) {
  if (std::abs(value) <= bound) return value;
  if (count) ++*count;
  return std::copysign(bound, value);
}
}  // namespace

UnicycleInput unicycleTracking(double heading, const Vec2& desired, double max_speed, const DynamicsSpec& spec,
                               DynamicsClamps* clamps) {
  const double c = std::cos(heading), s = std::sin(heading);
  UnicycleInput input;
  input.speed = bounded(c * desired.x() + s * desired.y(), max_speed, clamps ? &clamps->speed : nullptr);
  input.turn_rate = bounded((-s * desired.x() + c * desired.y()) / spec.offset, spec.max_turn_rate,
                            clamps ? &clamps->turn_rate : nullptr);
  return input;
}

Vec2 integrateUnicycle(double& heading, const UnicycleInput& input, double dt) {
  const double half_turn = 0.5 * input.turn_rate * dt;
  // sin(x) / x, with its series where x is too small for the division.
  const double sinc = std::abs(half_turn) < 1e-6 ? 1.0 - half_turn * half_turn / 6.0 : std::sin(half_turn) / half_turn;
  const double chord = input.speed * dt * sinc;
  const double along = heading + half_turn;
  heading = wrapPi(heading + input.turn_rate * dt);
  return {chord * std::cos(along), chord * std::sin(along)};
}

Vec2 doubleIntegratorTracking(const Vec2& velocity, const Vec2& desired, double max_speed, const DynamicsSpec& spec,
                              double dt, DynamicsClamps* clamps) {
  Vec2 target = desired;
  const double speed = target.norm();
  if (speed > max_speed) {
    target *= max_speed / speed;
    if (clamps) ++clamps->speed;
  }
  Vec2 acceleration = (target - velocity) / dt;
  const double norm = acceleration.norm();
  if (norm > spec.max_acceleration) {
    acceleration *= spec.max_acceleration / norm;
    if (clamps) ++clamps->acceleration;
  }
  return acceleration;
}

}  // namespace herding::core
