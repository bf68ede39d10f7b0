#include "common/math/min_cost_assignment.h"

#include <limits>

namespace herding::core {

// Kuhn-Munkres with row and column potentials u, v (reduced costs c - u - v >= 0), adding one row
// at a time along a shortest augmenting path (Dijkstra over reduced costs).
std::vector<int> minimumCostAssignment(const std::vector<std::vector<double>>& cost) {
  const int n = static_cast<int>(cost.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // 1-based with a virtual column 0 that holds the row being added.
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<int> row_of(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    row_of[0] = i;
    int column = 0;
    std::vector<double> reach(n + 1, kInf);
    std::vector<bool> used(n + 1, false);
    do {
      used[column] = true;
      const int row = row_of[column];
      double delta = kInf;
      int next = 0;
      for (int k = 1; k <= n; ++k) {
        if (used[k]) continue;
        const double reduced = cost[row - 1][k - 1] - u[row] - v[k];
        if (reduced < reach[k]) {
          reach[k] = reduced;
          way[k] = column;
        }
        if (reach[k] < delta) {
          delta = reach[k];
          next = k;
        }
      }
      for (int k = 0; k <= n; ++k) {
        if (used[k]) {
          u[row_of[k]] += delta;
          v[k] -= delta;
        } else {
          reach[k] -= delta;
        }
      }
      column = next;
    } while (row_of[column] != 0);
    do {  // flip the augmenting path
      const int previous = way[column];
      row_of[column] = row_of[previous];
      column = previous;
    } while (column != 0);
  }
  std::vector<int> job_of(n, -1);
  for (int k = 1; k <= n; ++k) job_of[row_of[k] - 1] = k - 1;
  return job_of;
}

}  // namespace herding::core
