#include "common/math/min_cost_assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

namespace herding::core {
namespace {

double total(const std::vector<std::vector<double>>& cost, const std::vector<int>& job_of) {
  double sum = 0.0;
  for (std::size_t i = 0; i < cost.size(); ++i) sum += cost[i][static_cast<std::size_t>(job_of[i])];
  return sum;
}

// Optimality: on random matrices up to 7 x 7 the answer is a permutation whose total equals the
// least over all n! permutations.
TEST(MinCostAssignment, MatchesBruteForceOnSmallMatrices) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 50.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 7;
    std::vector<std::vector<double>> cost(n, std::vector<double>(n));
    for (auto& row : cost) {
      for (double& c : row) c = trial % 5 == 0 ? std::round(u(rng) / 10.0) : u(rng);  // ties too
    }
    const std::vector<int> job_of = minimumCostAssignment(cost);
    std::vector<int> sorted = job_of;
    std::sort(sorted.begin(), sorted.end());
    std::vector<int> identity(n);
    std::iota(identity.begin(), identity.end(), 0);
    ASSERT_EQ(sorted, identity) << "not a permutation, trial " << trial;
    std::vector<int> p = identity;
    double best = total(cost, p);
    while (std::next_permutation(p.begin(), p.end())) best = std::min(best, total(cost, p));
    EXPECT_NEAR(total(cost, job_of), best, 1e-9) << "trial " << trial << ", n = " << n;
  }
}

TEST(MinCostAssignment, TheObviousAnswerAndTheEmptyProblem) {
  EXPECT_EQ(minimumCostAssignment({{1, 9, 9}, {9, 9, 1}, {9, 1, 9}}), (std::vector<int>{0, 2, 1}));
  EXPECT_TRUE(minimumCostAssignment({}).empty());
}

}  // namespace
}  // namespace herding::core
