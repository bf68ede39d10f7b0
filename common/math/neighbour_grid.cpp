#include "common/math/neighbour_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace herding::core {

NeighbourGrid::Key NeighbourGrid::keyOf(const Vec2& p) const {
  return {static_cast<std::int64_t>(std::floor(p.x() / cell_)), static_cast<std::int64_t>(std::floor(p.y() / cell_))};
}

void NeighbourGrid::build(const std::vector<Vec2>& points, const std::vector<bool>& alive, double cell) {
  cell_ = cell;
  points_ = &points;
  entries_.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (alive[i]) entries_.emplace_back(keyOf(points[i]), static_cast<int>(i));
  }
  std::sort(entries_.begin(), entries_.end());
}

void NeighbourGrid::candidates(const Vec2& p, std::vector<int>& out) const {
  out.clear();
  const Key k = keyOf(p);
  // Cells are sorted by column, then row: the three cells of one column are one run.
  for (std::int64_t dx = -1; dx <= 1; ++dx) {
    const Key first{k.first + dx, k.second - 1};
    auto it = std::lower_bound(entries_.begin(), entries_.end(), std::make_pair(first, -1));
    for (; it != entries_.end() && it->first.first == k.first + dx && it->first.second <= k.second + 1; ++it) {
      out.push_back(it->second);
    }
  }
  std::sort(out.begin(), out.end());
}

double NeighbourGrid::closestPairDistance() const {
  double best = std::numeric_limits<double>::infinity();
  if (entries_.size() < 2) return best;
  const std::vector<Vec2>& pts = *points_;
  // Each pair of neighbouring cells once: a cell with itself and with the cells to its right and
  // above it (4 of its 8 neighbours).
  static constexpr std::int64_t kOffsets[4][2] = {{0, 1}, {1, -1}, {1, 0}, {1, 1}};
  for (std::size_t a = 0; a < entries_.size();) {
    std::size_t end = a;
    while (end < entries_.size() && entries_[end].first == entries_[a].first) ++end;
    for (std::size_t i = a; i < end; ++i) {
      for (std::size_t j = i + 1; j < end; ++j) {
        best = std::min(best, (pts[entries_[i].second] - pts[entries_[j].second]).norm());
      }
    }
    for (const auto& o : kOffsets) {
      const Key other{entries_[a].first.first + o[0], entries_[a].first.second + o[1]};
      auto it = std::lower_bound(entries_.begin(), entries_.end(), std::make_pair(other, -1));
      for (; it != entries_.end() && it->first == other; ++it) {
        for (std::size_t i = a; i < end; ++i) {
          best = std::min(best, (pts[entries_[i].second] - pts[it->second]).norm());
        }
      }
    }
    a = end;
  }
  if (best < cell_) return best;  // any closer pair would share or touch a cell: exact
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    for (std::size_t j = i + 1; j < entries_.size(); ++j) {
      best = std::min(best, (pts[entries_[i].second] - pts[entries_[j].second]).norm());
    }
  }
  return best;
}

}  // namespace herding::core
