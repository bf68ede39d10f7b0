#include "common/math/neighbour_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "common/herding/defender_controller.h"
#include "common/io/scenario_loader.h"
#include "common/sim/embedded_simulator.h"

namespace herding::core {
namespace {

std::vector<Vec2> randomPoints(std::mt19937& rng, int n, double extent) {
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Vec2> points;
  points.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) points.emplace_back(u(rng), u(rng));
  return points;
}

double bruteClosest(const std::vector<Vec2>& p, const std::vector<bool>& alive) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (alive[i] && alive[j]) best = std::min(best, (p[i] - p[j]).norm());
    }
  }
  return best;
}

TEST(NeighbourGrid, CandidatesHoldEveryLivePointWithinOneCellInAscendingOrder) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<Vec2> points = randomPoints(rng, 80, 10.0);
    std::vector<bool> alive(points.size(), true);
    alive[static_cast<std::size_t>(trial) % points.size()] = false;
    NeighbourGrid grid;
    grid.build(points, alive, 1.5);
    std::vector<int> near;
    for (std::size_t i = 0; i < points.size(); ++i) {
      grid.candidates(points[i], near);
      EXPECT_TRUE(std::is_sorted(near.begin(), near.end()));
      for (std::size_t j = 0; j < points.size(); ++j) {
        const bool listed = std::find(near.begin(), near.end(), static_cast<int>(j)) != near.end();
        if (!alive[j]) {
          EXPECT_FALSE(listed);
        } else if ((points[i] - points[j]).norm() < 1.5) {
          EXPECT_TRUE(listed) << i << " " << j;
        }
      }
    }
  }
}

TEST(NeighbourGrid, ClosestPairIsExactAlsoWhenEveryPairIsFartherThanACell) {
  std::mt19937 rng(11);
  for (double cell : {0.05, 0.5, 3.0, 50.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      const std::vector<Vec2> points = randomPoints(rng, 2 + trial * 5, 8.0);
      std::vector<bool> alive(points.size(), true);
      if (points.size() > 3) alive[1] = false;
      NeighbourGrid grid;
      grid.build(points, alive, cell);
      EXPECT_EQ(grid.closestPairDistance(), bruteClosest(points, alive));
    }
  }
  NeighbourGrid lonely;
  const std::vector<Vec2> one{Vec2(1.0, 2.0)};
  lonely.build(one, {true}, 1.0);
  EXPECT_TRUE(std::isinf(lonely.closestPairDistance()));
}

// Two tight clusters far apart, and a query far outside them: the cells grow so the grid stays
// within its budget, and every answer stays exact.
TEST(NeighbourGrid, CellsGrowWhereThePointsSpreadFarAndAnswersStayExact) {
  std::mt19937 rng(5);
  std::vector<Vec2> points = randomPoints(rng, 40, 1.0);
  for (Vec2 p : randomPoints(rng, 40, 1.0)) points.push_back(p + Vec2(5000.0, -3000.0));
  const std::vector<bool> alive(points.size(), true);
  NeighbourGrid grid;
  grid.build(points, alive, 0.3);
  EXPECT_GT(grid.cell(), 0.3);
  EXPECT_EQ(grid.closestPairDistance(), bruteClosest(points, alive));
  std::vector<int> near;
  for (const Vec2& p : {points[3], points[50], Vec2(-1e6, 2e6), Vec2(2500.0, -1500.0)}) {
    grid.candidates(p, near);
    EXPECT_TRUE(std::is_sorted(near.begin(), near.end()));
    for (std::size_t j = 0; j < points.size(); ++j) {
      if ((p - points[j]).norm() < grid.cell()) {
        EXPECT_NE(std::find(near.begin(), near.end(), static_cast<int>(j)), near.end()) << j;
      }
    }
  }
  grid.build(points, alive, 2.0);  // the same points with cells as asked: exact as well
  EXPECT_EQ(grid.closestPairDistance(), bruteClosest(points, alive));
}

TEST(NeighbourGrid, DefenderFieldFromTheGridIsBitIdenticalToAllPairs) {
  const Scenario scenario = loadScenarioFile(std::string(HERDING_SOURCE_DIR) + "/scenarios/paper.yaml");
  const HerdingModel model = buildHerdingModel(scenario);
  const double upper = model.defender.defender_triplet.upper;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    // Packed so that many pairs are inside delta^u.
    const std::vector<Vec2> points = randomPoints(rng, 30, 3.0 * upper);
    const std::vector<bool> alive(points.size(), true);
    NeighbourGrid grid;
    grid.build(points, alive, upper);
    std::vector<int> near;
    const Vec2 goal(1.0, -2.0);
    for (int j = 0; j < static_cast<int>(points.size()); ++j) {
      grid.candidates(points[static_cast<std::size_t>(j)], near);
      const DefenderField all = defenderField(model, points[j], goal, points, alive, j);
      const DefenderField from_grid = defenderField(model, points[j], goal, points, alive, j, &near);
      EXPECT_EQ(all.field.x(), from_grid.field.x());
      EXPECT_EQ(all.field.y(), from_grid.field.y());
      EXPECT_EQ(all.conflict, from_grid.conflict);
    }
  }
}

}  // namespace
}  // namespace herding::core
