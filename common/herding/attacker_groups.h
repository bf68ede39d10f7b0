#pragma once
// Attackers that travel together are herded as one group by one team (not in the paper, which
// herds one attacker; its authors' multi-swarm herding groups nearby attackers by a density
// clustering on position and gives each group one defender team). Every defender process computes
// the same groups from the same states, so no message is needed.
//
// A group's arc is the paper's arc grown round the group: the points at R_ad outside the group's
// convex hull whose outward normals span psi' + pi + [-Delta/2, Delta/2] (the hull's outer offset
// curve), its slots equally spaced along it; psi, psi' and F_o are taken at the members' centroid.
// Every member on the hull's rear side is then at R_ad from the slots next to it, as the paper's
// one attacker is, and pushed along psi. For one attacker it is the paper's arc. Slots the arc
// cannot take at a chord of at least R_d^{d,u} go on a second row behind it. Measured against
// other designs (one arc round the enclosing circle, arcs with a shared heading) in
// docs/evaluation.md, "Attackers that travel together".
#include <optional>
#include <vector>

#include "common/herding/herding_model.h"
#include "common/math/types.h"

namespace herding::core {

// The partition of the attackers into groups: DBSCAN (Ester et al., KDD 1996) on position with
// minPts = 1, i.e. the connected components of the graph "closer than join_distance" (single
// linkage): deterministic, whatever the order. Hysteresis: a link of the last partition holds up
// to split_distance, so a group does not flicker at the threshold. `previous`: the last result
// (empty: none). Returns, per attacker, its group's lead (the lowest index), -1 for one not in play.
std::vector<int> groupAttackers(const std::vector<Vec2>& positions, const std::vector<bool>& in_play,
                                const std::vector<int>& previous, const AttackerGrouping& rule);

// What one team herds: its attacker, or its group seen as one attacker.
struct HerdTarget {
  Vec2 position{0.0, 0.0};             // the members' centroid (psi and F_o are taken there)
  Vec2 velocity{0.0, 0.0};             // their mean velocity
  std::vector<Vec2> member_positions;  // a group's members, by index (empty for a lone attacker)
  std::vector<Vec2> member_velocities;
  double spread = 0.0;  // Delta of the arc
  int members = 0;
  int front = 0;                          // a group's slots on its arc; the others are on its second row
  std::optional<double> safe_entry_time;  // the team's T_s: the latest of its members' once all have one
};

// The target of the team of group `lead` (group_of: the groups) at this state: members, centroid,
// mean velocity and T_s; `front` is kept. A lone attacker is itself with the scenario's Delta,
// exactly (one-attacker runs stay the paper's, to the byte); a group's Delta is at least
// group_spread, so that the arc wraps round the sides of the group.
void updateHerdTarget(const DefenderModel& model, const std::vector<Vec2>& positions,
                      const std::vector<Vec2>& velocities, const std::vector<std::optional<double>>& safe_entry_time,
                      const std::vector<int>& group_of, int lead, HerdTarget& target);

// How many of a group's `team_size` slots go on its arc of length `arc_length`: `current` while its
// chord stays within [R_d^{d,u} (docs/paper.md G1), chord_max], else as many as give a chord of
// chord_target. Under chord_max an attacker cannot pass between two neighbours without both
// repelling it fully (chord_max / 2 < R_bar_d^a); with R_d^{d,u} neighbours in formation do not
// repel each other.
int groupFront(const DefenderModel& model, double arc_length, int team_size, int current);

// Slot `rank` (1..count) of a group's team at psi': the first `front` on the group's arc
// (groupArcGoal), the others on a second row second_row_gap further out (a reserve that keeps clear
// of the members and stops one that slips through the first row).
Vec2 groupSlotGoal(const DefenderModel& model, const std::vector<Vec2>& members, double psi_prime, double spread,
                   int rank, int count, int front);

// Slot `rank` (1..count) of a group's arc at psi': on the offset curve at R_ad round `members`
// (see above), rank 1 at normal psi' + pi - spread/2, equally spaced in arc length.
Vec2 groupArcGoal(const std::vector<Vec2>& members, double formation_radius, double psi_prime, double spread, int rank,
                  int count);

// The length of that arc.
double groupArcLength(const std::vector<Vec2>& members, double formation_radius, double psi_prime, double spread);

}  // namespace herding::core
