#include "common/herding/finite_time_control.h"

#include <cmath>

namespace herding::core {

double switchingError(double k_d2) {
  // g(e) = (1 - tanh^2 e) - k_d2 tanh(e)/e is 1 - k_d2 > 0 near 0 and negative for large e.
  const auto g = [k_d2](double e) {
    const double t = std::tanh(e);
    return (1.0 - t * t) - k_d2 * t / e;
  };
  double low = 1e-9;
  double high = 50.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (low + high);
    (g(mid) > 0.0 ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

// Sec. VI: k_d0, e_t, k_d1.
FiniteTimeGains finiteTimeGains(double defender_max_speed, double attacker_max_speed, double formation_radius,
                                double psi_prime_rate_max, double k_d2) {
  FiniteTimeGains g;
  g.k_d2 = k_d2;
  g.k_d0 = defender_max_speed - attacker_max_speed - formation_radius * psi_prime_rate_max;
  g.e_t = switchingError(k_d2);
  g.k_d1 = g.k_d0 * std::tanh(g.e_t) / std::pow(g.e_t, k_d2);
  return g;
}

// Eq. (defendCont0).
Vec2 finiteTimeVelocity(const Vec2& error, const Vec2& field, const FiniteTimeGains& gains) {
  const double e = error.norm();
  const Vec2 direction = unitOrZero(field);
  if (e > gains.e_t) return gains.k_d0 * std::tanh(e) * direction;
  return gains.k_d1 * std::pow(e, gains.k_d2) * direction;
}

// Theorem 3 (proof), integrated exactly.
double settlingTime(double e0, const FiniteTimeGains& gains) {
  const double to_switch = e0 > gains.e_t ? std::log(std::sinh(e0) / std::sinh(gains.e_t)) / gains.k_d0 : 0.0;
  const double start = e0 > gains.e_t ? gains.e_t : e0;
  return to_switch + std::pow(start, 1.0 - gains.k_d2) / (gains.k_d1 * (1.0 - gains.k_d2));
}

}  // namespace herding::core
