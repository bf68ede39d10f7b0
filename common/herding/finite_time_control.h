#pragma once
// The defenders' finite-time tracking law: Eq. (defendCont0) and the gains of Sec. VI.
#include "common/math/types.h"

namespace herding::core {

struct FiniteTimeGains {
  double k_d0 = 0.0;  // v_max_d - v_max_a - R_ad psi'_dot_max
  double k_d1 = 0.0;  // k_d0 tanh(e_t) / e_t^k_d2: continuity at e_t
  double k_d2 = 0.5;  // 0 < k_d2 < 1
  double e_t = 0.0;   // switching error: (1 - tanh^2 e_t) = k_d2 tanh(e_t) / e_t
};

// Solves (1 - tanh^2 e) = k_d2 tanh(e) / e for e > 0 (C^1 continuity of v^0 at e_t).
double switchingError(double k_d2);

// The gains of Sec. VI for the given speeds, formation radius and psi' rate bound.
FiniteTimeGains finiteTimeGains(double defender_max_speed, double attacker_max_speed, double formation_radius,
                                double psi_prime_rate_max, double k_d2);

// Eq. (defendCont0): v^0 along F^dj / |F^dj| with a magnitude set by |e| = |r_dj - r_gj|.
// Zero where F^dj vanishes.
Vec2 finiteTimeVelocity(const Vec2& error, const Vec2& field, const FiniteTimeGains& gains);

// The time for |e| to reach 0 under the conflict-free error dynamics of Eq. (def_err_dyn) from
// |e(0)| = e0, in closed form: ln(sinh e0 / sinh e_t) / k_d0 to reach e_t (the bound of Lemma 4
// cited in Theorem 3 once its missing factor 1/k_d0 is restored: docs/paper.md E10), then
// e_t^(1 - k_d2) / (k_d1 (1 - k_d2)) to reach 0 (Lemma 1 of the cited finite-time result).
double settlingTime(double e0, const FiniteTimeGains& gains);

}  // namespace herding::core
