// Level identity (issue 20): a level's first scan after a transition against a candidate
// level's map.
#include "storey/slam/level_identity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace storey::slam {
namespace {

// A map as a laser leaves it: the rooms (axis-aligned boxes) free inside, their walls occupied,
// the rest unknown. 12 x 8 m at 5 cm.
struct Box {
  double x0, y0, x1, y1;
};
OccupancyGrid painted(const std::vector<Box>& rooms) {
  OccupancyGrid grid(0.05, Eigen::Vector2d(-1, -1), 280, 200);
  for (int r = 0; r < grid.height(); ++r)
    for (int c = 0; c < grid.width(); ++c) {
      const Eigen::Vector2d p = grid.centre(c, r);
      for (const Box& b : rooms) {
        const bool inside = p.x() > b.x0 && p.x() < b.x1 && p.y() > b.y0 && p.y() < b.y1;
        const bool wall = !inside && p.x() > b.x0 - 0.05 && p.x() < b.x1 + 0.05 &&
                          p.y() > b.y0 - 0.05 && p.y() < b.y1 + 0.05;
        if (wall && grid.log_odds(c, r) == 0.0f) grid.set_log_odds(c, r, 2.0f);
        if (inside) grid.set_log_odds(c, r, -2.0f);
      }
    }
  return grid;
}

// A scan of 361 readings taken at `pose` inside the box (its walls the only thing seen).
LaserScan scan_in(const Box& b, const Rigid2& pose) {
  LaserScan s;
  s.start_angle = -kPi;
  s.angular_resolution = 2.0 * kPi / 361.0;
  for (int i = 0; i < 361; ++i) {
    const double a = pose.theta() + s.angle(static_cast<std::size_t>(i));
    const Eigen::Vector2d d(std::cos(a), std::sin(a)), p = pose.translation();
    double t = std::numeric_limits<double>::infinity();
    if (d.x() > 1e-9) t = std::min(t, (b.x1 - p.x()) / d.x());
    if (d.x() < -1e-9) t = std::min(t, (b.x0 - p.x()) / d.x());
    if (d.y() > 1e-9) t = std::min(t, (b.y1 - p.y()) / d.y());
    if (d.y() < -1e-9) t = std::min(t, (b.y0 - p.y()) / d.y());
    s.ranges.push_back(t);
  }
  return s;
}

TEST(LevelIdentity, AScanMatchesTheMapOfThePlaceItWasTakenInAndFindsItsPose) {
  const Box room{0, 0, 6, 4};
  const OccupancyGrid map = painted({room});
  const Rigid2 truth(2.0, 1.5, 0.3);
  const LaserScan scan = scan_in(room, truth);
  const LevelIdentityOptions o;
  // Predicted 20 cm and 3 deg off, as a transition's motion leaves it.
  const ScanAgreement a =
      scan_agreement(map, scan, Rigid2(2.2, 1.35, 0.3 + 3.0 * kPi / 180.0), Rigid2(), 30.0, o);
  EXPECT_EQ(a.endpoints, 361u);
  EXPECT_GT(a.agreement(), 0.95);
  EXPECT_GT(a.known_share(), 0.95);
  EXPECT_TRUE(a.matches(o));
  EXPECT_FALSE(a.contradicts(o));
  EXPECT_LT((a.pose.translation() - truth.translation()).norm(), 0.08);
  EXPECT_LT(std::abs(a.pose.theta() - truth.theta()), 1.5 * kPi / 180.0);
}

// A corridor where the candidate level's map has a hall: the scan's walls fall on cells that
// level saw free. Another layout, not the same level.
TEST(LevelIdentity, AScanOfAnotherLayoutContradictsTheMap) {
  const OccupancyGrid hall = painted({{0, 0, 8, 6}});
  const Box corridor{0, 2, 8, 4};
  const LaserScan scan = scan_in(corridor, Rigid2(4.0, 3.0, 0.0));
  const LevelIdentityOptions o;
  const ScanAgreement a = scan_agreement(hall, scan, Rigid2(4.0, 3.0, 0.0), Rigid2(), 30.0, o);
  EXPECT_GT(a.known_share(), 0.95);
  EXPECT_LT(a.agreement(), 0.25);
  EXPECT_TRUE(a.contradicts(o));
  EXPECT_FALSE(a.matches(o));
}

// A map that knows little of where the scan was taken gives no verdict either way; readings at
// the laser's range are no endpoints.
TEST(LevelIdentity, AMapThatHasNotSeenThePlaceGivesNoVerdict) {
  const OccupancyGrid elsewhere = painted({{7, 0, 11, 6}});
  const Box room{0, 0, 6, 4};
  LaserScan scan = scan_in(room, Rigid2(2.0, 2.0, 0.0));
  for (std::size_t i = 0; i < 100; ++i) scan.ranges[i] = 30.0;
  const LevelIdentityOptions o;
  const ScanAgreement a = scan_agreement(elsewhere, scan, Rigid2(2.0, 2.0, 0.0), Rigid2(), 30.0, o);
  EXPECT_EQ(a.endpoints, 261u);
  EXPECT_LT(a.known_share(), o.min_known);
  EXPECT_FALSE(a.matches(o));
  EXPECT_FALSE(a.contradicts(o));
}

// What decide_level makes of the candidates' verdicts (nearest in height first).
TEST(LevelIdentity, TheDecisionNamesTheLevelOrSaysThatTheScanCouldNotTellThemApart) {
  using Kind = LevelDecision::Kind;
  const LevelIdentityOptions o;
  const auto agreement = [](std::size_t known, std::size_t hits) {
    ScanAgreement a;
    a.endpoints = 100;
    a.known = known;
    a.hits = hits;
    return std::optional<ScanAgreement>(a);
  };
  const auto matching = agreement(80, 60), better = agreement(90, 85);
  const auto contradicting = agreement(80, 10), unseen = agreement(20, 15);
  const std::optional<ScanAgreement> unmapped;
  ASSERT_TRUE(matching->matches(o) && better->matches(o) && contradicting->contradicts(o));
  ASSERT_FALSE(unseen->matches(o) || unseen->contradicts(o));
  // The nearest matches: it is the level, even where another explains more of the scan.
  LevelDecision d = decide_level({matching, better}, o);
  EXPECT_EQ(d.kind, Kind::kScanAgreed);
  EXPECT_EQ(d.candidate, 0u);
  // The nearest does not fit: of the others that match, the one that explains most.
  d = decide_level({contradicting, matching, better}, o);
  EXPECT_EQ(d.kind, Kind::kRecognised);
  EXPECT_EQ(d.candidate, 2u);
  // Every map contradicts the scan: a new level.
  EXPECT_EQ(decide_level({contradicting, contradicting}, o).kind, Kind::kToldApart);
  // Two known levels near in height, and the scan tells neither apart: the height chooses,
  // and says so.
  d = decide_level({unseen, contradicting}, o);
  EXPECT_EQ(d.kind, Kind::kUndecided);
  EXPECT_EQ(d.candidate, 0u);
  EXPECT_EQ(decide_level({unseen, unseen}, o).kind, Kind::kUndecided);
  // One known level near in height: the height alone, as before there was a scan to ask.
  EXPECT_EQ(decide_level({unseen}, o).kind, Kind::kHeight);
  EXPECT_EQ(decide_level({unseen, unmapped}, o).kind, Kind::kHeight);
  EXPECT_EQ(decide_level({unmapped}, o).kind, Kind::kHeight);
}

}  // namespace
}  // namespace storey::slam
