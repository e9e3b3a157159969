#include "storey/slam/probability_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

namespace storey::slam {
namespace {

// 10 cm cells; points are put at cell centres so that no rounding decides their cell.
ProbabilityGridOptions options() {
  ProbabilityGridOptions o;
  o.resolution = 0.1;
  return o;
}

Eigen::Vector2d centre(int i, int j) {
  return {(i + 0.5) * 0.1, (j + 0.5) * 0.1};
}

// The probability after n updates of a cell first seen with p, each multiplying its odds by
// p / (1 - p), without the clamping.
double after(double p, int n) {
  const double o = std::pow(p / (1.0 - p), n);
  return o / (1.0 + o);
}

void hit(ProbabilityGrid& g, const Eigen::Vector2d& origin, const Eigen::Vector2d& p) {
  g.insert(origin, {p}, {});
}

void miss(ProbabilityGrid& g, const Eigen::Vector2d& origin, const Eigen::Vector2d& p) {
  g.insert(origin, {}, {p});
}

TEST(ProbabilityGrid, ANewGridIsEmptyAndEveryCellUnknown) {
  const ProbabilityGrid g(options());
  EXPECT_TRUE(g.empty());
  EXPECT_EQ(g.known_cells(), 0u);
  EXPECT_EQ(g.probability(0, 0), 0.0f);
  EXPECT_EQ(g.probability(-7, 12), 0.0f);
  EXPECT_DOUBLE_EQ(g.resolution(), 0.1);
}

TEST(ProbabilityGrid, CellOfFloorsByTheResolution) {
  const ProbabilityGrid g(options());
  EXPECT_EQ(g.cell_of({0.05, 0.05}), Eigen::Vector2i(0, 0));
  EXPECT_EQ(g.cell_of({0.27, 0.91}), Eigen::Vector2i(2, 9));
  EXPECT_EQ(g.cell_of({-0.01, -0.19}), Eigen::Vector2i(-1, -2));
  EXPECT_EQ(g.cell_of({-0.11, 1.55}), Eigen::Vector2i(-2, 15));
}

TEST(ProbabilityGrid, AFirstHitGivesACellTheHitProbability) {
  ProbabilityGrid g(options());
  hit(g, centre(0, 0), centre(10, 0));
  EXPECT_FLOAT_EQ(g.probability(10, 0), 0.7f);
}

TEST(ProbabilityGrid, HitsRaiseACellTowardsTheMaximumAndStopThere) {
  ProbabilityGrid g(options());
  hit(g, centre(0, 0), centre(10, 0));
  hit(g, centre(0, 0), centre(10, 0));
  EXPECT_NEAR(g.probability(10, 0), after(0.7, 2), 1e-5);  // 0.845
  hit(g, centre(0, 0), centre(10, 0));                     // 0.927 unclamped
  EXPECT_FLOAT_EQ(g.probability(10, 0), 0.9f);
  for (int k = 0; k < 5; ++k) hit(g, centre(0, 0), centre(10, 0));
  EXPECT_FLOAT_EQ(g.probability(10, 0), 0.9f);
}

TEST(ProbabilityGrid, MissesLowerACellTowardsTheMinimumAndStopThere) {
  ProbabilityGrid g(options());
  miss(g, centre(0, 0), centre(10, 0));
  EXPECT_FLOAT_EQ(g.probability(10, 0), 0.4f);
  miss(g, centre(0, 0), centre(10, 0));
  EXPECT_NEAR(g.probability(10, 0), after(0.4, 2), 1e-5);  // 0.308
  float previous = g.probability(10, 0);
  // Down 0.229, 0.165, 0.116, then 0.081 is clamped to 0.1.
  for (int k = 3; k <= 5; ++k) {
    miss(g, centre(0, 0), centre(10, 0));
    EXPECT_NEAR(g.probability(10, 0), after(0.4, k), 1e-5) << k;
    EXPECT_LT(g.probability(10, 0), previous);
    previous = g.probability(10, 0);
  }
  miss(g, centre(0, 0), centre(10, 0));
  EXPECT_FLOAT_EQ(g.probability(10, 0), 0.1f);
  miss(g, centre(0, 0), centre(10, 0));
  EXPECT_FLOAT_EQ(g.probability(10, 0), 0.1f);
}

TEST(ProbabilityGrid, AMissLowersAnOccupiedCellAndAHitRaisesAFreeOne) {
  ProbabilityGrid g(options());
  hit(g, centre(0, 0), centre(10, 0));
  miss(g, centre(0, 0), centre(10, 0));
  // Odds 7/3 * 2/3 = 14/9.
  EXPECT_NEAR(g.probability(10, 0), 14.0 / 23.0, 1e-5);
  miss(g, centre(0, 0), centre(0, 5));
  hit(g, centre(0, 0), centre(0, 5));
  // Odds 2/3 * 7/3 = 14/9 too.
  EXPECT_NEAR(g.probability(0, 5), 14.0 / 23.0, 1e-5);
}

TEST(ProbabilityGrid, ARayClearsTheCellsFromTheOriginToTheHit) {
  ProbabilityGrid g(options());
  hit(g, centre(0, 0), centre(10, 0));
  for (int i = 0; i < 10; ++i) EXPECT_FLOAT_EQ(g.probability(i, 0), 0.4f) << i;
  EXPECT_FLOAT_EQ(g.probability(10, 0), 0.7f);
  // Nothing beyond the hit, behind the origin or beside the ray.
  EXPECT_EQ(g.probability(11, 0), 0.0f);
  EXPECT_EQ(g.probability(-1, 0), 0.0f);
  for (int i = 0; i <= 10; ++i) {
    EXPECT_EQ(g.probability(i, 1), 0.0f) << i;
    EXPECT_EQ(g.probability(i, -1), 0.0f) << i;
  }
  EXPECT_EQ(g.known_cells(), 11u);
}

TEST(ProbabilityGrid, AnOblongRayClearsAFourConnectedChainOfCells) {
  ProbabilityGrid g(options());
  hit(g, centre(0, 0), centre(5, 2));
  // From (0, 0) to (5, 2): 5 + 2 steps, so 7 cells cleared before the hit.
  EXPECT_EQ(g.known_cells(), 8u);
  std::vector<Eigen::Vector2i> cleared;
  for (int j = g.min_cell().y(); j < g.min_cell().y() + g.size().y(); ++j)
    for (int i = g.min_cell().x(); i < g.min_cell().x() + g.size().x(); ++i) {
      const float p = g.probability(i, j);
      if (p == 0.0f) continue;
      if (i == 5 && j == 2) {
        EXPECT_FLOAT_EQ(p, 0.7f);
        continue;
      }
      EXPECT_FLOAT_EQ(p, 0.4f) << i << "," << j;
      EXPECT_TRUE(i >= 0 && i <= 5 && j >= 0 && j <= 2) << i << "," << j;
      cleared.push_back({i, j});
    }
  ASSERT_EQ(cleared.size(), 7u);
  EXPECT_GT(g.probability(0, 0), 0.0f);
  // Each cleared cell touches the next along an edge: with (0, 0) and the hit at (5, 2), every
  // cell has two neighbours in the chain but its ends.
  const auto known = [&](int i, int j) { return g.probability(i, j) > 0.0f; };
  for (const Eigen::Vector2i& c : cleared) {
    const int neighbours = known(c.x() + 1, c.y()) + known(c.x() - 1, c.y()) +
                           known(c.x(), c.y() + 1) + known(c.x(), c.y() - 1);
    EXPECT_EQ(neighbours, c == Eigen::Vector2i(0, 0) ? 1 : 2) << c.transpose();
  }
}

TEST(ProbabilityGrid, AMissEndIsClearedAndNothingBeyondIt) {
  ProbabilityGrid g(options());
  miss(g, centre(0, 0), centre(0, 8));
  for (int j = 0; j <= 8; ++j) EXPECT_FLOAT_EQ(g.probability(0, j), 0.4f) << j;
  EXPECT_EQ(g.probability(0, 9), 0.0f);
  EXPECT_EQ(g.known_cells(), 9u);
}

TEST(ProbabilityGrid, ACellChangesOnceInAScanAndAHitWinsOverAMiss) {
  ProbabilityGrid g(options());
  // Two returns in one direction: the ray to the far one passes the near one's cell and the
  // cells before it again, and a ray ends where a return is.
  g.insert(centre(0, 0), {centre(10, 0), centre(20, 0)}, {centre(10, 0)});
  for (int i = 0; i < 10; ++i) EXPECT_FLOAT_EQ(g.probability(i, 0), 0.4f) << i;
  EXPECT_FLOAT_EQ(g.probability(10, 0), 0.7f);
  for (int i = 11; i < 20; ++i) EXPECT_FLOAT_EQ(g.probability(i, 0), 0.4f) << i;
  EXPECT_FLOAT_EQ(g.probability(20, 0), 0.7f);
  EXPECT_EQ(g.known_cells(), 21u);
  // The next scan changes them again.
  g.insert(centre(0, 0), {centre(10, 0), centre(20, 0)}, {});
  EXPECT_NEAR(g.probability(5, 0), after(0.4, 2), 1e-5);
  EXPECT_NEAR(g.probability(10, 0), after(0.7, 2), 1e-5);
}

TEST(ProbabilityGrid, GrowsToCoverNewPointsAndKeepsWhatItHeld) {
  ProbabilityGrid g(options());
  hit(g, centre(0, 0), centre(3, 0));
  ASSERT_FALSE(g.empty());
  const auto covers = [&](int i, int j) {
    return i >= g.min_cell().x() && j >= g.min_cell().y() && i < g.min_cell().x() + g.size().x() &&
           j < g.min_cell().y() + g.size().y();
  };
  EXPECT_TRUE(covers(0, 0) && covers(3, 0));
  // A scan from elsewhere reaching far off on both sides.
  g.insert(centre(-200, 150), {centre(-250, 150)}, {centre(-200, 400)});
  EXPECT_TRUE(covers(-250, 150));
  EXPECT_TRUE(covers(-200, 400));
  EXPECT_TRUE(covers(0, 0) && covers(3, 0));
  EXPECT_FLOAT_EQ(g.probability(-250, 150), 0.7f);
  EXPECT_FLOAT_EQ(g.probability(-200, 400), 0.4f);
  EXPECT_FLOAT_EQ(g.probability(-200, 399), 0.4f);
  // The first scan's cells are where they were.
  EXPECT_FLOAT_EQ(g.probability(3, 0), 0.7f);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(g.probability(i, 0), 0.4f) << i;
  // 50 cleared and a hit; 250 cleared and the miss's end, less the origin's cell counted once.
  EXPECT_EQ(g.known_cells(), 4u + 51u + 250u);
}

TEST(ProbabilityGrid, TheKnownBoxIsTheSmallestHoldingEveryKnownCell) {
  ProbabilityGrid g(options());
  hit(g, centre(0, 0), centre(6, 0));
  EXPECT_EQ(g.known_min(), Eigen::Vector2i(0, 0));
  EXPECT_EQ(g.known_max(), Eigen::Vector2i(6, 0));
  g.insert(centre(0, 0), {centre(0, -4)}, {centre(-3, 0)});
  EXPECT_EQ(g.known_min(), Eigen::Vector2i(-3, -4));
  EXPECT_EQ(g.known_max(), Eigen::Vector2i(6, 0));
  // The grid itself is larger (it grows with a margin) but holds the box.
  EXPECT_TRUE((g.min_cell().array() <= g.known_min().array()).all());
  EXPECT_TRUE((g.min_cell() + g.size()).x() > g.known_max().x());
}

TEST(ProbabilityGrid, CopyRowGivesTheProbabilitiesOfARow) {
  ProbabilityGrid g(options());
  hit(g, centre(0, 0), centre(4, 0));
  std::vector<float> row(8, -1.0f);
  g.copy_row(-2, 0, 8, row.data());
  EXPECT_EQ(row, (std::vector<float>{0.0f, 0.0f, 0.4f, 0.4f, 0.4f, 0.4f, 0.7f, 0.0f}));
}

TEST(ProbabilityGrid, FinishShrinksToTheKnownCellsAndKeepsTheirProbabilities) {
  ProbabilityGrid g(options());
  g.insert(centre(0, 0), {centre(7, 3), centre(-2, 5)}, {centre(1, -4)});
  hit(g, centre(0, 0), centre(7, 3));
  hit(g, centre(0, 0), centre(7, 3));
  const std::size_t known = g.known_cells();
  const Eigen::Vector2i lo = g.known_min(), hi = g.known_max();
  EXPECT_EQ(lo, Eigen::Vector2i(-2, -4));
  EXPECT_EQ(hi, Eigen::Vector2i(7, 5));
  std::vector<float> before;
  for (int j = lo.y(); j <= hi.y(); ++j)
    for (int i = lo.x(); i <= hi.x(); ++i) before.push_back(g.probability(i, j));
  g.finish();
  EXPECT_EQ(g.min_cell(), lo);
  EXPECT_EQ(g.size(), Eigen::Vector2i(10, 10));
  EXPECT_EQ(g.known_cells(), known);
  // 16 bits over [0.1, 0.9]: steps of 0.8 / 65534, so within half a step; unknown stays 0.
  const float half_step = 0.8f / 65534.0f / 2.0f + 1e-7f;
  std::size_t k = 0;
  std::vector<float> row(10);
  for (int j = lo.y(); j <= hi.y(); ++j) {
    g.copy_row(lo.x(), j, 10, row.data());
    for (int i = lo.x(); i <= hi.x(); ++i, ++k) {
      if (before[k] == 0.0f)
        EXPECT_EQ(g.probability(i, j), 0.0f) << i << "," << j;
      else
        EXPECT_NEAR(g.probability(i, j), before[k], half_step) << i << "," << j;
      EXPECT_EQ(row[static_cast<std::size_t>(i - lo.x())], g.probability(i, j));
    }
  }
  EXPECT_FLOAT_EQ(g.probability(7, 3), 0.9f);
  EXPECT_EQ(g.probability(8, 3), 0.0f);  // outside now
}

TEST(ProbabilityGrid, AScanAfterFinishExpandsTheGridAndGoesOnUpdating) {
  ProbabilityGrid g(options());
  hit(g, centre(0, 0), centre(5, 0));
  g.finish();
  EXPECT_EQ(g.size(), Eigen::Vector2i(6, 1));
  hit(g, centre(0, 0), centre(5, 0));
  EXPECT_NEAR(g.probability(5, 0), after(0.7, 2), 1e-4);
  EXPECT_NEAR(g.probability(2, 0), after(0.4, 2), 1e-4);
  hit(g, centre(0, 0), centre(0, 9));
  EXPECT_FLOAT_EQ(g.probability(0, 9), 0.7f);
  EXPECT_EQ(g.known_cells(), 6u + 9u);
  EXPECT_EQ(g.known_max(), Eigen::Vector2i(5, 9));
  g.finish();
  EXPECT_EQ(g.size(), Eigen::Vector2i(6, 10));
  EXPECT_NEAR(g.probability(5, 0), after(0.7, 2), 1e-4);
}

TEST(ProbabilityGrid, FinishingAGridWithNothingKnownKeepsItUsable) {
  ProbabilityGrid g(options());
  g.finish();
  EXPECT_EQ(g.known_cells(), 0u);
  hit(g, centre(0, 0), centre(2, 0));
  EXPECT_FLOAT_EQ(g.probability(2, 0), 0.7f);
  EXPECT_EQ(g.known_cells(), 3u);
}

TEST(ProbabilityGrid, TheOptionsSetTheOddsAndTheBounds) {
  ProbabilityGridOptions o = options();
  o.hit_probability = 0.55;
  o.miss_probability = 0.49;
  o.min_probability = 0.45;
  o.max_probability = 0.6;
  ProbabilityGrid g(o);
  EXPECT_DOUBLE_EQ(g.options().hit_probability, 0.55);
  hit(g, centre(0, 0), centre(4, 0));
  EXPECT_FLOAT_EQ(g.probability(4, 0), 0.55f);
  EXPECT_FLOAT_EQ(g.probability(1, 0), 0.49f);
  hit(g, centre(0, 0), centre(4, 0));
  EXPECT_NEAR(g.probability(4, 0), after(0.55, 2), 1e-5);  // 0.599
  EXPECT_NEAR(g.probability(1, 0), after(0.49, 2), 1e-5);  // 0.480
  for (int k = 0; k < 20; ++k) hit(g, centre(0, 0), centre(4, 0));
  EXPECT_FLOAT_EQ(g.probability(4, 0), 0.6f);
  EXPECT_FLOAT_EQ(g.probability(1, 0), 0.45f);
}

// The header keeps every known cell within [min_probability, max_probability], and
// slam/src/options.cpp accepts a hit_probability above max_probability (both in [0.5, 0.99]):
// a cell's first value was the hit or miss probability unclamped.
TEST(ProbabilityGrid, AFirstObservationIsWithinTheBounds) {
  ProbabilityGridOptions o = options();
  o.hit_probability = 0.95;
  o.miss_probability = 0.05;
  ProbabilityGrid g(o);
  hit(g, centre(0, 0), centre(4, 0));
  EXPECT_FLOAT_EQ(g.probability(4, 0), 0.9f);
  EXPECT_FLOAT_EQ(g.probability(1, 0), 0.1f);
}

}  // namespace
}  // namespace storey::slam
