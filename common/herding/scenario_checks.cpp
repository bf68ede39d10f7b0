#include "common/herding/scenario_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/herding/arc_formation.h"
#include "common/herding/herding_model.h"
#include "common/herding/obstacle_model.h"
#include "common/math/super_ellipse.h"

namespace herding::core {

namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

std::string obstacleKey(std::size_t k) { return "obstacles[" + std::to_string(k) + "]"; }

// Boundary samples of the level set {E = level}: the super-ellipse is convex (n >= 1), so two of
// them intersect only if a boundary point of one lies in the other or one holds the other's centre.
bool levelSetsIntersect(const ObstacleModel& p, const ObstacleModel& q) {
  const Vec2 reach_p = p.formation_reach;
  const Vec2 reach_q = q.formation_reach;
  const Vec2 gap = (p.rect.center - q.rect.center).cwiseAbs();
  if (gap.x() >= reach_p.x() + reach_q.x() || gap.y() >= reach_p.y() + reach_q.y()) return false;
  const auto inside = [](const ObstacleModel& o, const Vec2& r) {
    return superEllipticDistance(o.shape, r) <= o.formation_levels.upper;
  };
  if (inside(p, q.rect.center) || inside(q, p.rect.center)) return true;
  constexpr int kSamples = 1440;
  for (const ObstacleModel* a : {&p, &q}) {
    const ObstacleModel& b = (a == &p) ? q : p;
    for (int i = 0; i < kSamples; ++i) {
      const Vec2 r = levelSetBoundaryPoint(a->shape, a->formation_levels.upper, 2.0 * kPi * i / kSamples);
      if (inside(b, r)) return true;
    }
  }
  return false;
}

// True when the disc lies wholly outside O^u of the obstacle.
bool discClearOf(const Circle& disc, const ObstacleModel& o) {
  const auto inside = [&](const Vec2& r) { return superEllipticDistance(o.shape, r) <= o.formation_levels.upper; };
  if (inside(disc.center)) return false;
  // The point of the rectangle nearest the disc's centre lies inside O^u: if the disc holds it the
  // sets meet.
  const Vec2 half(0.5 * o.rect.width, 0.5 * o.rect.height);
  const Vec2 nearest = disc.center.cwiseMax(o.rect.center - half).cwiseMin(o.rect.center + half);
  if ((nearest - disc.center).norm() <= disc.radius) return false;
  constexpr int kSamples = 1440;
  for (int i = 0; i < kSamples; ++i) {
    if (inside(disc.center + disc.radius * unitFromAngle(2.0 * kPi * i / kSamples))) return false;
  }
  return true;
}

// `attacker.KEY` for a file with `attacker:`, `attackers[i].KEY` for a list.
std::string attackerKey(const Scenario& s, std::size_t i, const std::string& field) {
  return (s.listsAttackers() ? "attackers[" + std::to_string(i) + "]" : std::string("attacker")) +
         (field.empty() ? "" : "." + field);
}

// The sanity rules: each adds its violations to `out` and returns whether it holds.

bool positive(const std::string& key, double value, std::vector<Violation>& out) {
  if (!(value > 0.0)) out.push_back({key, key + " (" + num(value) + ") must be positive"});
  return value > 0.0;
}

void nameIsGiven(const Scenario& s, std::vector<Violation>& out) {
  if (s.name.empty()) out.push_back({"name", "name must not be empty"});
}

bool stepAndDurationArePositive(const Scenario& s, std::vector<Violation>& out) {
  bool holds = positive("dt", s.dt, out);
  holds &= positive("duration", s.duration, out);
  return holds;
}

// Run only when dt and duration are positive; when it fails, the later rules still run.
void durationCoversOneStep(const Scenario& s, std::vector<Violation>& out) {
  if (s.duration < s.dt) {
    out.push_back({"duration", "duration (" + num(s.duration) + ") must be at least dt (" + num(s.dt) + ")"});
  }
}

bool areaRadiiArePositive(const Scenario& s, std::vector<Violation>& out) {
  bool holds = positive("protected_area.radius", s.protected_area.radius, out);
  holds &= positive("safe_area.radius", s.safe_area.radius, out);
  return holds;
}

bool attackersAreListed(const Scenario& s, std::vector<Violation>& out) {
  if (!s.attackers.empty()) return true;
  out.push_back({"attackers", "attackers must list at least one attacker"});
  return false;
}

bool attackerModelIsPositive(const Scenario& s, std::vector<Violation>& out) {
  const AttackerSpec& a0 = s.attackerModel();
  bool holds = positive(attackerKey(s, 0, "radius"), a0.radius, out);
  holds &= positive(attackerKey(s, 0, "max_speed"), a0.max_speed, out);
  holds &= positive(attackerKey(s, 0, "sensing_radius"), a0.sensing_radius, out);
  return holds;
}

// Ids travel as DDS keys and partition names and head trajectory rows.
bool attackerIdIsPlain(const Scenario& s, std::size_t i, std::vector<Violation>& out) {
  const std::string& id = s.attackers[i].id;
  const bool plain = !id.empty() && id.size() <= 32 && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  if (!plain) {
    const std::string key = attackerKey(s, i, "id");
    out.push_back({key, key + " ('" + id + "') must be 1 to 32 letters, digits, '_' or '-'"});
  }
  return plain;
}

bool attackerIdIsNoDefenderId(const Scenario& s, std::size_t i, std::vector<Violation>& out) {
  const std::string& id = s.attackers[i].id;
  if (!looksLikeDefenderId(id)) return true;
  const std::string key = attackerKey(s, i, "id");
  out.push_back({key, key + " ('" + id + "') is a defender's id (d1..dN)"});
  return false;
}

// One violation for every earlier attacker with the same id.
bool attackerIdIsUnique(const Scenario& s, std::size_t i, std::vector<Violation>& out) {
  const std::string& id = s.attackers[i].id;
  const std::string key = attackerKey(s, i, "id");
  bool holds = true;
  for (std::size_t k = 0; k < i; ++k) {
    if (s.attackers[k].id != id) continue;
    out.push_back({key, key + " ('" + id + "') is also the id of " + attackerKey(s, k, "")});
    holds = false;
  }
  return holds;
}

// Attacker i has the radius, max_speed and sensing_radius of attacker 0.
bool attackerSharesTheModel(const Scenario& s, std::size_t i, std::vector<Violation>& out) {
  bool holds = true;
  const auto same = [&](const char* field, double value, double first) {
    if (value == first) return;
    const std::string key = attackerKey(s, i, field);
    out.push_back({key, key + " (" + num(value) + ") must equal " + attackerKey(s, 0, field) + " (" + num(first) +
                            "): every attacker shares one model"});
    holds = false;
  };
  const AttackerSpec& a = s.attackers[i];
  const AttackerSpec& a0 = s.attackerModel();
  same("radius", a.radius, a0.radius);
  same("max_speed", a.max_speed, a0.max_speed);
  same("sensing_radius", a.sensing_radius, a0.sensing_radius);
  return holds;
}

// Attacker by attacker, in file order: its id, then (after the first) its share of the model.
bool attackersAreWellFormed(const Scenario& s, std::vector<Violation>& out) {
  bool holds = true;
  for (std::size_t i = 0; i < s.attackers.size(); ++i) {
    holds &= attackerIdIsPlain(s, i, out);
    holds &= attackerIdIsNoDefenderId(s, i, out);
    holds &= attackerIdIsUnique(s, i, out);
    if (i > 0) holds &= attackerSharesTheModel(s, i, out);
  }
  return holds;
}

bool defenderModelIsPositive(const Scenario& s, std::vector<Violation>& out) {
  bool holds = positive("defenders.radius", s.defenders.radius, out);
  holds &= positive("defenders.max_speed", s.defenders.max_speed, out);
  holds &= positive("defenders.sensing_radius", s.defenders.sensing_radius, out);
  return holds;
}

// The bounds of each model (only those of the kind's model are read).
bool dynamicsArePositive(const Scenario& s, std::vector<Violation>& out) {
  bool holds = true;
  const auto kind = [&](const std::string& name, const DynamicsSpec& d) {
    const std::string p = "dynamics." + name + ".";
    if (d.model == DynamicsModel::kUnicycle) {
      holds &= positive(p + "max_turn_rate", d.max_turn_rate, out);
      holds &= positive(p + "offset", d.offset, out);
    } else if (d.model == DynamicsModel::kDoubleIntegrator) {
      holds &= positive(p + "max_acceleration", d.max_acceleration, out);
    }
  };
  kind("defenders", s.defender_dynamics);
  kind("attackers", s.attacker_dynamics);
  return holds;
}

bool sensingIsAProbabilityModel(const SensingSpec& sensing, std::vector<Violation>& out) {
  bool holds = true;
  if (!(sensing.position_sigma >= 0.0)) {
    out.push_back({"sensing.position_sigma",
                   "sensing.position_sigma (" + num(sensing.position_sigma) + ") must not be negative"});
    holds = false;
  }
  if (!(sensing.state_loss >= 0.0 && sensing.state_loss < 1.0)) {
    out.push_back({"sensing.state_loss", "sensing.state_loss (" + num(sensing.state_loss) +
                                             ") must be a probability in [0, 1): some states must arrive"});
    holds = false;
  }
  return holds;
}

bool obstacleSizesArePositive(const Scenario& s, std::vector<Violation>& out) {
  bool holds = true;
  for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
    const Rectangle& r = s.obstacles[k];
    if (!(r.width > 0.0) || !(r.height > 0.0)) {
      out.push_back({obstacleKey(k) + ".size",
                     obstacleKey(k) + ".size ([" + num(r.width) + ", " + num(r.height) + "]) must be positive"});
      holds = false;
    }
  }
  return holds;
}

bool herdingScalarsArePositive(const HerdingParams& h, std::vector<Violation>& out) {
  bool holds = positive("herding.spread_deg", h.spread_deg, out);
  holds &= positive("herding.formation_radius", h.formation_radius, out);
  holds &= positive("herding.safe_margin", h.safe_margin, out);
  holds &= positive("herding.transition_time", h.transition_time, out);
  holds &= positive("herding.deadlock_eps", h.deadlock_eps, out);
  return holds;
}

bool trapEpsIsBelowRightAngle(const HerdingParams& h, std::vector<Violation>& out) {
  if (h.trap_eps > 0.0 && h.trap_eps < 0.5 * kPi) return true;
  out.push_back({"herding.trap_eps", "herding.trap_eps (" + num(h.trap_eps) + ") must lie in (0, pi/2)"});
  return false;
}

bool finiteTimeExponentIsBelowOne(const HerdingParams& h, std::vector<Violation>& out) {
  if (h.k_d2 > 0.0 && h.k_d2 < 1.0) return true;
  out.push_back({"herding.k_d2", "herding.k_d2 (" + num(h.k_d2) + ") must lie in (0, 1)"});
  return false;
}

bool psiRateBoundIsNotNegative(const HerdingParams& h, std::vector<Violation>& out) {
  if (h.psi_prime_rate_max >= 0.0) return true;
  out.push_back({"herding.psi_prime_rate_max",
                 "herding.psi_prime_rate_max (" + num(h.psi_prime_rate_max) + ") must not be negative"});
  return false;
}

bool tripletIsOrdered(const std::string& key, const Triplet& t, std::vector<Violation>& out) {
  if (isValidTriplet(t) && t.lower > 0.0) return true;
  out.push_back({key, key + " ([" + num(t.lower) + ", " + num(t.bar) + ", " + num(t.upper) +
                          "]) must satisfy 0 < lower <= bar < upper"});
  return false;
}

bool marginsAreOrdered(const std::string& key, double bar, double upper, std::vector<Violation>& out) {
  if (bar >= 0.0 && bar < upper) return true;
  out.push_back({key, key + " ([" + num(bar) + ", " + num(upper) + "]) must satisfy 0 <= bar < upper"});
  return false;
}

bool herdingTripletsAreOrdered(const HerdingParams& h, std::vector<Violation>& out) {
  bool holds = tripletIsOrdered("herding.attacker_defender_triplet", h.attacker_defender, out);
  holds &= tripletIsOrdered("herding.defender_defender_triplet", h.defender_defender, out);
  holds &= tripletIsOrdered("herding.defender_obstacle_margins", h.defender_obstacle, out);
  holds &= marginsAreOrdered("herding.formation_obstacle_margins", h.formation_obstacle_bar_extra,
                             h.formation_obstacle_upper_extra, out);
  holds &= marginsAreOrdered("herding.attacker_obstacle_margins", h.attacker_obstacle_bar_extra,
                             h.attacker_obstacle_upper_extra, out);
  return holds;
}

// The arc formation needs two defenders, and each attacker's team as many.
bool everyAttackerHasATeam(const Scenario& s, std::vector<Violation>& out) {
  const int n = s.defenderCount();
  const int m = s.attackerCount();
  if (m == 1 && n < kMinimumTeamSize) {
    out.push_back({"defenders.positions", "defenders.positions has " + std::to_string(n) +
                                              " defender(s); the arc formation needs at least 2"});
    return false;
  }
  if (n < kMinimumTeamSize * m) {
    out.push_back({"defenders.positions",
                   "defenders.positions has " + std::to_string(n) + " defender(s) for " + std::to_string(m) +
                       " attackers; each attacker's arc needs a team of at least " + std::to_string(kMinimumTeamSize) +
                       " (N >= " + std::to_string(kMinimumTeamSize * m) + ")"});
    return false;
  }
  return true;
}

// Plain sanity first: later rules divide by these. False when one fails. With no attacker it stops
// there, before the rules that read attacker 0 and every rule after them.
bool sanityRulesHold(const Scenario& s, std::vector<Violation>& out) {
  nameIsGiven(s, out);
  bool sane = stepAndDurationArePositive(s, out);
  if (sane) durationCoversOneStep(s, out);
  sane &= areaRadiiArePositive(s, out);
  if (!attackersAreListed(s, out)) return false;
  sane &= attackerModelIsPositive(s, out);
  sane &= attackersAreWellFormed(s, out);
  sane &= defenderModelIsPositive(s, out);
  sane &= dynamicsArePositive(s, out);
  sane &= sensingIsAProbabilityModel(s.sensing, out);
  sane &= obstacleSizesArePositive(s, out);
  sane &= herdingScalarsArePositive(s.herding, out);
  sane &= trapEpsIsBelowRightAngle(s.herding, out);
  sane &= finiteTimeExponentIsBelowOne(s.herding, out);
  sane &= psiRateBoundIsNotNegative(s.herding, out);
  sane &= herdingTripletsAreOrdered(s.herding, out);
  sane &= everyAttackerHasATeam(s, out);
  return sane;
}

// The paper's conditions on a sane scenario, each a rule as above.

// Every later bound divides by v_d - v_a.
bool defendersOutrunTheAttacker(const Scenario& s, std::vector<Violation>& out) {
  const double v_a = s.attackerModel().max_speed;
  const double v_d = s.defenders.max_speed;
  if (v_d > v_a) return true;
  out.push_back({"defenders.max_speed", "defenders.max_speed (" + num(v_d) + ") must exceed " +
                                            attackerKey(s, 0, "max_speed") + " (" + num(v_a) + ")"});
  return false;
}

// Sec. VI: the gain k_d0 of the finite-time law.
void finiteTimeGainIsPositive(const Scenario& s, std::vector<Violation>& out) {
  const HerdingParams& h = s.herding;
  const double k_d0 = s.defenders.max_speed - s.attackerModel().max_speed - h.formation_radius * h.psi_prime_rate_max;
  if (!(k_d0 > 0.0)) {
    out.push_back({"herding.psi_prime_rate_max",
                   "k_d0 = defenders.max_speed - attacker.max_speed - herding.formation_radius * "
                   "herding.psi_prime_rate_max = " +
                       num(k_d0) + " must be positive (Sec. VI)"});
  }
}

// docs/paper.md E3: R_ad in [R_d^{a,m}, R_bar_d^a].
void formationRadiusIsInsideAttackerTriplet(const HerdingParams& h, std::vector<Violation>& out) {
  const double r_ad = h.formation_radius;
  const Triplet& ad = h.attacker_defender;
  if (r_ad < ad.lower || r_ad > ad.bar) {
    out.push_back({"herding.formation_radius",
                   "herding.formation_radius (" + num(r_ad) + ") must lie in [R_d^{a,m}, R_bar_d^a] = [" +
                       num(ad.lower) + ", " + num(ad.bar) +
                       "] of herding.attacker_defender_triplet so that sigma_dj^a = 1 in formation "
                       "(docs/paper.md E3)"});
  }
}

void attackerSensesDefenderRepulsion(const Scenario& s, std::vector<Violation>& out) {
  const double sensing = s.attackerModel().sensing_radius;
  const double upper = s.herding.attacker_defender.upper;
  if (sensing < upper) {
    const std::string key = attackerKey(s, 0, "sensing_radius");
    out.push_back({key, key + " (" + num(sensing) + ") must reach R_d^{a,u} (" + num(upper) + ")"});
  }
}

// docs/paper.md E8: two discs of radius rho_d need R_d^{d,m} >= 2 rho_d.
void defenderMinimumClearsTwoRadii(const Scenario& s, std::vector<Violation>& out) {
  const Triplet& dd = s.herding.defender_defender;
  if (dd.lower < 2.0 * s.defenders.radius) {
    out.push_back({"herding.defender_defender_triplet", "herding.defender_defender_triplet lower (" + num(dd.lower) +
                                                            ") must be at least 2 * defenders.radius (" +
                                                            num(2.0 * s.defenders.radius) + ") (docs/paper.md E8)"});
  }
}

// Assumption R_safe: R_safe >= 2 rho_d.
void safeMarginClearsTwoRadii(const Scenario& s, std::vector<Violation>& out) {
  const double safe_margin = s.herding.safe_margin;
  if (safe_margin < 2.0 * s.defenders.radius) {
    out.push_back({"herding.safe_margin", "herding.safe_margin (" + num(safe_margin) +
                                              ") must be at least 2 * defenders.radius (" +
                                              num(2.0 * s.defenders.radius) + ") (Assumption R_safe)"});
  }
}

void arcGoalsClearDefenderObstacleZones(const Scenario& s, std::vector<Violation>& out) {
  const HerdingParams& h = s.herding;
  if (h.defender_obstacle.upper >= h.safe_margin + s.defenders.radius) {
    out.push_back({"herding.defender_obstacle_margins",
                   "herding.defender_obstacle_margins upper (" + num(h.defender_obstacle.upper) +
                       ") must be below herding.safe_margin + defenders.radius (" +
                       num(h.safe_margin + s.defenders.radius) +
                       ") so that the goals on the arc lie outside the defenders' obstacle zones"});
  }
}

// docs/paper.md E7: Delta T_t >= (pi/2 - eps_s) R_ad / (v_d - v_a), the formation's largest turn.
void transitionTimeCoversTheTurn(const Scenario& s, std::vector<Violation>& out) {
  const HerdingParams& h = s.herding;
  const double v_a = s.attackerModel().max_speed;
  const double margin_time = (0.5 * kPi - h.trap_eps) * h.formation_radius / (s.defenders.max_speed - v_a);
  if (h.transition_time < margin_time) {
    out.push_back({"herding.transition_time", "herding.transition_time (" + num(h.transition_time) +
                                                  ") must be at least (pi/2 - eps_s) R_ad / (v_d - v_a) = " +
                                                  num(margin_time) + " (docs/paper.md E7)"});
  }
}

// Sec. V-D (docs/paper.md E7): rho_s >= v_a Delta T_t + v_a R_ad / (v_d - v_a).
void safeAreaHoldsTheTrappedAttacker(const Scenario& s, std::vector<Violation>& out) {
  const HerdingParams& h = s.herding;
  const double v_a = s.attackerModel().max_speed;
  const double rho_s_min = v_a * h.transition_time + v_a * h.formation_radius / (s.defenders.max_speed - v_a);
  if (s.safe_area.radius < rho_s_min) {
    out.push_back({"safe_area.radius", "safe_area.radius (" + num(s.safe_area.radius) +
                                           ") must be at least v_a Delta T_t + v_a R_ad / (v_d - v_a) = " +
                                           num(rho_s_min) + " (Sec. V-D)"});
  }
}

void safeAreaIsSeparatedFromProtectedArea(const Scenario& s, std::vector<Violation>& out) {
  const double gap = (s.safe_area.center - s.protected_area.center).norm();
  if (gap <= s.safe_area.radius + s.protected_area.radius) {
    out.push_back({"safe_area.center", "safe_area and protected_area overlap (centres " + num(gap) + " apart, radii " +
                                           num(s.safe_area.radius) + " and " + num(s.protected_area.radius) + ")"});
  }
}

void attackersStartOutsideProtectedArea(const Scenario& s, std::vector<Violation>& out) {
  for (std::size_t i = 0; i < s.attackers.size(); ++i) {
    if ((s.attackers[i].position - s.protected_area.center).norm() <= s.protected_area.radius) {
      const std::string key = attackerKey(s, i, "position");
      out.push_back({key, key + " starts inside the protected area"});
    }
  }
}

// The arc rules, for a team of `size` defenders.

double spreadInRadians(const HerdingParams& h) { return h.spread_deg * kPi / 180.0; }

// " (a team of S of N defenders for M attackers)"; empty for one attacker, whose messages name no team.
std::string teamNote(const Scenario& s, int size) {
  const int n = s.defenderCount();
  const int m = s.attackerCount();
  return m == 1 ? std::string()
                : " (a team of " + std::to_string(size) + " of " + std::to_string(n) + " defenders for " +
                      std::to_string(m) + " attackers)";
}

// Sec. IV: Delta >= Delta_min = (N-1) acos(1 - (R_d^{d,m})^2 / (2 (R_d^{a,m})^2)).
void spreadReachesMinimum(const Scenario& s, int size, std::vector<Violation>& out) {
  const HerdingParams& h = s.herding;
  const double spread_min = minimumSpread(size, h.defender_defender.lower, h.attacker_defender.lower);
  if (spreadInRadians(h) < spread_min) {
    out.push_back({"herding.spread_deg", "herding.spread_deg (" + num(h.spread_deg) + ") must be at least Delta_min (" +
                                             num(spread_min * 180.0 / kPi) + ") for " + std::to_string(size) +
                                             " defenders" + teamNote(s, size)});
  }
}

// Eq. (attackVectField3): Delta_S = sin(N Delta/(2N-2)) / sin(Delta/(2N-2)) is positive only for
// Delta < pi (2N-2)/N (docs/paper.md E1).
bool arcMagnitudeIsPositive(const Scenario& s, int size, std::vector<Violation>& out) {
  const HerdingParams& h = s.herding;
  const double spread_max = kPi * (2.0 * size - 2.0) / size;
  if (spreadInRadians(h) >= spread_max) {
    out.push_back({"herding.spread_deg", "herding.spread_deg (" + num(h.spread_deg) + ") must be below " +
                                             num(spread_max * 180.0 / kPi) +
                                             " so that the arc's repulsions add up (Delta_S > 0)" + teamNote(s, size)});
    return false;
  }
  return true;
}

// docs/paper.md G1: the neighbour chord 2 R_ad sin(Delta/(2N-2)) reaches R_d^{d,u}.
void neighbourChordClearsRepulsion(const Scenario& s, int size, std::vector<Violation>& out) {
  const HerdingParams& h = s.herding;
  const double chord = neighbourChord(size, spreadInRadians(h), h.formation_radius);
  const double upper = h.defender_defender.upper;
  if (chord < upper) {
    out.push_back({"herding.spread_deg", "herding.spread_deg (" + num(h.spread_deg) +
                                             ") gives a neighbour chord 2 R_ad sin(Delta/(2N-2)) = " + num(chord) +
                                             " below R_d^{d,u} (" + num(upper) +
                                             "): defenders in formation would repel each other (docs/paper.md G1)" +
                                             teamNote(s, size)});
  }
}

// The arc conditions hold for every team size the split of N defenders into M teams gives
// (one team of N for one attacker, with today's messages), team by team. False when a team's arc
// has no magnitude: the later rules then do not run.
bool everyTeamHasAnArc(const Scenario& s, std::vector<Violation>& out) {
  for (const int size : balancedTeamSizes(s.defenderCount(), s.attackerCount())) {
    spreadReachesMinimum(s, size, out);
    if (!arcMagnitudeIsPositive(s, size, out)) return false;
    neighbourChordClearsRepulsion(s, size, out);
  }
  return true;
}

// The obstacle rules, for one obstacle of the model and its key.

// Eq. (superQuadCont2): the exponent n converges (docs/paper.md G3).
bool obstacleExponentConverges(const ObstacleModel& o, const std::string& key, std::vector<Violation>& out) {
  if (std::isfinite(o.shape.n)) return true;
  out.push_back({key, key + ": the exponent n of Eq. (superQuadCont2) does not converge"});
  return false;
}

// Assumption obstacle_field: the obstacle's influence zone O^u stays clear of the safe area.
void obstacleClearOfSafeArea(const Scenario& s, const ObstacleModel& o, const std::string& key,
                             std::vector<Violation>& out) {
  if (!discClearOf(s.safe_area, o)) {
    out.push_back({key, key + " at [" + num(o.rect.center.x()) + ", " + num(o.rect.center.y()) +
                            "]: its influence zone O^u reaches the safe area (Assumption obstacle_field)"});
  }
}

// Assumption obstacle_field: the zone O^u of obstacle k overlaps that of no later obstacle.
void obstacleZoneClearOfLaterOnes(const HerdingModel& model, std::size_t k, std::vector<Violation>& out) {
  for (std::size_t l = k + 1; l < model.obstacles.size(); ++l) {
    if (levelSetsIntersect(model.obstacles[k], model.obstacles[l])) {
      out.push_back({obstacleKey(l), obstacleKey(l) + " and " + obstacleKey(k) +
                                         ": their influence zones O^u overlap (Assumption obstacle_field)"});
    }
  }
}

// docs/paper.md G4: R^{a,u} > R_bar^a in the attacker's triplet of the obstacle (R^{a,u} is capped at
// rho_a^s).
void attackerSensesPastObstacleBar(const Scenario& s, const ObstacleModel& o, const std::string& key,
                                   std::vector<Violation>& out) {
  const Triplet& ra = o.attacker_distances;
  if (!(ra.upper > ra.bar)) {
    const std::string sensing = attackerKey(s, 0, "sensing_radius");
    out.push_back({sensing, sensing + " (" + num(s.attackerModel().sensing_radius) + ") must exceed R_bar^a (" +
                                num(ra.bar) + ") of " + key + " (docs/paper.md G4)"});
  }
}

void attackersStartOutsideObstacle(const Scenario& s, const ObstacleModel& o, const std::string& key,
                                   std::vector<Violation>& out) {
  for (std::size_t i = 0; i < s.attackers.size(); ++i) {
    if (superEllipticDistance(o.shape, s.attackers[i].position) <= 0.0) {
      const std::string position = attackerKey(s, i, "position");
      out.push_back({position, position + " lies inside " + key});
    }
  }
}

void defendersStartOutsideObstacleMinimum(const Scenario& s, const ObstacleModel& o, const std::string& key,
                                          std::vector<Violation>& out) {
  for (int j = 0; j < s.defenderCount(); ++j) {
    if (superEllipticDistance(o.shape, s.defenders.positions[j]) <= o.defender_levels.lower) {
      out.push_back({"defenders.positions", "defenders.positions[" + std::to_string(j) + "] (" + defenderId(j) +
                                                ") lies inside " + key + "'s minimum distance"});
    }
  }
}

// Assumption (obstacle_field) and the attacker's model, obstacle by obstacle; an obstacle whose
// exponent does not converge gets no other rule.
void everyObstacleMeetsItsRules(const Scenario& s, const HerdingModel& model, std::vector<Violation>& out) {
  for (std::size_t k = 0; k < model.obstacles.size(); ++k) {
    const ObstacleModel& o = model.obstacles[k];
    const std::string key = obstacleKey(k);
    if (!obstacleExponentConverges(o, key, out)) continue;
    obstacleClearOfSafeArea(s, o, key, out);
    obstacleZoneClearOfLaterOnes(model, k, out);
    attackerSensesPastObstacleBar(s, o, key, out);
    attackersStartOutsideObstacle(s, o, key, out);
    defendersStartOutsideObstacleMinimum(s, o, key, out);
  }
}

// The largest push the attacker can feel inside an obstacle's zone: its own plus every obstacle
// whose zone overlaps it (an upper bound on |sum sigma F_ok^a|). Over the obstacles whose exponent
// converges; 0 for none.
double largestObstaclePush(const HerdingModel& model) {
  double largest_push = 0.0;
  for (std::size_t k = 0; k < model.obstacles.size(); ++k) {
    const ObstacleModel& o = model.obstacles[k];
    if (!std::isfinite(o.shape.n)) continue;
    double push = 1.0;
    for (std::size_t l = 0; l < model.obstacles.size(); ++l) {
      if (l == k) continue;
      const double reach = o.attacker_distances.upper + model.obstacles[l].attacker_distances.upper;
      if ((o.rect.center - model.obstacles[l].rect.center).norm() < reach) push += 1.0;
    }
    largest_push = std::max(largest_push, push);
  }
  return largest_push;
}

// docs/paper.md E1, E2: Delta_S > F_o, the largest obstacle push. Delta_S grows with the team: the
// smallest team feels the obstacles most.
void arcOutweighsObstaclePush(const Scenario& s, const HerdingModel& model, std::vector<Violation>& out) {
  if (model.obstacles.empty()) return;
  const HerdingParams& h = s.herding;
  const int smallest_team = balancedTeamSizes(s.defenderCount(), s.attackerCount()).front();
  const double arc = arcMagnitude(smallest_team, spreadInRadians(h));
  const double largest_push = largestObstaclePush(model);
  if (!(arc > largest_push)) {
    out.push_back({"herding.spread_deg",
                   "herding.spread_deg (" + num(h.spread_deg) + ") gives Delta_S = " + num(arc) +
                       ", which must exceed the largest obstacle push the attacker can feel (" + num(largest_push) +
                       ") (docs/paper.md E1, E2)" +
                       (s.attackerCount() == 1 ? std::string() : " for a team of " + std::to_string(smallest_team))});
  }
}

void defendersStartApart(const Scenario& s, std::vector<Violation>& out) {
  const double minimum = s.herding.defender_defender.lower;
  const int n = s.defenderCount();
  for (int j = 0; j < n; ++j) {
    for (int l = j + 1; l < n; ++l) {
      const double d = (s.defenders.positions[j] - s.defenders.positions[l]).norm();
      if (d <= minimum) {
        out.push_back({"defenders.positions", defenderId(j) + " and " + defenderId(l) + " start " + num(d) +
                                                  " apart, within R_d^{d,m} (" + num(minimum) + ")"});
      }
    }
  }
}

}  // namespace

std::vector<Violation> validateScenario(const Scenario& s) {
  std::vector<Violation> out;
  if (!sanityRulesHold(s, out)) return out;

  // The paper's conditions.
  if (!defendersOutrunTheAttacker(s, out)) return out;
  finiteTimeGainIsPositive(s, out);
  formationRadiusIsInsideAttackerTriplet(s.herding, out);
  attackerSensesDefenderRepulsion(s, out);
  defenderMinimumClearsTwoRadii(s, out);
  safeMarginClearsTwoRadii(s, out);
  arcGoalsClearDefenderObstacleZones(s, out);
  if (!everyTeamHasAnArc(s, out)) return out;
  transitionTimeCoversTheTurn(s, out);
  safeAreaHoldsTheTrappedAttacker(s, out);
  safeAreaIsSeparatedFromProtectedArea(s, out);
  attackersStartOutsideProtectedArea(s, out);

  // Obstacles: build their models and check Assumption (obstacle_field) and the attacker's model.
  const HerdingModel model = buildHerdingModel(s);
  everyObstacleMeetsItsRules(s, model, out);
  arcOutweighsObstaclePush(s, model, out);
  defendersStartApart(s, out);
  return out;
}

}  // namespace herding::core
