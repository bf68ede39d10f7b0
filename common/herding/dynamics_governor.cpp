#include "common/herding/dynamics_governor.h"

#include <algorithm>
#include <cmath>

namespace herding::core {

double clearableApproachSpeed(const DynamicsSpec& dynamics, double gap) {
  const double g = std::max(0.0, gap);
  switch (dynamics.model) {
    case DynamicsModel::kUnicycle: return dynamics.max_turn_rate * g;
    case DynamicsModel::kDoubleIntegrator: return std::sqrt(dynamics.max_acceleration * g);
    case DynamicsModel::kSingleIntegrator: break;
  }
  return std::numeric_limits<double>::infinity();
}

Vec2 boundApproachSpeed(const Vec2& velocity, const Vec2& r, const std::vector<ObstacleModel>& obstacles, double reach,
                        const DynamicsSpec& dynamics) {
  if (dynamics.isSingleIntegrator()) return velocity;
  Vec2 v = velocity;
  for (const ObstacleModel& o : obstacles) {
    const Vec2 half(0.5 * o.rect.width, 0.5 * o.rect.height);
    const Vec2 offset = r - o.rect.center;
    if ((offset.cwiseAbs() - half).maxCoeff() >= reach) continue;
    // Eq. (superEllDist1) and its gradient.
    const SuperEllipse& e = o.shape;
    const double two_n = 2.0 * e.n;
    const double u = std::abs(offset.x()) / e.a, w = std::abs(offset.y()) / e.b;
    const double level = std::pow(u, two_n) + std::pow(w, two_n) - 1.0;
    const Vec2 gradient(std::copysign(two_n * std::pow(u, two_n - 1.0) / e.a, offset.x()),
                        std::copysign(two_n * std::pow(w, two_n - 1.0) / e.b, offset.y()));
    const double slope = gradient.norm();
    if (!(slope > 0.0)) continue;
    const Vec2 normal = gradient / slope;
    const double approach = -v.dot(normal);
    const double bound = clearableApproachSpeed(dynamics, (level - o.defender_levels.upper) / slope);
    if (approach > bound) v += (approach - bound) * normal;
  }
  return v;
}

Vec2 boundRelativeApproach(const Vec2& velocity, const Vec2& r, const std::vector<Vec2>& others,
                           const std::vector<Vec2>& other_velocities, const std::vector<bool>& alive, int self,
                           double keep_off, double reach, const DynamicsSpec& dynamics) {
  if (dynamics.isSingleIntegrator()) return velocity;
  Vec2 v = velocity;
  for (std::size_t k = 0; k < others.size(); ++k) {
    if (static_cast<int>(k) == self || (k < alive.size() && !alive[k])) continue;
    const Vec2 away = r - others[k];
    const double distance = away.norm();
    if (distance >= keep_off + reach || distance == 0.0) continue;
    const Vec2 normal = away / distance;
    const Vec2 theirs = k < other_velocities.size() ? other_velocities[k] : Vec2::Zero();
    const double approach = -(v - theirs).dot(normal);
    const double bound = clearableApproachSpeed(dynamics, distance - keep_off);
    if (approach > bound) v += (approach - bound) * normal;
  }
  return v;
}

}  // namespace herding::core
