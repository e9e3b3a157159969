#include "storey/semantics/walls.hpp"

#include "painted_map.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>

#include "storey/core/angles.hpp"

namespace storey::semantics {
namespace {

using painted::paint;
using painted::TruthWall;
using painted::TwoRooms;

// The extracted wall within 5 cm and 5 deg of a truth wall, and how far its ends are.
const WallSegment* find_wall(const WallExtraction& e, const TruthWall& t, double* end_error) {
  const Eigen::Vector2d d = (t.to - t.from).normalized(), n(-d.y(), d.x());
  for (const WallSegment& w : e.walls) {
    const Eigen::Vector2d wd = (w.to - w.from).normalized();
    if (std::abs(wd.dot(d)) < std::cos(5.0 * kPi / 180.0)) continue;
    if (std::abs(n.dot(w.from - t.from)) > 0.05 || std::abs(n.dot(w.to - t.from)) > 0.05) continue;
    const bool same = wd.dot(d) > 0.0;
    const Eigen::Vector2d a = same ? w.from : w.to, b = same ? w.to : w.from;
    const double error = std::max((a - t.from).norm(), (b - t.to).norm());
    if (error > 0.5) continue;
    *end_error = error;
    return &w;
  }
  return nullptr;
}

std::string describe(const WallExtraction& e) {
  std::ostringstream out;
  for (const WallSegment& w : e.walls)
    out << "wall (" << w.from.transpose() << ") -> (" << w.to.transpose() << ") thickness "
        << w.thickness << " faces " << w.faces << "\n";
  for (const Doorway& d : e.doorways)
    out << "doorway in wall " << d.wall << " at " << d.offset << " width " << d.width << "\n";
  out << "furniture segments " << e.furniture_segments << "\n";
  return out.str();
}

TEST(WallExtraction, FindsTheWallsOfTwoRoomsWithTheirCornersAndTheDoorwayBetween) {
  const TwoRooms rooms;
  WallDebugImages debug;
  const WallExtraction e = extract_walls(rooms.map, WallExtractionOptions{}, {}, &debug);
  // Four outer walls and the partition, one wall with its doorway.
  ASSERT_EQ(e.walls.size(), 5u) << describe(e);
  const std::vector<TruthWall> expected = {
      rooms.walls[0], rooms.walls[1], rooms.walls[2], rooms.walls[3], {{5, 0}, {5, 6}, 0.15}};
  for (const TruthWall& t : expected) {
    double end_error = 0.0;
    const WallSegment* w = find_wall(e, t, &end_error);
    ASSERT_NE(w, nullptr) << "no wall from (" << t.from.transpose() << ") to (" << t.to.transpose()
                          << ")";
    // The corners and T junctions joined at the centre lines, within about a cell.
    EXPECT_LT(end_error, 0.08) << t.from.transpose() << " -> " << t.to.transpose();
    EXPECT_NEAR(w->thickness, 0.15, 0.06);
  }
  ASSERT_EQ(e.doorways.size(), 1u);
  const WallSegment& partition = e.walls[e.doorways[0].wall];
  const Eigen::Vector2d centre =
      partition.from + e.doorways[0].offset * (partition.to - partition.from).normalized();
  EXPECT_NEAR(centre.x(), 5.0, 0.05);
  EXPECT_NEAR(centre.y(), 3.0, 0.05);
  EXPECT_NEAR(e.doorways[0].width, 1.0, 0.1);
  EXPECT_FALSE(e.doorways[0].driven_through);
  // The building's two directions.
  ASSERT_GE(e.dominant_directions.size(), 2u);
  EXPECT_EQ(debug.map.rows, rooms.map.height());
  EXPECT_EQ(debug.joined.cols, rooms.map.width());
}

TEST(WallExtraction, ADoorwayTheTrajectoryCrossesIsDrivenThrough) {
  const TwoRooms rooms;
  const WallExtraction e =
      extract_walls(rooms.map, WallExtractionOptions{}, {{2.0, 3.0}, {8.0, 3.1}});
  ASSERT_EQ(e.doorways.size(), 1u);
  EXPECT_TRUE(e.doorways[0].driven_through);
}

// A partition whose pieces either side of its doorway stand a little off one line (here two
// thin walls 12 cm apart, the doorway 30 cm further along in one): the pieces join crosswise, two
// ways, and that is one wall with one doorway, not two walls with overlapping doorways (no script
// takes those: issue 20's planned surveys met it).
TEST(WallExtraction, APartitionJoinedTwoWaysIsOneWallWithOneDoorway) {
  TwoRooms rooms;
  rooms.walls = {{{0, 0}, {10, 0}, 0.15},        {{10, 0}, {10, 6}, 0.15},
                 {{10, 6}, {0, 6}, 0.15},        {{0, 6}, {0, 0}, 0.15},
                 {{4.94, 0}, {4.94, 2.5}, 0.05}, {{4.94, 3.5}, {4.94, 6}, 0.05},
                 {{5.06, 0}, {5.06, 2.8}, 0.05}, {{5.06, 3.8}, {5.06, 6}, 0.05}};
  rooms.map = paint(rooms.walls, rooms.inside);
  const WallExtraction e = extract_walls(rooms.map, WallExtractionOptions{}, {});
  int partitions = 0, doorways = 0;
  for (const WallSegment& w : e.walls)
    if (std::abs(w.from.x() - 5.0) < 0.1 && std::abs(w.to.x() - 5.0) < 0.1) ++partitions;
  for (const Doorway& d : e.doorways) {
    const WallSegment& w = e.walls[d.wall];
    const Eigen::Vector2d centre = w.from + d.offset * (w.to - w.from).normalized();
    if (std::abs(centre.x() - 5.0) < 0.1) ++doorways;
    for (const Doorway& other : e.doorways) {
      if (&other != &d && other.wall == d.wall) {
        EXPECT_GE(std::abs(other.offset - d.offset), 0.5 * (other.width + d.width)) << describe(e);
      }
    }
  }
  EXPECT_EQ(partitions, 1) << describe(e);
  EXPECT_EQ(doorways, 1) << describe(e);
}

// A doorway next to a corner: the partition's jamb on the corner's side is a stub of 43 cm, shorter
// than a wall segment may be, so no two walls bound the doorway. It is found all the same, and
// the partition runs on to the wall it meets.
TEST(WallExtraction, ADoorwayBesideACornerIsFoundWithItsStub) {
  TwoRooms rooms;
  rooms.walls[4] = {{5, 0}, {5, 4.6}, 0.15};
  rooms.walls[5] = {{5, 5.5}, {5, 6}, 0.15};
  rooms.map = paint(rooms.walls, rooms.inside);
  const WallExtraction e = extract_walls(rooms.map, WallExtractionOptions{}, {});
  ASSERT_EQ(e.doorways.size(), 1u) << describe(e);
  const WallSegment& w = e.walls[e.doorways[0].wall];
  const Eigen::Vector2d centre = w.from + e.doorways[0].offset * (w.to - w.from).normalized();
  EXPECT_NEAR(centre.x(), 5.0, 0.05) << describe(e);
  EXPECT_NEAR(centre.y(), 5.05, 0.1) << describe(e);
  EXPECT_NEAR(e.doorways[0].width, 0.9, 0.1) << describe(e);
  EXPECT_GT(std::max(w.from.y(), w.to.y()), 5.85) << describe(e);
}

// The same opening with a cabinet against the wall where the stub stood (60 cm wide, 50 cm
// deep) is no doorway: what stands beside the corner is not as thin as the partition.
TEST(WallExtraction, ACabinetInACornerIsNoStubOfADoorway) {
  TwoRooms rooms;
  rooms.walls[4] = {{5, 0}, {5, 4.6}, 0.15};
  rooms.walls[5] = {{5, 5.4}, {5, 6}, 0.6};
  rooms.map = paint(rooms.walls, rooms.inside);
  const WallExtraction e = extract_walls(rooms.map, WallExtractionOptions{}, {});
  EXPECT_TRUE(e.doorways.empty()) << describe(e);
}

TEST(WallExtraction, ALeafStandingOpenInADoorwayIsTheDoorsNotAWall) {
  TwoRooms rooms;
  // The leaf, 0.9 m, hinged at the doorway's upper jamb and turned into the right room.
  rooms.walls.push_back({{5.1, 3.475}, {5.95, 3.475}, 0.06});
  const OccupancyGrid map = paint(rooms.walls, rooms.inside);
  const WallExtraction e = extract_walls(map, WallExtractionOptions{});
  EXPECT_EQ(e.walls.size(), 5u) << describe(e);
  ASSERT_EQ(e.doorways.size(), 1u) << describe(e);
  const Doorway& d = e.doorways[0];
  ASSERT_TRUE(d.leaf_seen) << describe(e);
  EXPECT_NEAR(std::abs(d.open), kPi / 2, 5.0 * kPi / 180.0);
  // The door element's convention: where the leaf points, from its hinge.
  const WallSegment& w = e.walls[d.wall];
  const Eigen::Vector2d dir = (w.to - w.from).normalized();
  const double wall_yaw = std::atan2(dir.y(), dir.x());
  const double leaf_yaw = d.hinge_at_end ? wall_yaw + kPi - d.open : wall_yaw + d.open;
  EXPECT_NEAR(std::cos(leaf_yaw), 1.0, 0.01);  // into the right room, along +x
  const Eigen::Vector2d hinge =
      w.from + (d.hinge_at_end ? d.offset + 0.5 * d.width : d.offset - 0.5 * d.width) * dir;
  EXPECT_NEAR(hinge.y(), 3.5, 0.1);
}

// A long hall mapped from its middle: the rays graze its south wall from far off and leave the
// 30 cm of floor next to it unknown. The free side is still the hall's, and the wall's centre line
// lies behind the face seen.
TEST(WallExtraction, AFaceSeenFromFarOffStillHasItsWallBehindIt) {
  const TwoRooms rooms;
  OccupancyGrid map = rooms.map;
  for (int r = 0; r < map.height(); ++r)
    for (int c = 0; c < map.width(); ++c) {
      const Eigen::Vector2d p = map.centre(c, r);
      if (p.y() > 0.1 && p.y() < 0.4 && p.x() > 0.1 && p.x() < 9.9) map.set_log_odds(c, r, 0.0f);
    }
  const WallExtraction e = extract_walls(map, WallExtractionOptions{}, {}, nullptr);
  double end_error = 0.0;
  const WallSegment* south = find_wall(e, rooms.walls[0], &end_error);
  ASSERT_NE(south, nullptr) << describe(e);
  EXPECT_NEAR(0.5 * (south->from.y() + south->to.y()), 0.0, 0.03) << describe(e);
  // Without the look further off, the line stays on the face, 7.5 cm in front of the wall.
  WallExtractionOptions near_only;
  near_only.free_side_reach = 0.0;
  const WallExtraction n = extract_walls(map, near_only, {}, nullptr);
  EXPECT_EQ(find_wall(n, rooms.walls[0], &end_error), nullptr) << describe(n);
}

TEST(WallExtraction, SegmentsShorterThanTheMinimumAreNotWalls) {
  // One room and a 0.4 m by 0.2 m box in it (a chair): the box's faces are too short.
  const std::vector<TruthWall> walls = {{{0, 0}, {6, 0}, 0.15},
                                        {{6, 0}, {6, 4}, 0.15},
                                        {{6, 4}, {0, 4}, 0.15},
                                        {{0, 4}, {0, 0}, 0.15},
                                        {{3.0, 2.0}, {3.4, 2.0}, 0.2}};
  const OccupancyGrid map = paint(walls, [](const Eigen::Vector2d& p) {
    return p.x() > 0 && p.x() < 6 && p.y() > 0 && p.y() < 4;
  });
  const WallExtraction e = extract_walls(map, WallExtractionOptions{});
  EXPECT_EQ(e.walls.size(), 4u) << describe(e);
}

TEST(WallExtraction, ARotatedBuildingSnapsToItsOwnDirections) {
  // The two rooms turned by 20 degrees about the origin.
  const double a = 20.0 * kPi / 180.0;
  const Eigen::Rotation2Dd turn(a);
  TwoRooms rooms;
  for (TruthWall& w : rooms.walls) {
    w.from = turn * w.from;
    w.to = turn * w.to;
  }
  const OccupancyGrid map = paint(
      rooms.walls,
      [&](const Eigen::Vector2d& p) {
        const Eigen::Vector2d q = turn.inverse() * p;
        return q.x() > 0 && q.x() < 10 && q.y() > 0 && q.y() < 6;
      },
      {-3.5, -1.0}, 280, 220);
  const WallExtraction e = extract_walls(map, WallExtractionOptions{});
  ASSERT_GE(e.dominant_directions.size(), 2u);
  const double d = e.dominant_directions[0];
  const double off = std::min(std::abs(std::remainder(d - a, kPi / 2)), kPi / 2);
  EXPECT_LT(off, 0.5 * kPi / 180.0);
  EXPECT_EQ(e.walls.size(), 5u);
  for (const TruthWall& t : {rooms.walls[0], rooms.walls[1], rooms.walls[2], rooms.walls[3]}) {
    double end_error = 0.0;
    EXPECT_NE(find_wall(e, t, &end_error), nullptr) << t.from.transpose() << "\n" << describe(e);
  }
}

TEST(WallExtraction, AnEmptyMapHasNoWalls) {
  const OccupancyGrid map(0.05, {0, 0}, 50, 40);
  const WallExtraction e = extract_walls(map, WallExtractionOptions{});
  EXPECT_TRUE(e.walls.empty());
  EXPECT_TRUE(e.doorways.empty());
}

}  // namespace
}  // namespace storey::semantics
