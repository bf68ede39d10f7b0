#include "common/herding/obstacle_model.h"

#include <algorithm>
#include <cmath>

#include "common/math/angles.h"

namespace herding::core {

ObstacleModel makeObstacleModel(const Rectangle& rect, const ObstacleMargins& m, const Vec2& safe_center) {
  ObstacleModel o;
  o.rect = rect;
  const double n = solveExponent(rect, m.formation_inflation);
  o.shape = makeSuperEllipse(rect, n);
  const auto level = [&](double margin) { return inflationLevel(rect, margin, n); };
  o.formation_levels = {level(m.formation_inflation), level(m.formation_inflation + m.formation_bar_extra),
                        level(m.formation_inflation + m.formation_upper_extra)};
  o.defender_levels = {level(m.defender.lower), level(m.defender.bar), level(m.defender.upper)};
  // Assumption (R_m_aok): R^{a,m}_ok >= sqrt(wbar^2 + hbar^2), the inflated rectangle's diagonal.
  const double wbar = rect.width + 2.0 * m.formation_inflation;
  const double hbar = rect.height + 2.0 * m.formation_inflation;
  const double r_min = std::hypot(wbar, hbar);
  o.attacker_distances = {r_min, r_min + m.attacker_bar_extra,
                          std::min(r_min + m.attacker_upper_extra, m.attacker_sensing_radius)};
  o.formation_reach = levelSetHalfExtent(o.shape, o.formation_levels.upper);
  o.defender_reach = levelSetHalfExtent(o.shape, o.defender_levels.upper);
  o.safe_bearing = targetBearing(o.shape, safe_center);
  for (std::size_t k = 0; k < kMetricRatioLadder.size(); ++k) {
    o.attacker_metric_reach[k] = levelSetHalfExtent(o.shape, o.formation_levels.lower / kMetricRatioLadder[k]);
    o.defender_metric_reach[k] = levelSetHalfExtent(o.shape, o.defender_levels.lower / kMetricRatioLadder[k]);
  }
  return o;
}

TargetBearing targetBearing(const SuperEllipse& shape, const Vec2& target) {
  const Vec2 d = target - shape.center;
  const double beta = std::atan2(d.y(), d.x());
  return {beta, wrapTwoPi(tangentAngle(shape, beta) - beta)};
}

// Eq. (fieldAngle). Angle differences wrap into [0, 2 pi) (docs/paper.md E5); the jump of pi on the
// ray Delta_beta = pi is where the flow splits round the two sides, by design.
double repulsiveFieldAngle(const SuperEllipse& shape, const Vec2& r, const TargetBearing& target) {
  const Vec2 d = r - shape.center;
  const double beta = std::atan2(d.y(), d.x());
  const double tangent = tangentAngle(shape, beta);
  const double delta_beta = wrapTwoPi(beta - target.beta);
  const double offset = target.tangent_offset;
  if (delta_beta < kPi) return tangent - offset + delta_beta / kPi * (offset - kPi);
  return tangent - offset * (delta_beta - kPi) / kPi;
}

}  // namespace herding::core
