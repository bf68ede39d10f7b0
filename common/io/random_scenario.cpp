#include "common/io/random_scenario.h"
#include "common/herding/scenario_checks.h"

#include <cmath>
#include <random>

#include "common/math/split_mix.h"

namespace herding::core {

namespace {
// Decorrelates (seed, index) into one generator seed.
std::uint64_t mix(std::uint64_t x) { return splitMix64(x); }
}  // namespace

Scenario randomScenario(std::uint64_t seed, int index, int attackers) {
  std::mt19937_64 rng(mix(seed ^ mix(static_cast<std::uint64_t>(index))));
  const auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  Scenario s;
  s.name = "random-" + std::to_string(seed) + "-" + std::to_string(index);
  s.dt = 0.01;
  s.duration = 150;
  s.protected_area = {{0, 0}, 2};
  const double safe_angle = uniform(0, 2 * kPi);
  // S holds every trapped attacker: its area grows with M (radius 5 sqrt(M)), room for M orbits.
  s.safe_area = {uniform(45, 70) * unitFromAngle(safe_angle), 5.0 * std::sqrt(static_cast<double>(attackers))};
  s.attackers[0].position = uniform(45, 60) * unitFromAngle(uniform(0, 2 * kPi));
  if (attackers > 1) {
    // Listed attackers a1..aM on the same ring, at least 10 m apart; in a third of the layouts
    // (drawn apart from the main sequence, so that the others stay what they were) a2 starts
    // together with a1, 3-10 m from it.
    s.attackers[0].id = listedAttackerId(0);
    const bool together = mix(seed ^ mix(static_cast<std::uint64_t>(index) ^ 0x746F676574686572ull)) % 3 == 0;
    while (static_cast<int>(s.attackers.size()) < attackers) {
      AttackerSpec a = s.attackers[0];
      a.id = listedAttackerId(static_cast<int>(s.attackers.size()));
      const bool second_together = together && s.attackers.size() == 1;
      if (second_together) {
        a.position = s.attackers[0].position + uniform(3, 10) * unitFromAngle(uniform(0, 2 * kPi));
      } else {
        a.position = uniform(45, 60) * unitFromAngle(uniform(0, 2 * kPi));
      }
      const double ring = a.position.norm();
      bool apart = ring >= 45.0 && ring <= 60.0;
      for (const AttackerSpec& b : s.attackers) apart &= second_together || (a.position - b.position).norm() > 10.0;
      if (apart) s.attackers.push_back(a);
    }
  }
  // Teams of 3 to 5 defenders per attacker, all teams the same size (one spread fits them all).
  const int team = 3 + static_cast<int>(rng() % 3);
  const int n = team * attackers;
  s.herding.spread_deg = team == 3 ? 100.0 : (team == 4 ? 150.0 : 180.0);
  while (static_cast<int>(s.defenders.positions.size()) < n) {
    const Vec2 p = uniform(3, 8) * unitFromAngle(uniform(0, 2 * kPi));
    bool apart = true;
    for (const Vec2& q : s.defenders.positions) apart &= (p - q).norm() > 1.0;
    if (apart) s.defenders.positions.push_back(p);
  }
  // Obstacles: candidates in the square that holds P, S and the attacker, each kept only if the
  // scenario still validates with it.
  const int wanted = 4 + static_cast<int>(rng() % 4);
  for (int attempt = 0; attempt < 400 && static_cast<int>(s.obstacles.size()) < wanted; ++attempt) {
    Rectangle r;
    r.center = {uniform(-70, 70), uniform(-70, 70)};
    r.width = uniform(2, 4);
    r.height = uniform(2, 4);
    if (r.center.norm() < 8.0) continue;  // not on top of the defenders' start
    s.obstacles.push_back(r);
    if (!validateScenario(s).empty()) s.obstacles.pop_back();
  }
  return s;
}

}  // namespace herding::core
