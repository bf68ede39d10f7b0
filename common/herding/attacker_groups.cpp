#include "common/herding/attacker_groups.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/herding/arc_formation.h"

namespace herding::core {

namespace {

int findRoot(const std::vector<int>& parent, int a) {
  while (parent[static_cast<std::size_t>(a)] != a) a = parent[static_cast<std::size_t>(a)];
  return a;
}

// Normal angles per polyline piece: fine enough that the polyline is within 0.1 mm of the circle
// pieces of radius R_ad (sagitta R (1 - cos(dtheta / 2)) <= 1.2 mm for dtheta = 240 deg / 32).
constexpr int kCurvePieces = 32;
constexpr int kSwitchSearch = 16;  // sub-steps of a piece where the support point changes

// The member farthest along u (the first on a tie): the hull's support point for the normal u.
std::size_t supportPoint(const std::vector<Vec2>& members, const Vec2& u) {
  std::size_t best = 0;
  for (std::size_t m = 1; m < members.size(); ++m) {
    if (members[m].dot(u) > members[best].dot(u)) best = m;
  }
  return best;
}

// The offset curve as a polyline, from normal psi' + pi - spread/2 to psi' + pi + spread/2. Where the
// support point changes between two normals, the piece is searched finely for every change, and
// each adds the straight piece that runs parallel to the hull's edge at `radius`.
void offsetCurve(const std::vector<Vec2>& members, double radius, double psi_prime, double spread,
                 std::vector<Vec2>& curve) {
  curve.clear();
  // The normals by rotation (a few sincos per curve, not one per piece).
  const double first = arcAngle(psi_prime, -0.5 * spread);
  const double step = spread / kCurvePieces;
  Vec2 u = unitFromAngle(first);
  const Vec2 turn = unitFromAngle(step);
  const auto rotate = [](const Vec2& v, const Vec2& by) {
    return Vec2(by.x() * v.x() - by.y() * v.y(), by.y() * v.x() + by.x() * v.y());
  };
  std::size_t support = supportPoint(members, u);
  curve.push_back(members[support] + radius * u);
  for (int k = 1; k <= kCurvePieces; ++k) {
    const Vec2 next = rotate(u, turn);
    if (supportPoint(members, next) != support) {
      const Vec2 fine = unitFromAngle(step / kSwitchSearch);
      Vec2 v = u;
      for (int f = 1; f <= kSwitchSearch; ++f) {
        v = f == kSwitchSearch ? next : rotate(v, fine);
        const std::size_t s = supportPoint(members, v);
        if (s == support) continue;
        const Vec2 edge = members[s] - members[support];
        Vec2 normal = unitOrZero(Vec2(edge.y(), -edge.x()));
        if (normal.dot(v) < 0.0) normal = -normal;
        curve.push_back(members[support] + radius * normal);
        curve.push_back(members[s] + radius * normal);
        support = s;
      }
    }
    u = next;
    curve.push_back(members[support] + radius * u);
  }
}

double polylineLength(const std::vector<Vec2>& curve) {
  double length = 0.0;
  for (std::size_t k = 1; k < curve.size(); ++k) length += (curve[k] - curve[k - 1]).norm();
  return length;
}

}  // namespace

std::vector<int> groupAttackers(const std::vector<Vec2>& positions, const std::vector<bool>& in_play,
                                const std::vector<int>& previous, const AttackerGrouping& rule) {
  const std::size_t m = positions.size();
  std::vector<int> parent(m);
  std::iota(parent.begin(), parent.end(), 0);
  const bool has_previous = previous.size() == m;
  for (std::size_t a = 0; a < m; ++a) {
    if (!in_play[a]) continue;
    for (std::size_t b = a + 1; b < m; ++b) {
      if (!in_play[b]) continue;
      const double distance = (positions[a] - positions[b]).norm();
      const bool were_linked = has_previous && previous[a] >= 0 && previous[a] == previous[b];
      if (distance >= (were_linked ? rule.split_distance : rule.join_distance)) continue;
      const int ra = findRoot(parent, static_cast<int>(a));
      const int rb = findRoot(parent, static_cast<int>(b));
      parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);  // the root is the lowest index
    }
  }
  std::vector<int> lead(m, -1);
  for (std::size_t a = 0; a < m; ++a) {
    if (in_play[a]) lead[a] = findRoot(parent, static_cast<int>(a));
  }
  return lead;
}

void updateHerdTarget(const DefenderModel& model, const std::vector<Vec2>& positions,
                      const std::vector<Vec2>& velocities, const std::vector<std::optional<double>>& safe_entry_time,
                      const std::vector<int>& group_of, int lead, HerdTarget& t) {
  const std::size_t l = static_cast<std::size_t>(lead);
  t.member_positions.clear();
  t.member_velocities.clear();
  t.safe_entry_time = safe_entry_time[l];
  t.spread = model.spread;
  for (std::size_t a = 0; a < positions.size(); ++a) {
    if (a != l && group_of[a] != lead) continue;
    t.member_positions.push_back(positions[a]);
    t.member_velocities.push_back(velocities[a]);
    if (!safe_entry_time[a]) {
      t.safe_entry_time.reset();
    } else if (t.safe_entry_time) {
      t.safe_entry_time = std::max(*t.safe_entry_time, *safe_entry_time[a]);
    }
  }
  t.members = static_cast<int>(t.member_positions.size());
  if (t.members <= 1) {
    t.position = positions[l];
    t.velocity = velocities[l];
    t.members = 1;
    t.member_positions.clear();
    t.member_velocities.clear();
    return;
  }
  t.position = Vec2::Zero();
  t.velocity = Vec2::Zero();
  for (int k = 0; k < t.members; ++k) {
    t.position += t.member_positions[static_cast<std::size_t>(k)];
    t.velocity += t.member_velocities[static_cast<std::size_t>(k)];
  }
  t.position /= static_cast<double>(t.members);
  t.velocity /= static_cast<double>(t.members);
  t.spread = std::max(model.spread, model.grouping.group_spread);
}

int groupFront(const DefenderModel& model, double arc_length, int team_size, int current) {
  const auto chord = [&](int front) { return front < 2 ? 0.0 : arc_length / static_cast<double>(front - 1); };
  const double least = model.defender_triplet.upper;
  if (current >= 2 && current <= team_size && chord(current) >= least && chord(current) <= model.grouping.chord_max) {
    return current;
  }
  const int wanted = 1 + static_cast<int>(std::floor(arc_length / model.grouping.chord_target));
  return std::clamp(wanted, std::min(team_size, 2), team_size);
}

Vec2 groupSlotGoal(const DefenderModel& model, const std::vector<Vec2>& members, double psi_prime, double spread,
                   int rank, int count, int front) {
  if (rank <= front) return groupArcGoal(members, model.formation_radius, psi_prime, spread, rank, front);
  return groupArcGoal(members, model.formation_radius + model.grouping.second_row_gap, psi_prime, spread, rank - front,
                      count - front);
}

double groupArcLength(const std::vector<Vec2>& members, double formation_radius, double psi_prime, double spread) {
  thread_local std::vector<Vec2> curve;  // no allocation per step
  offsetCurve(members, formation_radius, psi_prime, spread, curve);
  return polylineLength(curve);
}

Vec2 groupArcGoal(const std::vector<Vec2>& members, double formation_radius, double psi_prime, double spread, int rank,
                  int count) {
  thread_local std::vector<Vec2> curve;
  offsetCurve(members, formation_radius, psi_prime, spread, curve);
  if (count < 2) return curve[curve.size() / 2];
  const double wanted = polylineLength(curve) * static_cast<double>(rank - 1) / static_cast<double>(count - 1);
  double walked = 0.0;
  for (std::size_t k = 1; k < curve.size(); ++k) {
    const double piece = (curve[k] - curve[k - 1]).norm();
    if (walked + piece >= wanted && piece > 0.0) {
      return curve[k - 1] + ((wanted - walked) / piece) * (curve[k] - curve[k - 1]);
    }
    walked += piece;
  }
  return curve.back();
}

}  // namespace herding::core
