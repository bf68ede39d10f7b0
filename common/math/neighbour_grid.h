#pragma once
// A uniform grid over points in the plane: which points may lie within one cell size of a given
// point, and the closest pair, in time linear in the number of points. It replaces all-pairs
// loops over the defenders (repulsion, R_dd) so a step costs O(N), not O(N^2).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/math/types.h"

namespace herding::core {

class NeighbourGrid {
 public:
  // Below this many points an all-pairs loop is cheaper than a grid (docs/performance.md,
  // "Neighbour grid").
  static constexpr std::size_t kWorthFrom = 16;
  // The grid spans the points' bounding box with at most this many cells per point (plus a few):
  // where the points spread farther the cells grow (cell() >= the side asked for), which keeps
  // every answer exact and a build O(N).
  static constexpr std::size_t kCellsPerPoint = 16;

  // Buckets the points with alive[i] into square cells of side `cell` (> 0) or wider (above).
  // Buffers are kept between calls: rebuilding every step allocates nothing once the team size
  // is reached.
  void build(const std::vector<Vec2>& points, const std::vector<bool>& alive, double cell);

  // Every bucketed point whose cell touches the 3x3 cells round p, in ascending index order
  // (so sums over them are summed in the same order as a loop over all indices). Every bucketed
  // point within `cell()` of p is among them.
  void candidates(const Vec2& p, std::vector<int>& out) const;

  // The smallest distance between two bucketed points, exact; the all-pairs loop runs only when
  // no two points are within one cell of each other. +infinity for fewer than two points.
  double closestPairDistance() const;

  double cell() const { return cell_; }

 private:
  // The cell coordinate of x along one axis from `origin`, clamped to [-1, count] so that far
  // points stay representable (-1 and count are outside the grid: empty).
  std::int64_t coordinate(double x, double origin, std::int64_t count) const;
  // The points of cell (cx, cy), ascending: [begin, end) of members_.
  const int* cellBegin(std::int64_t cx, std::int64_t cy) const { return members_.data() + starts_[index(cx, cy)]; }
  const int* cellEnd(std::int64_t cx, std::int64_t cy) const { return members_.data() + starts_[index(cx, cy) + 1]; }
  std::size_t index(std::int64_t cx, std::int64_t cy) const { return static_cast<std::size_t>(cx * rows_ + cy); }

  double cell_ = 1.0;
  const std::vector<Vec2>* points_ = nullptr;
  double origin_x_ = 0.0, origin_y_ = 0.0;
  std::int64_t columns_ = 0, rows_ = 0;
  std::vector<std::uint32_t> starts_;        // per cell (column-major) its first member; one past the end last
  std::vector<int> members_;                 // the bucketed points, by cell, ascending within a cell
  std::vector<std::uint32_t> cell_of_;       // the cell of each of members_
  std::vector<int> scratch_;                 // scratch of build: members_ being sorted
  std::vector<std::uint32_t> sorted_cells_;  // and their cells
};

}  // namespace herding::core
