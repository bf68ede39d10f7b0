#include "common/math/neighbour_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace herding::core {

std::int64_t NeighbourGrid::coordinate(double x, double origin, std::int64_t count) const {
  const double c = (x - origin) / cell_;
  if (!(c >= 0.0)) return -1;  // also NaN: outside
  if (c >= static_cast<double>(count)) return count;
  return static_cast<std::int64_t>(c);  // truncation is floor here, c >= 0
}

void NeighbourGrid::build(const std::vector<Vec2>& points, const std::vector<bool>& alive, double cell) {
  points_ = &points;
  members_.clear();
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -std::numeric_limits<double>::infinity();
  double max_y = max_x;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!alive[i] || !points[i].allFinite()) continue;
    members_.push_back(static_cast<int>(i));
    min_x = std::min(min_x, points[i].x());
    max_x = std::max(max_x, points[i].x());
    min_y = std::min(min_y, points[i].y());
    max_y = std::max(max_y, points[i].y());
  }
  const std::size_t n = members_.size();
  cell_ = cell;
  origin_x_ = n ? min_x : 0.0;
  origin_y_ = n ? min_y : 0.0;
  // Wider cells where the box would need more than the budget: exact all the same.
  const double budget = static_cast<double>(kCellsPerPoint * n + 64);
  const double width = n ? max_x - min_x : 0.0, height = n ? max_y - min_y : 0.0;
  if ((width / cell_ + 1.0) * (height / cell_ + 1.0) > budget) {
    // Solve (w/c + 1)(h/c + 1) <= budget for c, then nudge up against rounding.
    const double a = budget - 1.0, b = width + height, prod = width * height;
    cell_ = std::max(cell_, (b + std::sqrt(b * b + 4.0 * a * prod)) / (2.0 * a));
    while ((std::floor(width / cell_) + 1.0) * (std::floor(height / cell_) + 1.0) > budget) cell_ *= 1.0 + 1e-9;
  }
  if (std::isfinite(cell_)) {
    columns_ = static_cast<std::int64_t>(std::floor(width / cell_)) + 1;
    rows_ = static_cast<std::int64_t>(std::floor(height / cell_)) + 1;
  } else {  // points near the limits of double: one cell
    columns_ = rows_ = 1;
  }
  const std::size_t cells = static_cast<std::size_t>(columns_ * rows_);
  // A counting sort by cell, stable in index order: count into starts_[c], sum to each cell's end,
  // then fill from the back, which leaves starts_[c] at the cell's first member.
  starts_.assign(cells + 1, 0);
  cell_of_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& p = points[static_cast<std::size_t>(members_[k])];
    const std::int64_t cx = std::clamp<std::int64_t>(coordinate(p.x(), origin_x_, columns_), 0, columns_ - 1);
    const std::int64_t cy = std::clamp<std::int64_t>(coordinate(p.y(), origin_y_, rows_), 0, rows_ - 1);
    cell_of_[k] = static_cast<std::uint32_t>(index(cx, cy));
    ++starts_[cell_of_[k]];
  }
  for (std::size_t c = 1; c < cells; ++c) starts_[c] += starts_[c - 1];
  starts_[cells] = static_cast<std::uint32_t>(n);
  scratch_.resize(n);
  sorted_cells_.resize(n);
  for (std::size_t k = n; k-- > 0;) {
    const std::uint32_t slot = --starts_[cell_of_[k]];
    scratch_[slot] = members_[k];
    sorted_cells_[slot] = cell_of_[k];
  }
  members_.swap(scratch_);
  cell_of_.swap(sorted_cells_);
}

void NeighbourGrid::candidates(const Vec2& p, std::vector<int>& out) const {
  out.clear();
  if (members_.empty()) return;
  const std::int64_t cx = coordinate(p.x(), origin_x_, columns_);
  const std::int64_t cy = coordinate(p.y(), origin_y_, rows_);
  // Column-major cells: the (up to) three cells of one column are one run of members_.
  const std::int64_t y0 = std::max<std::int64_t>(cy - 1, 0), y1 = std::min(cy + 1, rows_ - 1);
  if (y0 > y1) return;
  for (std::int64_t x = std::max<std::int64_t>(cx - 1, 0); x <= std::min(cx + 1, columns_ - 1); ++x) {
    out.insert(out.end(), cellBegin(x, y0), cellEnd(x, y1));
  }
  // A few points each: insertion sort (std::sort's set-up costs more here).
  for (std::size_t i = 1; i < out.size(); ++i) {
    const int v = out[i];
    std::size_t j = i;
    for (; j > 0 && out[j - 1] > v; --j) out[j] = out[j - 1];
    out[j] = v;
  }
}

double NeighbourGrid::closestPairDistance() const {
  double best = std::numeric_limits<double>::infinity();
  if (members_.size() < 2) return best;
  const std::vector<Vec2>& pts = *points_;
  auto closer = [&](const int* i_begin, const int* i_end, const int* j_begin, const int* j_end) {
    for (const int* i = i_begin; i != i_end; ++i) {
      for (const int* j = j_begin; j != j_end; ++j) best = std::min(best, (pts[*i] - pts[*j]).norm());
    }
  };
  // Each pair of neighbouring cells once: a cell with itself and with the cells above it and to
  // its right (4 of its 8 neighbours).
  static constexpr std::int64_t kOffsets[4][2] = {{0, 1}, {1, -1}, {1, 0}, {1, 1}};
  // The non-empty cells in order: members_ is sorted by cell, cell_of_ holds their cells.
  for (std::size_t k = 0; k < members_.size();) {
    const std::int64_t c = cell_of_[k];
    const std::int64_t x = c / rows_, y = c % rows_;
    const int* begin = cellBegin(x, y);
    const int* end = cellEnd(x, y);
    for (const int* i = begin; i != end; ++i) closer(i, i + 1, i + 1, end);
    for (const auto& o : kOffsets) {
      const std::int64_t ox = x + o[0], oy = y + o[1];
      if (ox < columns_ && oy >= 0 && oy < rows_) closer(begin, end, cellBegin(ox, oy), cellEnd(ox, oy));
    }
    k += static_cast<std::size_t>(end - begin);
  }
  if (best < cell_) return best;  // any closer pair would share or touch a cell: exact
  for (std::size_t i = 0; i < members_.size(); ++i) {
    for (std::size_t j = i + 1; j < members_.size(); ++j) {
      best = std::min(best, (pts[members_[i]] - pts[members_[j]]).norm());
    }
  }
  return best;
}

}  // namespace herding::core
