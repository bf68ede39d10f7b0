#pragma once
// One model per rectangular obstacle, shared by the formation field, the defenders, the attacker
// model and the safety metrics (docs/paper.md G3: one super-elliptic distance per obstacle).
#include <array>

#include "common/math/blending.h"
#include "common/math/super_ellipse.h"
#include "common/math/types.h"

namespace herding::core {

// beta^s and Delta_bar_beta^s of Eq. (fieldAngle) for one target point (r_s or r_gj).
struct TargetBearing {
  double beta = 0.0;            // beta^s: angle of r_target - r_ok
  double tangent_offset = 0.0;  // Delta_bar_beta^s = wrap(beta_bar^s - beta^s) in [0, 2 pi)
};

struct ObstacleModel {
  Rectangle rect;
  SuperEllipse shape;          // a, b, n from the inflation rho_f + R_safe
  Triplet formation_levels;    // (xi^m, xi_bar, xi^u) for sigma^f_ok, in E units
  Triplet defender_levels;     // (xi^{d,m}, xi_bar^d, xi^{d,u}) for sigma^dj_ok, in E units
  Triplet attacker_distances;  // (R^{a,m}_ok, R_bar^a_ok, R^{a,u}_ok), Euclidean from r_ok
  Vec2 formation_reach;        // half extent of O^u = {E <= xi^u}: outside it sigma^f = 0
  Vec2 defender_reach;         // half extent of {E <= xi^{d,u}}: outside it sigma^dj = 0
  TargetBearing safe_bearing;  // the bearing of r_s, fixed for the whole run
  // Outside box k the metric ratios xi^m/E (attacker) and xi^{d,m}/E (defenders) are below
  // kMetricRatioLadder[k], so a running maximum above it may skip the pow() calls there.
  std::array<Vec2, 4> attacker_metric_reach;
  std::array<Vec2, 4> defender_metric_reach;
};

// The ratios of the metric boxes above, ascending; the first is the smallest ratio ever skipped.
inline constexpr std::array<double, 4> kMetricRatioLadder = {0.01, 0.03, 0.1, 0.3};
inline constexpr double kFarRatio = kMetricRatioLadder[0];

// Margins of the rectangle edge used to build the E-unit triplets (docs/paper.md G3).
struct ObstacleMargins {
  double formation_inflation;    // rho_f + R_safe: gives xi^m exactly
  double formation_bar_extra;    // xi_bar at formation_inflation + this
  double formation_upper_extra;  // xi^u at formation_inflation + this
  Triplet defender;              // margins for the defenders' own triplet
  double attacker_bar_extra;     // R_bar^a = R^{a,m} + this
  double attacker_upper_extra;   // R^{a,u} = R^{a,m} + this, capped at rho_a^s (docs/paper.md G4)
  double attacker_sensing_radius;
};

// Builds the model of one obstacle. r_s is the centre of the safe area.
ObstacleModel makeObstacleModel(const Rectangle& rect, const ObstacleMargins& margins, const Vec2& safe_center);

// The bearing data of Eq. (fieldAngle) for a target point.
TargetBearing targetBearing(const SuperEllipse& shape, const Vec2& target);

// Eq. (fieldAngle): the angle phi of the repulsive field F_ok at r for the given target.
double repulsiveFieldAngle(const SuperEllipse& shape, const Vec2& r, const TargetBearing& target);

// True when r lies inside the axis-aligned box of half extent `reach` around the obstacle.
inline bool withinReach(const ObstacleModel& o, const Vec2& reach, const Vec2& r) {
  return std::abs(r.x() - o.rect.center.x()) < reach.x() && std::abs(r.y() - o.rect.center.y()) < reach.y();
}

}  // namespace herding::core
