// The measuring steps of stairs on made-up points: the treads' heights, the ladder of risers and
// the line of the treads' edges (semantics/src/flight_steps.hpp), and a flight's middle.
#include "flight_steps.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "storey/semantics/flights.hpp"

namespace storey::semantics {
namespace {

using detail::FlightPoint;

// `per_tread` points on the floor (z 0) and on each of `treads` treads `rise` apart, with a
// millimetre of deterministic spread.
std::vector<FlightPoint> stair_points(int treads, double rise, int per_tread) {
  std::vector<FlightPoint> points;
  for (int n = 0; n <= treads; ++n)
    for (int i = 0; i < per_tread; ++i)
      points.push_back({0.3 * n + 0.001 * i, 0.0, n * rise + 0.001 * ((i * 7) % 5 - 2), 0});
  return points;
}

TEST(HeightPeaks, EachTreadIsAPeakAtItsHeightLowestFirst) {
  const std::vector<detail::HeightPeak> peaks =
      detail::height_peaks(stair_points(4, 0.17, 200), 0.04, 2.5);
  ASSERT_EQ(peaks.size(), 4u);  // the floor is below `lo`
  for (int n = 1; n <= 4; ++n) {
    EXPECT_NEAR(peaks[static_cast<std::size_t>(n - 1)].height, n * 0.17, 0.005) << n;
    EXPECT_GE(peaks[static_cast<std::size_t>(n - 1)].points, 150) << n;
  }
  EXPECT_TRUE(detail::height_peaks(stair_points(4, 0.17, 200), 0.5, 0.4).empty());  // hi <= lo
}

TEST(HeightPeaks, AFewStrayPointsAreNoPeak) {
  std::vector<FlightPoint> points = stair_points(2, 0.15, 200);
  for (int i = 0; i < 5; ++i) points.push_back({1.0, 0.0, 0.9, 0});  // clutter beside the flight
  EXPECT_EQ(detail::height_peaks(points, 0.04, 2.5).size(), 2u);
}

TEST(RiserLadder, TheRiseWhoseMultiplesThePeaksHold) {
  const detail::Ladder ladder = detail::riser_ladder({0.167, 0.334, 0.501, 0.668}, 0.09, 0.3);
  EXPECT_EQ(ladder.rungs, 4);
  EXPECT_NEAR(ladder.rise, 0.167, 1e-9);
}

TEST(RiserLadder, TheFirstTreadMayBeMissingAndASpuriousPeakIsNoRung) {
  // Seen from above, the first tread down hides behind the edge; a riser's edge adds 0.25.
  const detail::Ladder ladder = detail::riser_ladder({0.25, 0.34, 0.51, 0.68, 0.85}, 0.09, 0.3);
  EXPECT_NEAR(ladder.rise, 0.17, 0.002);
  EXPECT_EQ(ladder.rungs, 4);
  // 0.95 m is 4 x 0.2375 m, but no tread is at 0.2375 or 0.475: no ladder of 20 to 30 cm.
  EXPECT_EQ(detail::riser_ladder({0.95}, 0.2, 0.3).rungs, 0);
}

TEST(FitEdges, TheLineMostEdgesLieOnAndTheOutliersLeftOut) {
  // Edges at u0 = 1.0 + 0.28 n, and a floor's far end that would pull least squares off.
  std::vector<std::pair<double, double>> edges;
  for (int n = 0; n < 6; ++n) edges.push_back({n, 1.0 + 0.28 * n});
  edges.push_back({6, 4.5});
  double tread = 0.0, u0 = 0.0;
  ASSERT_TRUE(detail::fit_edges(edges, &tread, &u0));
  EXPECT_NEAR(tread, 0.28, 1e-9);
  EXPECT_NEAR(u0, 1.0, 1e-9);
  EXPECT_FALSE(detail::fit_edges({{2, 1.0}, {2, 1.3}}, &tread, &u0));  // no two different n
}

TEST(FlightMiddle, HalfItsLengthAlongItsYawFromItsFoot) {
  Flight f;
  f.at = {1.0, 2.0};
  f.yaw = std::acos(0.0);  // +y
  f.length = 3.0;
  const Eigen::Vector2d m = flight_middle(f);
  EXPECT_NEAR(m.x(), 1.0, 1e-9);
  EXPECT_NEAR(m.y(), 3.5, 1e-9);
}

}  // namespace
}  // namespace storey::semantics
