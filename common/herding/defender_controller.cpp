#include "common/herding/defender_controller.h"
#include "common/herding/dynamics_governor.h"

#include <algorithm>
#include <cmath>

#include "common/herding/arc_formation.h"
#include "common/herding/formation_field.h"
#include "common/math/angles.h"

namespace herding::core {

const char* toString(DefenderMode mode) {
  switch (mode) {
    case DefenderMode::kHold: return "hold";
    case DefenderMode::kTrack: return "track";
    case DefenderMode::kAvoid: return "avoid";
  }
  return "unknown";
}

// Eq. (formationHeadAngle2), docs/paper.md E6.
double trapRotation(double time, std::optional<double> safe_entry_time, double transition_time, double trap_eps) {
  if (!safe_entry_time) return 0.0;
  const double progress = std::clamp((time - *safe_entry_time) / transition_time, 0.0, 1.0);
  return (0.5 * kPi - trap_eps) * progress;
}

// Eq. (formationHeadAngle2).
double formationHeading(const HerdingModel& model, const Vec2& r_a, double time,
                        std::optional<double> safe_entry_time) {
  const Vec2 f = formationField(model.obstacles, model.safe_area.center, model.protected_zone, r_a).field;
  return std::atan2(f.y(), f.x()) +
         trapRotation(time, safe_entry_time, model.defender.transition_time, model.defender.trap_eps);
}

// Eq. (desired_psi_dash), docs/paper.md E2.
double formationPsiPrime(const HerdingModel& model, const Vec2& r_a, double time, std::optional<double> safe_entry_time,
                         int count, double* psi_out) {
  const double psi = formationHeading(model, r_a, time, safe_entry_time);
  if (psi_out) *psi_out = psi;
  const Vec2 push = attackerObstaclePush(model.obstacles, r_a, model.attacker.sensing_radius).sum;
  const double magnitude = push.norm();
  if (magnitude == 0.0) return psi;
  return solvePsiPrime(psi, magnitude, std::atan2(push.y(), push.x()), arcMagnitude(count, model.defender.spread));
}

// Eq. (desired_psi_dash), docs/paper.md E2, at the target's centre.
double targetPsiPrime(const HerdingModel& model, const HerdTarget& target, double time, int count, double shift,
                      double* psi_out) {
  const bool now = shift == 0.0;  // the exact arithmetic of formationPsiPrime: one-attacker runs keep their bytes
  const Vec2 r_a = now ? target.position : Vec2(target.position + shift * target.velocity);
  const double psi = formationHeading(model, r_a, now ? time : time + shift, target.safe_entry_time);
  if (psi_out) *psi_out = psi;
  const Vec2 push = attackerObstaclePush(model.obstacles, r_a, model.attacker.sensing_radius).sum;
  const double magnitude = push.norm();
  if (magnitude == 0.0) return psi;
  return solvePsiPrime(psi, magnitude, std::atan2(push.y(), push.x()), arcMagnitude(count, target.spread));
}

// psi' and its rate: a central difference of psi' along the target's motion (docs/paper.md E2).
TargetHeading targetHeading(const HerdingModel& model, const HerdTarget& target, double time, int count,
                            bool bound_rate) {
  TargetHeading out;
  const DefenderModel& d = model.defender;
  out.psi_prime = targetPsiPrime(model, target, time, count, 0.0, &out.psi);
  const double h = d.rate_step;
  out.psi_prime_ahead = targetPsiPrime(model, target, time, count, h, nullptr);
  out.psi_prime_behind = targetPsiPrime(model, target, time, count, -h, nullptr);
  out.psi_prime_rate = wrapPi(out.psi_prime_ahead - out.psi_prime_behind) / (2.0 * h);
  if (bound_rate) out.psi_prime_rate = std::clamp(out.psi_prime_rate, -d.psi_prime_rate_max, d.psi_prime_rate_max);
  return out;
}

void TeamHeadings::reset(std::size_t teams) {
  headings_.resize(teams);
  known_.assign(teams, false);
}

const TargetHeading& TeamHeadings::of(const HerdingModel& model, const DefenderObservation& obs, const TeamPlan& plan,
                                      int attacker) {
  const std::size_t a = static_cast<std::size_t>(attacker);
  if (!known_[a]) {
    // Several attackers (not in the paper): |psi'_dot| <= psi'_dot_max, the bound Sec. VI's k_d0
    // assumes. Teams that jostle can push an attacker through r_s before its T_s, where F^f turns
    // arbitrarily fast: the goal's speed R_ad psi'_dot then reached 38 m/s (3.2% / 7.2% of layouts
    // with 2 / 3 attackers saturated v_max_d). One attacker keeps the paper's unbounded rate, so its
    // runs stay what they were, to the byte.
    // So do robots that see through noise or delay or move other than as single integrators: their
    // trap orbit wanders near r_s, where F^f turns arbitrarily fast (the bound they are held to).
    const bool bound_rate = obs.attacker_positions.size() > 1 || model.defender.bound_psi_prime_rate;
    headings_[a] = targetHeading(model, plan.target[a], obs.time, plan.team_size[a], bound_rate);
    known_[a] = true;
  }
  return headings_[a];
}

Vec2 targetGoal(const HerdingModel& model, const HerdTarget& target, double psi_prime, int rank, int count) {
  if (target.members > 1) {
    return groupSlotGoal(model.defender, target.member_positions, psi_prime, target.spread, rank, count, target.front);
  }
  return goalPosition(target.position, model.defender.formation_radius,
                      arcAngle(psi_prime, arcOffset(rank, count, target.spread)));
}

// Eq. (defendCombVectField1), docs/paper.md E4.
DefenderField defenderField(const HerdingModel& model, const Vec2& r_dj, const Vec2& r_gj,
                            const std::vector<Vec2>& defenders, const std::vector<bool>& alive, int self,
                            const std::vector<int>* neighbours) {
  double keep = 1.0;
  bool near_obstacle = false;
  Vec2 repulsion = Vec2::Zero();
  for (const ObstacleModel& o : model.obstacles) {
    if (!withinReach(o, o.defender_reach, r_dj)) continue;
    const double sigma = blend(superEllipticDistance(o.shape, r_dj), o.defender_levels);
    if (sigma <= 0.0) continue;
    keep *= 1.0 - sigma;
    near_obstacle = true;
    // Eq. (defendRepulsField1): phi_ok^{dj,gj} is Eq. (fieldAngle) with r_gj in place of r_s.
    const double phi = repulsiveFieldAngle(o.shape, r_dj, targetBearing(o.shape, r_gj));
    repulsion += sigma * unitFromAngle(phi);
  }
  const Triplet& triplet = model.defender.defender_triplet;
  auto repel = [&](int l) {
    if (l == self || !alive[l]) return;
    const Vec2 away = r_dj - defenders[l];
    const double distance = away.norm();
    if (distance >= triplet.upper) return;
    const double sigma = blend(distance, triplet);
    keep *= 1.0 - sigma;
    repulsion += sigma * unitOrZero(away);  // Eq. (defendRepulsField2)
  };
  if (neighbours) {
    for (int l : *neighbours) repel(l);
  } else {
    for (int l = 0; l < static_cast<int>(defenders.size()); ++l) repel(l);
  }
  const bool conflict = keep < 1.0;
  // Eq. (defendAttractField1).
  return {keep * unitOrZero(r_gj - r_dj) + repulsion, conflict, near_obstacle};
}

// Safe approach, this project's remedy for docs/paper.md G6: close to the attacker a defender flows round it towards
// its goal (the field angle of Eq. (fieldAngle) for a circle round r_a), tilted outwards so that the attacker, which
// flees it at full speed, cannot close in. Blended like the other repulsions, never active in formation (the zone ends
// inside R_ad).
static DefenderField withAttackerDetour(const HerdingModel& model, DefenderField f, const Vec2& r_dj, const Vec2& r_gj,
                                        const Vec2& r_a) {
  const Triplet& t = model.defender.attacker_avoidance;
  const double distance = (r_dj - r_a).norm();
  if (distance >= t.upper) return f;
  const double sigma = blend(distance, t);
  SuperEllipse circle;
  circle.center = r_a;
  const Vec2 round = unitFromAngle(repulsiveFieldAngle(circle, r_dj, targetBearing(circle, r_gj)));
  const Vec2 detour = unitOrZero(round + 0.5 * unitOrZero(r_dj - r_a));
  f.field = (1.0 - sigma) * f.field + sigma * detour;
  f.conflict = true;
  f.detour = true;
  return f;
}

Vec2 arcGoal(const HerdingModel& model, const Vec2& r_a, double time, std::optional<double> safe_entry_time, int rank,
             int count) {
  const double psi_prime = formationPsiPrime(model, r_a, time, safe_entry_time, count);
  return goalPosition(r_a, model.defender.formation_radius,
                      arcAngle(psi_prime, arcOffset(rank, count, model.defender.spread)));
}

Vec2 arcGoal(const HerdingModel& model, const HerdTarget& target, double time, int rank, int count) {
  return targetGoal(model, target, targetPsiPrime(model, target, time, count, 0.0, nullptr), rank, count);
}

// Several attackers (not in the paper): a defender keeps clear of every attacker but its own, as
// it does of other defenders (a blend to a unit push away inside the detour zone), so a team that
// passes another team's attacker, or shares S with it, does not touch it (R_ad) nor herd it.
static DefenderField withOtherAttackers(const HerdingModel& model, DefenderField f, const Vec2& r_dj,
                                        const DefenderObservation& obs, const TeamPlan& plan, int own) {
  const Triplet& t = model.defender.attacker_avoidance;
  for (std::size_t b = 0; b < obs.attacker_positions.size(); ++b) {
    if (static_cast<int>(b) == own || plan.group_of[b] == own || !obs.attacker_alive[b]) continue;
    const Vec2 away = r_dj - obs.attacker_positions[b];
    const double distance = away.norm();
    if (distance >= t.upper) continue;
    const double sigma = blend(distance, t);
    f.field = (1.0 - sigma) * f.field + sigma * unitOrZero(away);
    f.conflict = true;
  }
  return f;
}

// Robots that cannot turn or brake at once (not in the paper, docs/architecture.md "Dynamics and
// sensing"): `velocity` cut to what the model can clear of obstacles. A double integrator brakes
// for the other defenders too (off R_bar_d^d, where Eq. (defendRepulsField2) is in full) and for
// the attackers (off R_d^{a,m} + 0.1 m, short of R_ad). Unicycles brake at once, so only obstacles
// bound them (docs/evaluation.md has why). Single integrators are never bounded.
static Vec2 withinWhatTheModelClears(const HerdingModel& m, const DefenderObservation& obs, int index, Vec2 velocity) {
  const DefenderModel& d = m.defender;
  if (d.dynamics.isSingleIntegrator()) return velocity;
  const Vec2& self = obs.defender_positions[static_cast<std::size_t>(index)];
  velocity = boundApproachSpeed(velocity, self, m.obstacles, d.obstacle_clear_reach, d.dynamics);
  if (d.dynamics.model != DynamicsModel::kDoubleIntegrator) return velocity;
  velocity = boundRelativeApproach(velocity, self, obs.defender_positions, obs.defender_velocities, obs.defender_alive,
                                   index, d.defender_triplet.bar, d.obstacle_clear_reach, d.dynamics);
  return boundRelativeApproach(velocity, self, obs.attacker_positions, obs.attacker_velocities, obs.attacker_alive, -1,
                               d.attacker_keep_off, d.obstacle_clear_reach, d.dynamics);
}

DefenderController::DefenderController(const HerdingModel& model, int index) : model_(&model), index_(index) {}

DefenderCommand DefenderController::command(const DefenderObservation& obs, const TeamPlan& plan,
                                            const NeighbourGrid* neighbours, TeamHeadings* headings) {
  const HerdingModel& m = *model_;
  const DefenderModel& d = m.defender;
  DefenderCommand out;
  const Vec2& self = obs.defender_positions[index_];
  out.goal = self;

  // Assumption 1, docs/paper.md G2: no team until its attacker has entered SZ (TeamCoordinator).
  const int attacker = plan.attacker_of[static_cast<std::size_t>(index_)];
  if (attacker < 0) return out;
  const std::size_t a = static_cast<std::size_t>(attacker);
  const int count = plan.team_size[a];
  const int rank = plan.rank[static_cast<std::size_t>(index_)];
  // The team's attacker, or its group as one attacker (attacker_groups.h).
  const HerdTarget& target = plan.target[a];
  const Vec2& r_a = target.position;
  const Vec2& v_a = target.velocity;

  if (!headings) {
    own_headings_.reset(plan.team_size.size());
    headings = &own_headings_;
  }
  const TargetHeading& heading = headings->of(m, obs, plan, attacker);
  out.psi = heading.psi;
  out.psi_prime = heading.psi_prime;
  out.psi_prime_rate = heading.psi_prime_rate;
  const double h = d.rate_step;
  const double ahead = heading.psi_prime_ahead;
  const double behind = heading.psi_prime_behind;

  Vec2 goal_velocity;
  if (target.members == 1) {
    const double alpha = arcAngle(out.psi_prime, arcOffset(rank, count, target.spread));
    const ArcSlot slot = arcSlot(r_a, v_a, d.formation_radius, alpha, out.psi_prime_rate);
    out.goal = slot.position;
    goal_velocity = slot.velocity;
  } else {
    // A group's slot moves with its members and psi': a central difference of the slot (Eq. desiredDefVel
    // in closed form holds for one attacker only), bounded by the paper's bound on |r_g_dot|,
    // v_a + R_ad psi'_dot_max = v_max_d - k_d0, so that with |v^0| <= k_d0 the command stays in v_max_d.
    out.goal = groupSlotGoal(d, target.member_positions, out.psi_prime, target.spread, rank, count, target.front);
    moved_.resize(target.member_positions.size());
    for (std::size_t k = 0; k < moved_.size(); ++k)
      moved_[k] = target.member_positions[k] + h * target.member_velocities[k];
    const Vec2 goal_ahead = groupSlotGoal(d, moved_, ahead, target.spread, rank, count, target.front);
    for (std::size_t k = 0; k < moved_.size(); ++k)
      moved_[k] = target.member_positions[k] - h * target.member_velocities[k];
    const Vec2 goal_behind = groupSlotGoal(d, moved_, behind, target.spread, rank, count, target.front);
    goal_velocity = (goal_ahead - goal_behind) / (2.0 * h);
    const double bound = d.max_speed - d.gains.k_d0;
    if (goal_velocity.norm() > bound) goal_velocity *= bound / goal_velocity.norm();
  }

  const std::vector<int>* nearby = nullptr;
  if (neighbours && neighbours->cell() >= d.defender_triplet.upper) {
    neighbours->candidates(self, nearby_);
    nearby = &nearby_;
  }
  // Every defender, of every team, is avoided (Eq. defendCombVectField1 over all of them).
  DefenderField field = defenderField(m, self, out.goal, obs.defender_positions, obs.defender_alive, index_, nearby);
  if (d.approach == Approach::kSafe) {
    if (target.members == 1) {
      field = withAttackerDetour(m, field, self, out.goal, obs.attacker_positions[a]);
    } else {  // round every member of the group
      for (std::size_t b = 0; b < obs.attacker_positions.size(); ++b) {
        if (plan.group_of[b] == attacker)
          field = withAttackerDetour(m, field, self, out.goal, obs.attacker_positions[b]);
      }
    }
  }
  if (obs.attacker_positions.size() > 1) field = withOtherAttackers(m, field, self, obs, plan, attacker);
  const Vec2 v0 = finiteTimeVelocity(self - out.goal, field.field, d.gains);
  // Eq. (defendCont1).
  if (field.conflict) {
    out.mode = DefenderMode::kAvoid;
    out.velocity = v0;
    // Safe approach (this project's remedy for docs/paper.md G6), not in the paper: the detour round the attacker is a
    // flow in the attacker's frame, so the attacker's velocity is added (unless an obstacle is near: its repulsion must
    // not be overridden; neighbours in the detour all move with the attacker, so their spacing is unchanged). Without
    // it a defender in front of the fleeing attacker only kept pace and never got round: the arc formed on the wrong
    // side and pushed the attacker away from S (27.6% of layouts never herded; docs/evaluation.md).
    if (field.detour && !field.near_obstacle) out.velocity += v_a;
  } else {
    out.mode = DefenderMode::kTrack;
    out.velocity = goal_velocity + v0;
  }
  out.velocity = withinWhatTheModelClears(m, obs, index_, out.velocity);
  return out;
}

}  // namespace herding::core
