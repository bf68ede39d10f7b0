#include "common/herding/formation_field.h"

#include "common/herding/herding_model.h"

#include <algorithm>
#include <cmath>

namespace herding::core {

// Eq. (attractField1).
Vec2 attractiveField(const Vec2& r, const Vec2& safe_center) { return unitOrZero(safe_center - r); }

// Eq. (combVectField1): prod(1 - sigma_k) F_s + sum sigma_k F_ok, F_ok from Eq. (repulsField1).
FieldSample formationField(const std::vector<ObstacleModel>& obstacles, const Vec2& safe_center, const Vec2& r) {
  double keep = 1.0;
  Vec2 repulsion = Vec2::Zero();
  double sigma_max = 0.0;
  for (const ObstacleModel& o : obstacles) {
    // Outside the box around O^u sigma is 0: skip the pow() calls.
    if (!withinReach(o, o.formation_reach, r)) continue;
    const double sigma = blend(superEllipticDistance(o.shape, r), o.formation_levels);
    if (sigma <= 0.0) continue;
    keep *= 1.0 - sigma;
    repulsion += sigma * unitFromAngle(repulsiveFieldAngle(o.shape, r, o.safe_bearing));
    sigma_max = std::max(sigma_max, sigma);
  }
  return {keep * attractiveField(r, safe_center) + repulsion, sigma_max};
}

// Eq. (combVectField1) with P blended in like an obstacle (its sigma in Euclidean distance).
FieldSample formationField(const std::vector<ObstacleModel>& obstacles, const Vec2& safe_center,
                           const ProtectedZone& zone, const Vec2& r) {
  FieldSample f = formationField(obstacles, safe_center, r);
  if (!zone.active) return f;
  const double sigma = blend((r - zone.shape.center).norm(), zone.distances);
  if (sigma <= 0.0) return f;
  const Vec2 round_p = unitFromAngle(repulsiveFieldAngle(zone.shape, r, zone.safe_bearing));
  f.field = (1.0 - sigma) * f.field + sigma * round_p;
  f.sigma = std::max(f.sigma, sigma);
  return f;
}

}  // namespace herding::core
