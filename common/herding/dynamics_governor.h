#pragma once
// What keeps the paper's velocity feasible for a robot that cannot change its velocity at once
// (not in the paper, which assumes single integrators): near an obstacle, the speed towards it is
// bounded by what the model can still stop or turn away from before the obstacle's bar level
// xi_bar^d, the level the defenders' repulsion (Eq. defendRepulsField1) and E_rel^do are drawn on.
// A single integrator is never bounded, so the paper's runs stay what they are, to the byte.
#include <limits>
#include <vector>

#include "common/herding/obstacle_model.h"
#include "common/math/types.h"
#include "common/scenario/scenario.h"

namespace herding::core {

// The largest speed towards an obstacle `gap` m away (gap >= 0) that the model still clears:
//   unicycle: omega_max gap, a turn radius v / omega_max within the gap;
//   double integrator: sqrt(a_max gap), braking at half its bound (the other half turns it);
//   single integrator: unbounded.
double clearableApproachSpeed(const DynamicsSpec& dynamics, double gap);

// `velocity` with its component along -grad E of each obstacle within `reach` m of r cut to
// clearableApproachSpeed(gap), gap = (E(r) - xi_bar^d) / |grad E(r)|, the first-order distance
// to the bar level of Eq. (superEllDist1).
Vec2 boundApproachSpeed(const Vec2& velocity, const Vec2& r, const std::vector<ObstacleModel>& obstacles, double reach,
                        const DynamicsSpec& dynamics);

// `velocity` (of an agent at r moving at `own_velocity` now) with its speed towards each agent in
// `others` within `reach` m, relative to that agent's velocity, cut to clearableApproachSpeed(gap),
// gap = distance - keep_off. The others brake too: each keeps its own share.
Vec2 boundRelativeApproach(const Vec2& velocity, const Vec2& r, const std::vector<Vec2>& others,
                           const std::vector<Vec2>& other_velocities, const std::vector<bool>& alive, int self,
                           double keep_off, double reach, const DynamicsSpec& dynamics);

}  // namespace herding::core
