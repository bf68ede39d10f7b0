#include "common/herding/arc_formation.h"

#include <cmath>

namespace herding::core {

// Eq. for alpha_j / Delta_j in Sec. IV.
double arcOffset(int j, int count, double spread) {
  if (count < 2) return 0.0;
  return spread * static_cast<double>(2 * j - count - 1) / static_cast<double>(2 * count - 2);
}

double arcAngle(double psi_prime, double offset) { return psi_prime + kPi + offset; }

// Delta_min of Sec. IV.
double minimumSpread(int count, double defender_defender_min, double attacker_defender_min) {
  const double ratio = defender_defender_min / attacker_defender_min;
  return static_cast<double>(count - 1) * std::acos(1.0 - 0.5 * ratio * ratio);
}

// Eq. (attackVectField3) with docs/paper.md E1.
double arcMagnitude(int count, double spread) {
  if (count < 2) return 1.0;
  const double half_step = spread / static_cast<double>(2 * count - 2);
  return std::sin(static_cast<double>(count) * half_step) / std::sin(half_step);
}

// docs/paper.md G1.
double neighbourChord(int count, double spread, double formation_radius) {
  if (count < 2) return 0.0;
  return 2.0 * formation_radius * std::sin(spread / static_cast<double>(2 * count - 2));
}

// Eq. (desired_psi_dash), docs/paper.md E2.
double solvePsiPrime(double psi, double push_magnitude, double push_angle, double arc_magnitude) {
  return psi + std::asin(push_magnitude / arc_magnitude * std::sin(psi - push_angle));
}

// Eq. (desiredDefPos).
Vec2 goalPosition(const Vec2& r_a, double formation_radius, double alpha) {
  return r_a + formation_radius * unitFromAngle(alpha);
}

// Eq. (desiredDefVel).
Vec2 goalVelocity(const Vec2& v_a, double formation_radius, double alpha, double psi_prime_rate) {
  return v_a + formation_radius * psi_prime_rate * Vec2(-std::sin(alpha), std::cos(alpha));
}

// Eqs. (desiredDefPos), (desiredDefVel).
ArcSlot arcSlot(const Vec2& r_a, const Vec2& v_a, double formation_radius, double alpha, double psi_prime_rate) {
  const Vec2 radial = unitFromAngle(alpha);
  return {r_a + formation_radius * radial, v_a + formation_radius * psi_prime_rate * Vec2(-radial.y(), radial.x())};
}

}  // namespace herding::core
