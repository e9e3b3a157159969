#include "storey/semantics/evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "painted_map.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/building.hpp"

namespace storey::semantics {
namespace {

std::optional<script::Scene> load(const std::string& text, DiagnosticList& d) {
  return script::load_scene_from_string(text, "building.scene", {}, d);
}

// The truth of the two rooms as a world script, and a map directory of the painted map whose
// frame is the world's turned and shifted (as a SLAM map is: its origin where the robot started).
struct Evaluated {
  std::string truth_text =
      "add level lab z=0\n"
      "add wall s level=lab from=(0, 0) to=(10, 0) thickness=0.15\n"
      "add wall e level=lab from=(10, 0) to=(10, 6) thickness=0.15\n"
      "add wall n level=lab from=(10, 6) to=(0, 6) thickness=0.15\n"
      "add wall w level=lab from=(0, 6) to=(0, 0) thickness=0.15\n"
      "add wall mid level=lab from=(5, 0) to=(5, 6) thickness=0.15\n"
      "add door d wall=mid offset=3 width=1 open=90\n";
  MultiLevelMap maps;
  std::vector<TruthSample> truth;
  Evaluated() {
    const painted::TwoRooms rooms;
    LevelMap level;
    level.id = "0";
    level.grid = rooms.map;
    maps.levels.push_back(level);
    // The robot drives through both rooms; its map frame is the world's.
    for (int i = 0; i <= 80; ++i) {
      const double x = 1.0 + 0.1 * i, y = 3.0 + 0.5 * std::sin(0.2 * i);
      maps.trajectory.push_back({0.1 * i, {x, y, 0.0}});
      maps.level_of.push_back(0);
      TruthSample t;
      t.timestamp = 0.1 * i;
      t.pose.x = x;
      t.pose.y = y;
      t.level = "lab";
      truth.push_back(t);
    }
  }
};

TEST(SemanticEvaluation, TheExtractedTwoRoomsMatchTheirTruth) {
  const Evaluated ev;
  DiagnosticList d;
  const std::optional<script::Scene> truth = load(ev.truth_text, d);
  ASSERT_TRUE(truth) << d.to_string();
  const Building building = extract_building(ev.maps, ExtractionOptions{});
  const std::optional<script::Scene> extracted = load(format_building_scene(building, "x"), d);
  ASSERT_TRUE(extracted) << d.to_string();
  const SemanticErrors e =
      evaluate_semantics(*extracted, *truth, ev.maps, ev.truth, SemanticEvaluationOptions{});
  EXPECT_LT(e.alignment_rmse, 1e-9);
  // The walls' inner faces are what the laser saw: about 31 m of the 32 m of centre lines.
  EXPECT_GT(e.truth_seen_length, 28.0);
  EXPECT_GT(e.recall(), 0.95);
  EXPECT_GT(e.precision(), 0.95);
  EXPECT_EQ(e.truth_doors_seen, 1u);
  EXPECT_EQ(e.doors_found, 1u);
  EXPECT_TRUE(e.false_doors.empty());
  EXPECT_LT(e.endpoint_error_mean, 0.05);
  // A closed door in the south wall (its leaf in the opening: the laser sees the wall the map
  // has) is no doorway to find.
  const std::optional<script::Scene> closed =
      load(ev.truth_text + "add door shut wall=s offset=7 width=0.9 open=0\n", d);
  ASSERT_TRUE(closed) << d.to_string();
  const SemanticErrors c =
      evaluate_semantics(*extracted, *closed, ev.maps, ev.truth, SemanticEvaluationOptions{});
  EXPECT_EQ(c.truth_doors_seen, 1u);
  EXPECT_EQ(c.doors_found, 1u);
}

TEST(SemanticEvaluation, WallsOffByMoreThanTheToleranceDoNotMatch) {
  const Evaluated ev;
  DiagnosticList d;
  const std::optional<script::Scene> truth = load(ev.truth_text, d);
  // The partition 10 cm off its place, the outer walls right.
  const std::string shifted =
      "add level level_0 z=0 name=\"0\"\n"
      "add wall a level=level_0 from=(0, 0) to=(10, 0) thickness=0.15\n"
      "add wall b level=level_0 from=(10, 0) to=(10, 6) thickness=0.15\n"
      "add wall c level=level_0 from=(10, 6) to=(0, 6) thickness=0.15\n"
      "add wall f level=level_0 from=(0, 6) to=(0, 0) thickness=0.15\n"
      "add wall g level=level_0 from=(5.1, 0) to=(5.1, 6) thickness=0.15\n";
  const std::optional<script::Scene> extracted = load(shifted, d);
  ASSERT_TRUE(truth && extracted) << d.to_string();
  const SemanticErrors e =
      evaluate_semantics(*extracted, *truth, ev.maps, ev.truth, SemanticEvaluationOptions{});
  // 6 m of 38 m of extracted wall is off: precision about 84 %; and the partition's 5 m seen
  // (beside its doorway) of the about 37 m seen are missed.
  EXPECT_NEAR(e.precision(), 32.0 / 38.0, 0.02);
  EXPECT_NEAR(e.recall(), 32.0 / 37.0, 0.02);
  EXPECT_EQ(e.doors_found, 0u);
  // The doorway seen and not found is named, at its centre.
  ASSERT_EQ(e.missed_doors.size(), 1u);
  EXPECT_EQ(e.missed_doors[0].first, "d");
  EXPECT_NEAR(e.missed_doors[0].second.x(), 5.0, 1e-9);
  EXPECT_NEAR(e.missed_doors[0].second.y(), 3.0, 1e-9);
  // A door where the world has none is false; one in the truth's closed door is not.
  const std::optional<script::Scene> doors = load(
      shifted + "add door x wall=c offset=2 width=0.9\nadd door y wall=a offset=7 width=0.9\n", d);
  const std::optional<script::Scene> closed =
      load(ev.truth_text + "add door shut wall=s offset=7 width=0.9 open=0\n", d);
  ASSERT_TRUE(doors && closed) << d.to_string();
  const SemanticErrors f =
      evaluate_semantics(*doors, *closed, ev.maps, ev.truth, SemanticEvaluationOptions{});
  EXPECT_EQ(f.false_doors, std::vector<std::string>{"x"});
}

// Stairs stacked in one hall (the ground's up to the first storey, the second's up to the
// third, above it): each is matched by the flight that climbs from its height, none twice.
TEST(SemanticEvaluation, StackedStairsAreMatchedByTheHeightTheyClimbFrom) {
  const Evaluated ev;
  DiagnosticList d;
  const std::string stairs =
      "add level up z=1.5\nadd level top z=3\nadd level roof z=4.5\n"
      "add stairs a level=lab to=up at=(2, 1) yaw=90 count=9 tread=0.3 width=1.2\n"
      "add stairs b level=top to=roof at=(2, 1) yaw=90 count=9 tread=0.3 width=1.2\n";
  const std::optional<script::Scene> truth = load(ev.truth_text + stairs, d);
  const std::optional<script::Scene> extracted = load(
      "add level level_0 z=0 name=\"0\"\nadd level level_1 z=1.5 name=\"1\"\n"
      "add level level_2 z=3 name=\"2\"\nadd level level_3 z=4.5 name=\"3\"\n"
      "add stairs high level=level_2 to=level_3 at=(2, 1.05) yaw=90 count=9 tread=0.3 "
      "width=1.2\n"
      "add stairs low level=level_0 to=level_1 at=(2, 1.1) yaw=90 count=9 tread=0.3 width=1.2\n",
      d);
  ASSERT_TRUE(truth && extracted) << d.to_string();
  const SemanticErrors e =
      evaluate_semantics(*extracted, *truth, ev.maps, ev.truth, SemanticEvaluationOptions{});
  ASSERT_EQ(e.flights.size(), 2u);
  for (const FlightMatch& m : e.flights) EXPECT_EQ(m.found_id, m.truth_id == "a" ? "low" : "high");
  EXPECT_EQ(e.false_flights, 0u);
}

TEST(SemanticEvaluation, AFlightIsMatchedByKindAndItsErrorsMeasured) {
  const Evaluated ev;
  DiagnosticList d;
  const std::optional<script::Scene> truth =
      load(ev.truth_text +
               "add level up z=1.5\n"
               "add stairs flight level=lab to=up at=(2, 1) yaw=90 count=9 tread=0.3 width=1.2\n"
               "add ramp slope level=lab to=up at=(7, 1) yaw=90 length=4 width=1.5\n",
           d);
  // Found: the stairs 10 cm further on, a riser more at the same height, 5 % narrower; no ramp.
  const std::optional<script::Scene> extracted = load(
      "add level level_0 z=0 name=\"0\"\nadd level level_1 z=1.5 name=\"1\"\n"
      "add stairs s0 level=level_0 to=level_1 at=(2, 1.1) yaw=90 count=10 tread=0.3 "
      "width=1.14\n",
      d);
  ASSERT_TRUE(truth && extracted) << d.to_string();
  const SemanticErrors e =
      evaluate_semantics(*extracted, *truth, ev.maps, ev.truth, SemanticEvaluationOptions{});
  EXPECT_EQ(e.extracted_flights, 1u);
  ASSERT_EQ(e.flights.size(), 2u);
  const FlightMatch& stairs = e.flights[0].kind == "stairs" ? e.flights[0] : e.flights[1];
  const FlightMatch& ramp = e.flights[0].kind == "stairs" ? e.flights[1] : e.flights[0];
  EXPECT_EQ(stairs.truth_id, "flight");
  EXPECT_EQ(stairs.found_id, "s0");
  EXPECT_NEAR(stairs.position_error, 0.1, 1e-6);
  EXPECT_NEAR(stairs.yaw_error_deg, 0.0, 1e-6);
  EXPECT_NEAR(stairs.width_error, -0.05, 1e-6);
  EXPECT_EQ(stairs.count_error, 1);
  EXPECT_NEAR(stairs.rise_error, 9.0 / 10.0 - 1.0, 1e-6);  // 1.5 m over 10 risers, not 9
  EXPECT_NEAR(stairs.tread_error, 0.0, 1e-6);
  EXPECT_EQ(ramp.truth_id, "slope");
  EXPECT_TRUE(ramp.found_id.empty());  // not found
}

// Every metre written twice is false, and so is a wall of another level (a 4 m wall of a pit
// below the lab, which the lab's laser plane cuts); a wall that bounds two levels' floors counts
// on either, once. The floors' overlap, the level of every pose, the elements by kind and the
// flights that match nothing are measured too.
TEST(SemanticEvaluation, DuplicatesAndWallsOfOtherLevelsAreNotPrecise) {
  const Evaluated ev;
  DiagnosticList d;
  const std::optional<script::Scene> truth =
      load(ev.truth_text +
               "add level pit z=-1\n"
               "add wall deep level=pit from=(0, -3) to=(10, -3) thickness=0.15 height=4\n"
               "add floor lab_floor level=lab points=[(0, 0), (10, 0), (10, 6), (0, 6)]\n",
           d);
  const std::string walls =
      "add level level_0 z=0 name=\"0\"\nadd level level_1 z=1.5 name=\"1\"\n"
      "add wall a level=level_0 from=(0, 0) to=(10, 0) thickness=0.15\n"
      "add wall b level=level_0 from=(10, 0) to=(10, 6) thickness=0.15\n"
      "add wall c level=level_0 from=(10, 6) to=(0, 6) thickness=0.15\n"
      "add wall f level=level_0 from=(0, 6) to=(0, 0) thickness=0.15\n"
      "add wall g level=level_0 from=(5, 0) to=(5, 6) thickness=0.15\n"
      "add floor half level=level_0 points=[(0, 0), (5, 0), (5, 6), (0, 6)]\n";
  const std::optional<script::Scene> once = load(walls, d);
  // The same, with the south wall written again 2 cm off, the pit's wall, and a false stair.
  const std::optional<script::Scene> twice =
      load(walls +
               "add wall a2 level=level_0 from=(0, 0.02) to=(10, 0.02) thickness=0.15\n"
               "add wall p level=level_0 from=(0, -3) to=(10, -3) thickness=0.15\n"
               "add stairs s level=level_0 to=level_1 at=(2, 2) yaw=0 count=8\n",
           d);
  ASSERT_TRUE(truth && once && twice) << d.to_string();
  const SemanticErrors a =
      evaluate_semantics(*once, *truth, ev.maps, ev.truth, SemanticEvaluationOptions{});
  const SemanticErrors b =
      evaluate_semantics(*twice, *truth, ev.maps, ev.truth, SemanticEvaluationOptions{});
  EXPECT_GT(a.precision(), 0.95);
  EXPECT_NEAR(a.duplicate_length, 0.0, 1e-9);
  EXPECT_NEAR(b.duplicate_length, 10.0, 0.2);
  EXPECT_NEAR(b.wrong_level_length, 10.0, 0.2);
  EXPECT_NEAR(b.extracted_length, a.extracted_length + 20.0, 0.2);
  EXPECT_NEAR(b.precise_length, a.precise_length, 0.2);
  EXPECT_NEAR(b.recall(), a.recall(), 1e-9);
  // Half the lab's floor.
  ASSERT_EQ(a.per_level.size(), 1u);
  EXPECT_NEAR(a.per_level[0].floor_iou, 0.5, 0.02);
  EXPECT_NEAR(a.per_level[0].truth_floor_area, 60.0, 1.0);
  EXPECT_NEAR(a.per_level[0].floor_area, 30.0, 1.0);
  // Every pose on the lab, which is map level 0.
  ASSERT_EQ(b.level_assignment.size(), 1u);
  EXPECT_EQ(b.level_assignment.at("lab").at("0"), ev.truth.size());
  EXPECT_EQ(b.element_counts.at("wall").first, 7u);
  EXPECT_EQ(b.element_counts.at("wall").second, 6u);
  EXPECT_EQ(b.element_counts.at("stairs").first, 1u);
  EXPECT_EQ(b.element_counts.at("stairs").second, 0u);
  EXPECT_EQ(b.false_flights, 1u);
  EXPECT_EQ(a.false_flights, 0u);
}

// A wall between split levels bounds both floors: either level may write it, once.
TEST(SemanticEvaluation, AWallBetweenSplitLevelsCountsOnEitherOnce) {
  const Evaluated ev;
  DiagnosticList d;
  // The lab's south wall also bounds a corridor 5 cm lower, south of it.
  const std::optional<script::Scene> truth =
      load(ev.truth_text +
               "add level corridor z=-0.05\n"
               "add floor corridor_floor level=corridor points=[(0, -2), (10, -2), (10, -0.075), "
               "(0, -0.075)]\n",
           d);
  ASSERT_TRUE(truth) << d.to_string();
  // The poses on the corridor: the map's level is the corridor.
  std::vector<TruthSample> poses = ev.truth;
  for (TruthSample& t : poses) t.level = "corridor";
  const std::optional<script::Scene> extracted = load(
      "add level level_0 z=0 name=\"0\"\n"
      "add wall a level=level_0 from=(0, 0) to=(10, 0) thickness=0.15\n",
      d);
  ASSERT_TRUE(extracted) << d.to_string();
  const SemanticErrors e =
      evaluate_semantics(*extracted, *truth, ev.maps, poses, SemanticEvaluationOptions{});
  ASSERT_EQ(e.per_level.size(), 1u);
  EXPECT_EQ(e.per_level[0].truth_level, "corridor");
  EXPECT_NEAR(e.wrong_level_length, 0.0, 1e-9);
  EXPECT_NEAR(e.precise_length, 10.0, 0.2);
}

}  // namespace
}  // namespace storey::semantics
