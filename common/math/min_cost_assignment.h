#pragma once
// The assignment problem: n workers to n jobs at the least total cost (Kuhn-Munkres, the
// Hungarian method with potentials, O(n^3)). Pure and deterministic: the same matrix gives the same
// answer in every process, which the distributed run relies on.
#include <vector>

namespace herding::core {

// cost[i][k]: worker i doing job k; a square matrix of finite numbers. Returns job_of[i], a
// permutation with the least sum of cost[i][job_of[i]]. Ties go to the lowest job index the
// method reaches first (deterministic, not specified further).
std::vector<int> minimumCostAssignment(const std::vector<std::vector<double>>& cost);

}  // namespace herding::core
