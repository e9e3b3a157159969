#include "storey/semantics/building.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <set>

#include "painted_map.hpp"
#include "storey/script/scene.hpp"

namespace storey::semantics {
namespace {

std::set<std::string> ids_of(const script::Scene& scene, const std::string& kind) {
  std::set<std::string> out;
  for (const script::Element& e : scene.elements())
    if (e.kind() == kind) out.insert(e.id());
  return out;
}

std::optional<script::Scene> load(const std::string& text, DiagnosticList& d) {
  return script::load_scene_from_string(text, "building.scene", {}, d);
}

TEST(Building, TwoRoomsBecomeAScriptThatLoadsWithFloorWallsDoorAndObstacle) {
  painted::TwoRooms rooms;
  // A 0.4 m box in the left room: occupied faces no wall explains.
  rooms.walls.push_back({{2.0, 2.0}, {2.4, 2.0}, 0.4});
  OccupancyGrid map = painted::paint(rooms.walls, rooms.inside);
  // Two occupied cells out in the unknown beyond the building: speckle, not an obstacle.
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(10.6, 3.0), Eigen::Vector2d(10.65, 3.0)})
    map.set_log_odds(map.cell(p).x(), map.cell(p).y(), 2.0f);
  const LevelStructures level = extract_level(map, ExtractionOptions{});
  ASSERT_EQ(level.walls.walls.size(), 5u);
  ASSERT_EQ(level.walls.doorways.size(), 1u);
  // A floor a room: the doorway's wall cuts the free space in two, each 5 x 6 m less the walls.
  ASSERT_EQ(level.floors.size(), 2u);
  EXPECT_NEAR(level.floor_areas[0], 28.5, 1.5);
  EXPECT_NEAR(level.floor_areas[1], 28.5, 1.5);
  ASSERT_EQ(level.obstacles.size(), 1u);
  EXPECT_NEAR(level.obstacles[0].centre.x(), 2.2, 0.05);
  EXPECT_NEAR(level.obstacles[0].centre.y(), 2.0, 0.05);
  EXPECT_NEAR(level.obstacles[0].size.x(), 0.4, 0.1);
  EXPECT_NEAR(level.obstacles[0].size.y(), 0.4, 0.1);

  Building building;
  building.levels.push_back(level);
  building.levels[0].map_id = "0";
  building.levels[0].source = "level_0.yaml";
  const std::string text = format_building_scene(building, "two rooms");
  DiagnosticList d;
  const std::optional<script::Scene> scene = load(text, d);
  ASSERT_TRUE(scene) << d.to_string() << text;
  EXPECT_EQ(ids_of(*scene, "wall").size(), 5u);
  EXPECT_EQ(ids_of(*scene, "door").size(), 1u);
  EXPECT_EQ(ids_of(*scene, "floor").size(), 2u);
  EXPECT_EQ(ids_of(*scene, "column").size(), 1u);
  // Every element says where it came from.
  EXPECT_NE(text.find("one face seen"), std::string::npos);
  EXPECT_NE(text.find("seen through"), std::string::npos);
  EXPECT_NE(text.find("occupied cells no wall explains"), std::string::npos);
}

// Split levels 5 cm apart see the same walls: each is written once, on the first level. Storeys
// 3 m apart have walls of their own where their plans coincide, and the setting at 0 keeps
// every level's.
TEST(Building, SplitLevelsWriteTheWallsTheyShareOnce) {
  const painted::TwoRooms rooms;
  const auto walls_per_level = [&](double second_z, double gap) {
    MultiLevelMap maps;
    for (const double z : {0.0, second_z}) {
      LevelMap level;
      level.id = std::to_string(maps.levels.size());
      level.grid = rooms.map;
      level.z = z;
      maps.levels.push_back(level);
    }
    ExtractionOptions o;
    o.shared_wall_level_gap = gap;
    const Building b = extract_building(maps, o);
    return std::make_pair(b.levels[0].walls.walls.size(), b.levels[1].walls.walls.size());
  };
  const auto split = walls_per_level(-0.05, 1.0);
  EXPECT_EQ(split.first, 5u);
  EXPECT_EQ(split.second, 0u);
  EXPECT_EQ(walls_per_level(3.0, 1.0), std::make_pair(std::size_t{5}, std::size_t{5}));
  EXPECT_EQ(walls_per_level(-0.05, 0.0), std::make_pair(std::size_t{5}, std::size_t{5}));
}

TEST(Building, IdsStayWhenTheMapChangesALittle) {
  const painted::TwoRooms rooms;
  Building a, b;
  a.levels.push_back(extract_level(rooms.map, ExtractionOptions{}));
  // The same rooms a cell larger to the east, with a speckle in a room.
  painted::TwoRooms wider;
  wider.walls[1] = {{10.05, 0}, {10.05, 6}, 0.15};
  wider.walls[0].to.x() = 10.05;
  wider.walls[2].from.x() = 10.05;
  OccupancyGrid map = painted::paint(wider.walls, [](const Eigen::Vector2d& p) {
    return p.x() > 0 && p.x() < 10.05 && p.y() > 0 && p.y() < 6;
  });
  map.set_log_odds(map.cell({7.0, 4.0}).x(), map.cell({7.0, 4.0}).y(), 2.0f);
  b.levels.push_back(extract_level(map, ExtractionOptions{}));
  for (Building* x : {&a, &b}) x->levels[0].map_id = "0";
  DiagnosticList d;
  const std::optional<script::Scene> sa = load(format_building_scene(a, "a"), d),
                                     sb = load(format_building_scene(b, "b"), d);
  ASSERT_TRUE(sa && sb) << d.to_string();
  EXPECT_EQ(ids_of(*sa, "wall"), ids_of(*sb, "wall"));
  EXPECT_EQ(ids_of(*sa, "door"), ids_of(*sb, "door"));
}

TEST(Building, WithATrajectoryOnlyTheRoomsDrivenThroughAreFloors) {
  const painted::TwoRooms rooms;
  const LevelStructures level =
      extract_level(rooms.map, ExtractionOptions{}, {{2.0, 3.0}, {3.0, 3.0}});
  ASSERT_EQ(level.floors.size(), 1u);
  for (const Eigen::Vector2d& p : level.floors[0]) EXPECT_LT(p.x(), 5.0);
}

// A doorway reaching its wall's end, on a level turned so that the wall's ends written to the
// millimetre make it shorter than it was: the door is written within it, and the script loads.
TEST(Building, ADoorwayAtTheEndOfItsWallIsWrittenWithinTheWallAsWritten) {
  for (int turn = 0; turn < 40; ++turn) {
    SCOPED_TRACE(turn);
    Building b;
    b.levels.resize(1);
    LevelStructures& l = b.levels[0];
    l.map_id = "0";
    l.transform.dtheta = 0.0137 * turn;
    l.transform.dx = 0.00049 * turn;
    const double length = 6.5794 + 0.00037 * turn;
    l.walls.walls = {{{0.0, 0.0}, {length, 0.00031 * turn}, 0.15}};
    const double width = 0.85;
    l.walls.doorways = {{0, length - 0.5 * width, width}, {0, 0.5 * width - 1e-4, width}};
    DiagnosticList d;
    const std::optional<script::Scene> scene = load(format_building_scene(b, "end"), d);
    ASSERT_TRUE(scene) << d.to_string();
    EXPECT_EQ(ids_of(*scene, "door").size(), 2u);
  }
}

TEST(Building, AnEmptyMapGivesNothing) {
  const OccupancyGrid map(0.05, {0, 0}, 40, 40);
  const LevelStructures level = extract_level(map, ExtractionOptions{});
  EXPECT_TRUE(level.walls.walls.empty());
  EXPECT_TRUE(level.floors.empty());
  EXPECT_TRUE(level.obstacles.empty());
}

// Stairs up from `level` to `to`, and SLAM's height difference of the two levels.
Flight stairs_between(std::size_t level, std::size_t to, int count, double rise,
                      double slam_difference) {
  Flight f;
  f.kind = "stairs";
  f.level = level;
  f.to_level = to;
  f.count = count;
  f.rise = rise;
  f.level_difference = slam_difference;
  return f;
}

TEST(LevelHeightsFromStairs, TheRisersMeasuredPlaceTheLevelsTheyJoin) {
  Building b;
  b.levels.resize(4);
  for (std::size_t i = 0; i < b.levels.size(); ++i) b.levels[i].map_id = std::to_string(i);
  b.levels[1].z = 1.36;  // SLAM: 1.36 m; 8 risers of 0.176 m (the mean of two) measure 1.408 m
  b.levels[2].z = 2.9;
  b.levels[3].z = 1.5;
  // SLAM's difference within a third of a riser of 8 x 0.1763.
  Flight up = stairs_between(0, 1, 8, 0.1763, 1.36);
  Flight second = up;  // the same pair seen once more, 0.1757 m
  second.rise = 0.1757;
  Flight disagreeing = up;  // 3 risers where SLAM has 1.4 m: joins nothing
  disagreeing.level = 1;
  disagreeing.to_level = 2;
  disagreeing.count = 3;
  disagreeing.level_difference = 1.4;
  Flight ramp;
  ramp.kind = "ramp";
  ramp.level = 1;
  ramp.to_level = 3;
  ramp.rise = 0.33;
  ramp.slope = 5.0 * 3.14159265358979 / 180.0;
  b.flights = {up, second, disagreeing, ramp};
  level_heights_from_stairs(&b);
  EXPECT_DOUBLE_EQ(b.levels[0].z, 0.0);
  EXPECT_NEAR(b.levels[1].z, 8 * 0.176, 1e-9);
  EXPECT_DOUBLE_EQ(b.levels[2].z, 2.9);
  EXPECT_DOUBLE_EQ(b.levels[3].z, 1.5);
  EXPECT_NEAR(b.flights[0].level_difference, 8 * 0.176, 1e-9);
  EXPECT_DOUBLE_EQ(b.flights[2].level_difference, 1.4);
  // The ramp from the moved level follows it.
  EXPECT_NEAR(b.flights[3].rise, 1.5 - 8 * 0.176, 1e-9);
  EXPECT_NEAR(b.flights[3].length, b.flights[3].rise / std::tan(b.flights[3].slope), 1e-9);
  // The script joins the stairs to the levels and writes the risers measured.
  const std::string text = format_building_scene(b, "test");
  EXPECT_NE(text.find("count=8"), std::string::npos) << text;
  EXPECT_NE(text.find("8 risers of 0.176 m"), std::string::npos) << text;
  EXPECT_NE(text.find("add level level_1 z=1.408"), std::string::npos) << text;
}

TEST(LevelHeightsFromStairs, StairsNotReachedFromTheFirstLevelKeepTheirLowerLevelsHeight) {
  Building b;
  b.levels.resize(3);
  b.levels[1].z = -0.05;  // the corridor, joined to the first level by no stairs
  b.levels[2].z = -1.07;  // the street: 6 risers of 0.167 m below the corridor
  b.flights = {stairs_between(2, 1, 6, 0.167, 1.02)};
  level_heights_from_stairs(&b);
  EXPECT_DOUBLE_EQ(b.levels[0].z, 0.0);
  EXPECT_DOUBLE_EQ(b.levels[1].z, -0.05);
  EXPECT_NEAR(b.levels[2].z, -0.05 - 6 * 0.167, 1e-9);
}

// The opening at a flight's head (a gap in a parapet the stair goes down through) is no door:
// its wall is cut there; doorways in the same wall away from the flight stay, on their piece.
TEST(DropWallsInFlights, ADoorwayAtAFlightsHeadIsItsOpeningNotADoor) {
  Building b;
  b.levels.resize(2);
  b.levels[0].walls.walls = {{{-5.0, 0.0}, {5.0, 0.0}, 0.15}};
  b.levels[0].walls.doorways = {{0, 2.0, 0.9, false}, {0, 7.0, 1.1, true}, {0, 9.0, 0.8, false}};
  Flight f;
  f.kind = "stairs";
  f.level = 0;
  f.to_level = 1;
  f.at = {2.0, 0.0};  // its head in the wall's gap, going down -y
  f.yaw = -3.14159265358979 / 2.0;
  f.width = 1.2;
  f.count = 6;
  f.tread = 0.28;
  f.length = 6 * 0.28;
  b.flights = {f};
  drop_walls_in_flights(&b);
  const WallExtraction& e = b.levels[0].walls;
  ASSERT_EQ(e.walls.size(), 2u);
  EXPECT_NEAR(e.walls[0].to.x(), 1.45, 1e-9);
  EXPECT_NEAR(e.walls[1].from.x(), 2.55, 1e-9);
  EXPECT_NEAR(e.walls[1].to.x(), 5.0, 1e-9);
  ASSERT_EQ(e.doorways.size(), 2u);
  EXPECT_EQ(e.doorways[0].wall, 0u);
  EXPECT_DOUBLE_EQ(e.doorways[0].offset, 2.0);
  EXPECT_EQ(e.doorways[1].wall, 1u);
  EXPECT_NEAR(e.doorways[1].offset, 1.45, 1e-9);
}

TEST(DropWallsInFlights, TheSidesOfAFlightGoFromItsLowerLevelAndTheRailsAboveItStay) {
  Building b;
  b.levels.resize(2);
  b.levels[1].transform.dx = 0.5;  // the upper level's frame, half a metre along
  // A flight up +y from (2, 0): 1.2 m wide, 6 x 0.28 m long. Its sides and first riser, as the
  // lower level's laser sees them, and the long wall its top meets.
  b.levels[0].walls.walls = {{{1.4, 0.0}, {1.4, 1.68}, 0.15},
                             {{2.6, 0.0}, {2.6, 1.68}, 0.15},
                             {{1.45, 0.02}, {2.55, 0.02}, 0.15},
                             {{-5.0, 1.7}, {1.4, 1.7}, 0.15}};
  // On the upper level (its frame 0.5 m off): a rail along the flight's side, round its hole
  // (the flight is below this level's laser plane), and a wall well clear.
  b.levels[1].walls.walls = {{{0.9, 0.1}, {0.9, 1.6}, 0.15}, {{-3.0, 0.0}, {-3.0, 1.6}, 0.15}};
  Flight f;
  f.kind = "stairs";
  f.level = 0;
  f.to_level = 1;
  f.at = {2.0, 0.0};
  f.yaw = 3.14159265358979 / 2.0;
  f.width = 1.2;
  f.count = 6;
  f.tread = 0.28;
  f.length = 6 * 0.28;
  b.flights = {f};
  EXPECT_EQ(drop_walls_in_flights(&b), 3u);
  ASSERT_EQ(b.levels[0].walls.walls.size(), 1u);
  EXPECT_DOUBLE_EQ(b.levels[0].walls.walls[0].from.x(), -5.0);
  EXPECT_EQ(b.levels[1].walls.walls.size(), 2u);
  EXPECT_EQ(b.levels[0].walls.flight_walls, 3u);
  for (std::size_t i = 0; i < b.levels.size(); ++i) b.levels[i].map_id = std::to_string(i);
  EXPECT_NE(format_building_scene(b, "test").find("3 more the laser saw were the sides"),
            std::string::npos);
}

// A mezzanine's floor as the free space gave it: the mezzanine (4 x 10 m) and, out through the
// notch of its stair, the strip of the hall its laser saw over the stair (to x = 12). The cut
// takes the footprint out and drops the strip, which holds the robot only on the flight and
// just past its foot; the floor of a level no flight climbs to stays as it was.
TEST(CutFloorsOverFlights, AMezzaninesFloorEndsAtItsStairAndWhatItSawOverItGoes) {
  Building b;
  b.levels.resize(2);
  b.levels[1].transform.dx = 1.0;  // the mezzanine's frame, a metre along the building's
  const auto shifted = [](Polygon p, double dx) {
    for (Eigen::Vector2d& q : p) q.x() += dx;
    return p;
  };
  const Polygon seen = {{0, 0},    {4, 0},   {4, 4.5}, {12, 4.5},
                        {12, 5.5}, {4, 5.5}, {4, 10},  {0, 10}};  // building frame
  b.levels[1].floors = {shifted(seen, -1.0)};
  b.levels[1].floor_areas = {48.0};
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(1, 2), Eigen::Vector2d(1, 8), Eigen::Vector2d(3, 2), Eigen::Vector2d(1, 5),
        Eigen::Vector2d(5, 5), Eigen::Vector2d(6.8, 5)})
    b.levels[1].trajectory.push_back(p - Eigen::Vector2d(1.0, 0.0));
  const Polygon ground = {{0, 0}, {12, 0}, {12, 10}, {0, 10}};
  b.levels[0].floors = {ground};
  b.levels[0].floor_areas = {120.0};
  b.levels[0].trajectory = {{8, 5}};
  // Up from (6, 5) on the ground to the west, 4 m long, 1 m wide: its head at x = 2.
  Flight f;
  f.kind = "stairs";
  f.level = 0;
  f.to_level = 1;
  f.at = {6.0, 5.0};
  f.yaw = 3.14159265358979;
  f.width = 1.0;
  f.count = 14;
  f.tread = 4.0 / 14;
  f.length = 4.0;
  b.flights = {f};
  EXPECT_EQ(cut_floors_over_flights(&b), 1u);
  ASSERT_EQ(b.levels[1].floors.size(), 1u);
  double east = -1e9, area = 0.0;
  const Polygon& floor = b.levels[1].floors[0];
  for (std::size_t i = 0; i < floor.size(); ++i) {
    const Eigen::Vector2d& p = floor[i];
    const Eigen::Vector2d& q = floor[(i + 1) % floor.size()];
    east = std::max(east, p.x() + 1.0);
    area += 0.5 * (p.x() * q.y() - q.x() * p.y());
  }
  EXPECT_LT(east, 4.2);  // the strip out over the hall went
  // The mezzanine less the footprint's part in it (2 x 1.3 m, from the head to the edge).
  EXPECT_NEAR(area, 40.0 - 2.0 * 1.3, 0.6);
  // Its area counts the cells: half a cell wider all round than the outline through their
  // centres (as free_space_outlines counts it).
  EXPECT_NEAR(b.levels[1].floor_areas[0], area + 0.5 * 0.05 * 28.0, 0.3);
  // The ground's floor (the level it starts from) as it was.
  ASSERT_EQ(b.levels[0].floors.size(), 1u);
  EXPECT_EQ(b.levels[0].floors[0], ground);
  // Without the flight, nothing changes.
  b.flights.clear();
  const std::vector<Polygon> before = b.levels[1].floors;
  EXPECT_EQ(cut_floors_over_flights(&b), 0u);
  EXPECT_EQ(b.levels[1].floors, before);
}

}  // namespace
}  // namespace storey::semantics
