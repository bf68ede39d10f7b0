#pragma once
// The circular arc formation round the attacker (Sec. IV): alpha_j, Delta_j, Delta_min, Delta_S,
// psi' and the defenders' goals, Eqs. (desired_psi_dash), (desiredDefPos), (desiredDefVel).
#include "common/math/types.h"

namespace herding::core {

// Delta_j = Delta (2j - N - 1) / (2N - 2) for j = 1..N; 0 for a lone defender.
double arcOffset(int j, int count, double spread);

// alpha_j = psi' + pi + Delta_j.
double arcAngle(double psi_prime, double offset);

// Delta_min = (N - 1) acos(1 - (R_d^{d,m})^2 / (2 (R_d^{a,m})^2)).
double minimumSpread(int count, double defender_defender_min, double attacker_defender_min);

// Delta_S = sin(N Delta / (2N - 2)) / sin(Delta / (2N - 2)): the magnitude of the sum of the N unit
// repulsions of the arc, Eq. (attackVectField3). The paper's bar Delta_S is its inverse
// (docs/paper.md E1). 1 for a lone defender.
double arcMagnitude(int count, double spread);

// The chord between neighbours on the arc, 2 R_ad sin(Delta / (2N - 2)). It must reach
// R_d^{d,u} so that sigma_dl^dj = 0 in formation (docs/paper.md G1).
double neighbourChord(int count, double spread, double formation_radius);

// Eq. (desired_psi_dash) solved as docs/paper.md E2: psi' = psi + asin((F_o / Delta_S) sin(psi - gamma)),
// the branch that makes F^a point along +psi. Requires Delta_S > F_o.
double solvePsiPrime(double psi, double push_magnitude, double push_angle, double arc_magnitude);

// Eq. (desiredDefPos).
Vec2 goalPosition(const Vec2& r_a, double formation_radius, double alpha);

// Eq. (desiredDefVel).
Vec2 goalVelocity(const Vec2& v_a, double formation_radius, double alpha, double psi_prime_rate);

// Both at once, with one sine and cosine of alpha: the same bits as the two calls above.
struct ArcSlot {
  Vec2 position;
  Vec2 velocity;
};
ArcSlot arcSlot(const Vec2& r_a, const Vec2& v_a, double formation_radius, double alpha, double psi_prime_rate);

}  // namespace herding::core
