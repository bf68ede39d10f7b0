#include "common/herding/herding_model.h"

namespace herding::core {

// rho_f = R_ad + rho_d (Sec. V).
double formationInflation(const HerdingParams& herding, double defender_radius) {
  return herding.formation_radius + defender_radius + herding.safe_margin;
}

HerdingModel buildHerdingModel(const Scenario& s) {
  const HerdingParams& h = s.herding;
  HerdingModel m;
  m.protected_area = s.protected_area;
  m.safe_area = s.safe_area;

  const ObstacleMargins margins{formationInflation(h, s.defenders.radius),
                                h.formation_obstacle_bar_extra,
                                h.formation_obstacle_upper_extra,
                                h.defender_obstacle,
                                h.attacker_obstacle_bar_extra,
                                h.attacker_obstacle_upper_extra,
                                s.attackerModel().sensing_radius};
  m.obstacles.reserve(s.obstacles.size());
  for (const Rectangle& rect : s.obstacles) {
    m.obstacles.push_back(makeObstacleModel(rect, margins, s.safe_area.center));
  }

  m.attacker.target = s.protected_area.center;
  m.attacker.max_speed = s.attackerModel().max_speed;
  m.attacker.sensing_radius = s.attackerModel().sensing_radius;
  m.attacker.deadlock_eps = h.deadlock_eps;
  m.attacker.defender_triplet = h.attacker_defender;

  DefenderModel& d = m.defender;
  d.max_speed = s.defenders.max_speed;
  d.radius = s.defenders.radius;
  d.sensing_radius = s.defenders.sensing_radius;
  d.formation_radius = h.formation_radius;
  d.spread = h.spread_deg * kPi / 180.0;
  d.transition_time = h.transition_time;
  d.trap_eps = h.trap_eps;
  d.defender_triplet = h.defender_defender;
  d.psi_prime_rate_max = h.psi_prime_rate_max;
  d.approach = h.approach;
  // Inside R_ad, so the detour never touches a defender in formation: (R^m, +40%, +80%) of the gap.
  // (A detour outside the attacker's repulsion range R_d^{a,u}, active only far from the slot,
  // was tried: 53% success and 14% breaches on herd_batch --count 100 --seed 1, worse.)
  const double gap = h.formation_radius - h.attacker_defender.lower;
  d.attacker_avoidance = {h.attacker_defender.lower, h.attacker_defender.lower + 0.4 * gap,
                          h.attacker_defender.lower + 0.8 * gap};
  if (h.approach == Approach::kSafe) {
    ProtectedZone& z = m.protected_zone;
    z.active = true;
    const double clear = s.protected_area.radius + formationInflation(h, s.defenders.radius);
    z.distances = {clear, clear + 3.0, clear + 10.0};
    z.shape.center = s.protected_area.center;  // a unit circle: only its tangents are used
    z.safe_bearing = targetBearing(z.shape, s.safe_area.center);
  }
  d.dynamics = s.defender_dynamics;
  d.attacker_keep_off = h.attacker_defender.lower + 0.1;
  d.bound_psi_prime_rate = s.hasDynamics() || !s.sensing.ideal();
  d.gains = finiteTimeGains(s.defenders.max_speed, s.attackerModel().max_speed, h.formation_radius,
                            h.psi_prime_rate_max, h.k_d2);
  return m;
}

}  // namespace herding::core
