#pragma once
// The formation's reference field F^f: Eqs. (repulsField1), (attractField1), (combVectField1).
#include <vector>

#include "common/herding/obstacle_model.h"
#include "common/math/types.h"

namespace herding::core {

struct FieldSample {
  Vec2 field{0.0, 0.0};  // F^f, not normalised
  double sigma = 0.0;    // the largest sigma^f_ok over the obstacles
};

// Eq. (attractField1): unit vector to r_s, zero at r_s (docs/paper.md E6).
Vec2 attractiveField(const Vec2& r, const Vec2& safe_center);

// Eq. (combVectField1) at r.
FieldSample formationField(const std::vector<ObstacleModel>& obstacles, const Vec2& safe_center, const Vec2& r);

struct ProtectedZone;
// The same with the protected area as one more (circular) obstacle when the zone is active (safe
// approach, docs/paper.md G8); the paper's field otherwise.
FieldSample formationField(const std::vector<ObstacleModel>& obstacles, const Vec2& safe_center,
                           const ProtectedZone& zone, const Vec2& r);

}  // namespace herding::core
