#pragma once
// The robots' own motion: the tracking law that turns the paper's velocity into a model's input,
// and the model's exact integration over a step. The world runs both for every agent (the
// tracking law stands for the robot's base controller, as a velocity setpoint on a real robot), so
// the command on the wire stays the paper's velocity for every model (docs/architecture.md).
#include <cstdint>

#include "common/math/types.h"
#include "common/scenario/scenario.h"

namespace herding::core {

// How often the world bounded an input, over a run.
struct DynamicsClamps {
  std::int64_t speed = 0;         // |v| > max_speed (every model but the single integrator)
  std::int64_t turn_rate = 0;     // unicycle: |omega| > max_turn_rate
  std::int64_t acceleration = 0;  // double integrator: |a| > max_acceleration
};

struct UnicycleInput {
  double speed = 0.0;      // v, m/s (negative: backwards)
  double turn_rate = 0.0;  // omega, rad/s
};

// Point-offset feedback linearisation (Oriolo, De Luca, Vendittelli, IEEE TCST 2002, Sec. III):
// the point p = r + l (cos theta, sin theta) moves at `desired` when
//   v = (cos theta, sin theta) . desired,  omega = (-sin theta, cos theta) . desired / l,
// each then bounded (|v| <= max_speed, |omega| <= max_turn_rate), counted in `clamps`.
UnicycleInput unicycleTracking(double heading, const Vec2& desired, double max_speed, const DynamicsSpec& spec,
                               DynamicsClamps* clamps);

// The unicycle's exact motion over dt at constant (v, omega): the chord of the arc,
// v dt sinc(omega dt / 2) along theta + omega dt / 2. Returns the displacement; `heading` advances.
Vec2 integrateUnicycle(double& heading, const UnicycleInput& input, double dt);

// The double integrator's tracking law: the acceleration that reaches `desired` (bounded to
// max_speed) in one step, bounded to max_acceleration (counted in `clamps`). The new velocity lies
// between the old one and the desired one, so it never exceeds max_speed.
Vec2 doubleIntegratorTracking(const Vec2& velocity, const Vec2& desired, double max_speed, const DynamicsSpec& spec,
                              double dt, DynamicsClamps* clamps);

}  // namespace herding::core
