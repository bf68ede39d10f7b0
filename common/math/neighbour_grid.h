#pragma once
// A uniform grid over points in the plane: which points may lie within one cell size of a given
// point, and the closest pair, in time linear in the number of points (plus a sort). It replaces
// all-pairs loops over the defenders (repulsion, R_dd) so a step costs O(N), not O(N^2).

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "common/math/types.h"

namespace herding::core {

class NeighbourGrid {
 public:
  // Below this many points an all-pairs loop is cheaper than sorting them into cells (bench_core:
  // the paper scenario ran at 500k steps/s with grids, 850k without).
  static constexpr std::size_t kWorthFrom = 16;

  // Buckets the points with alive[i] into square cells of side `cell` (> 0). Buffers are kept
  // between calls: rebuilding every step allocates nothing once the team size is reached.
  void build(const std::vector<Vec2>& points, const std::vector<bool>& alive, double cell);

  // Every bucketed point whose cell touches the 3x3 cells round p, in ascending index order
  // (so sums over them are summed in the same order as a loop over all indices). Every bucketed
  // point within `cell` of p is among them.
  void candidates(const Vec2& p, std::vector<int>& out) const;

  // The smallest distance between two bucketed points, exact; the all-pairs loop runs only when
  // no two points are within one cell of each other. +infinity for fewer than two points.
  double closestPairDistance() const;

  double cell() const { return cell_; }

 private:
  using Key = std::pair<std::int64_t, std::int64_t>;
  Key keyOf(const Vec2& p) const;

  double cell_ = 1.0;
  const std::vector<Vec2>* points_ = nullptr;
  std::vector<std::pair<Key, int>> entries_;  // sorted by (cell, index)
};

}  // namespace herding::core
