#include "storey/sim/buildings.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "simulate_world.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/script/scene.hpp"
#include "storey/sim/simulate.hpp"

namespace storey::sim {
namespace {

namespace fs = std::filesystem;

// Every seed gives a script the checker takes, the same one each time; over seeds, one to four
// storeys, split levels (up a step or a ramp) and not, closed doors between rooms, glass
// partitions.
TEST(BuildingGenerator, EverySeedGivesAValidScriptAndTheSameOneTwice) {
  std::set<int> storeys;
  int split = 0, closed = 0, ramps = 0, glass = 0;
  for (unsigned long long seed = 1; seed <= 30; ++seed) {
    const GeneratedBuilding b = generate_building(seed);
    EXPECT_EQ(b.script, generate_building(seed).script) << seed;
    DiagnosticList d;
    const std::optional<script::Scene> scene =
        script::load_scene_from_string(b.script, "generated.scene", {}, d);
    ASSERT_TRUE(scene) << "seed " << seed << ":\n" << d.to_string();
    ASSERT_NE(scene->find("survey"), nullptr);
    int levels = 0;
    for (const script::Element& e : scene->elements()) levels += e.kind() == "level";
    EXPECT_EQ(levels, b.storeys + (b.split_level ? 1 : 0) + (b.mezzanine ? 1 : 0)) << seed;
    storeys.insert(b.storeys);
    split += b.split_level;
    closed += b.closed_doors;
    ramps += b.ramp;
    glass += b.glass_walls;
    EXPECT_TRUE(b.split_level || !b.ramp) << seed;
    EXPECT_GE(b.rooms, 2 * b.storeys);
  }
  EXPECT_EQ(storeys, (std::set<int>{1, 2, 3, 4}));
  EXPECT_GT(split, 3);
  EXPECT_LT(split, 27);
  EXPECT_GT(closed, 0);
  EXPECT_GT(ramps, 0);
  EXPECT_LT(ramps, split);
  EXPECT_GT(glass, 0);
  EXPECT_NE(generate_building(1).script, generate_building(2).script);
  BuildingGeneratorOptions one;
  one.max_storeys = 1;
  EXPECT_EQ(generate_building(3, one).storeys, 1);
}

// The building's script, checked, and the dataset of its survey simulated (laser, odometry and
// IMU only, the simulator's noise seeded by `seed`), by simulate_world in storey_sim_NAME.
void drive_survey(const GeneratedBuilding& b, const std::string& name, unsigned long long seed,
                  std::optional<Dataset>* run, std::optional<script::Scene>* scene,
                  SimulateReport* report = nullptr) {
  test::SimRun simulated = test::simulate_world(name, b.script, {}, false, seed, "survey", report);
  ASSERT_TRUE(simulated.ok) << name << ":\n" << simulated.diagnostics.to_string();
  ASSERT_TRUE(simulated.dataset) << simulated.diagnostics.to_string();
  *run = std::move(simulated.dataset);
  DiagnosticList d;
  *scene = script::load_scene_from_string(b.script, "generated.scene", {}, d);
  ASSERT_TRUE(*scene) << d.to_string();
}

// The survey drives: the robot reaches every level the building has and enters every level but
// the top one twice (up, then down again), on two seeds with four storeys, one with a split
// level up a ramp.
TEST(BuildingGenerator, TheSurveyVisitsEveryLevelAndComesBackDown) {
  int simulated = 0;
  for (unsigned long long seed = 1; seed <= 40 && simulated < 2; ++seed) {
    BuildingGeneratorOptions o;
    o.min_storeys = 4;
    o.split_level_chance = simulated == 0 ? 1.0 : 0.0;
    o.mezzanine_chance = 0.0;  // the top storey entered once (the mezzanine's test drives one)
    const GeneratedBuilding b = generate_building(seed, o);
    if (b.split_level != (simulated == 0) || b.ramp != (simulated == 0)) continue;
    std::optional<Dataset> run;
    std::optional<script::Scene> scene;
    SimulateReport report;
    ASSERT_NO_FATAL_FAILURE(
        drive_survey(b, "storey_building_" + std::to_string(seed), seed, &run, &scene, &report));
    // The levels in the order the robot was on them, each stay once.
    std::vector<std::string> visits;
    for (const TruthSample& t : run->truth)
      if (visits.empty() || visits.back() != t.level) visits.push_back(t.level);
    std::map<std::string, int> entered;
    for (const std::string& v : visits) ++entered[v];
    EXPECT_EQ(entered.size(), static_cast<std::size_t>(b.storeys + (b.split_level ? 1 : 0)));
    EXPECT_EQ(entered["third"], 1);
    EXPECT_GE(entered["second"], 2);
    EXPECT_GE(entered["first"], 2);
    EXPECT_GE(entered["ground"], 2);
    if (b.split_level) {
      EXPECT_GE(entered["split"], 2);
    }
    EXPECT_NEAR(report.path_length, b.survey_length, 0.05 * b.survey_length);
    ++simulated;
  }
  EXPECT_EQ(simulated, 2);
}

// The wing off the east wall: over seeds, slanted 15 to 45 deg either way, its end curved in
// pieces or straight; its side walls along its angle, the curved end's pieces short. A
// one-storey building's survey drives through the wing's door to its far end, and into the hall.
TEST(BuildingGenerator, AWingIsSlantedItsEndCurvedOrStraightAndTheSurveyDrivesIntoIt) {
  int wings = 0, curved = 0, north = 0, south = 0;
  const auto point = [](const script::Element& e, const char* name) {
    const script::Value* v = e.value(name);
    return std::pair<double, double>{v->items[0].number, v->items[1].number};
  };
  for (unsigned long long seed = 1; seed <= 30; ++seed) {
    const GeneratedBuilding b = generate_building(seed);
    if (!b.wing) continue;
    ++wings;
    curved += b.curved_walls > 0;
    (b.wing_angle_deg > 0 ? north : south) += 1;
    EXPECT_GE(std::abs(b.wing_angle_deg), 15.0) << seed;
    EXPECT_LE(std::abs(b.wing_angle_deg), 45.0) << seed;
    DiagnosticList d;
    const std::optional<script::Scene> scene =
        script::load_scene_from_string(b.script, "generated.scene", {}, d);
    ASSERT_TRUE(scene) << d.to_string();
    const script::Element* side = scene->find("wing_s");
    ASSERT_NE(side, nullptr) << seed;
    const auto [x0, y0] = point(*side, "from");
    const auto [x1, y1] = point(*side, "to");
    EXPECT_NEAR(std::atan2(y1 - y0, x1 - x0) * kDegreesPerRadian, b.wing_angle_deg, 0.1) << seed;
    for (int i = 0; i < b.curved_walls; ++i) {
      const script::Element* piece = scene->find("wing_end" + std::to_string(i));
      ASSERT_NE(piece, nullptr) << seed << " piece " << i;
      const auto [a, c] = point(*piece, "from");
      const auto [e, f] = point(*piece, "to");
      EXPECT_GT(std::hypot(e - a, f - c), 0.2) << seed;
      EXPECT_LT(std::hypot(e - a, f - c), 0.65) << seed;
    }
    EXPECT_EQ(scene->find("wing_end") != nullptr, b.curved_walls == 0) << seed;
  }
  EXPECT_GT(wings, 5);
  EXPECT_LT(wings, 25);
  EXPECT_GT(curved, 0);
  EXPECT_LT(curved, wings);
  EXPECT_GT(north, 0);
  EXPECT_GT(south, 0);
  BuildingGeneratorOptions none;
  none.wing_chance = 0.0;
  EXPECT_FALSE(generate_building(2, none).wing);

  BuildingGeneratorOptions one;
  one.max_storeys = 1;
  one.wing_chance = 1.0;
  const GeneratedBuilding b = generate_building(7, one);
  ASSERT_TRUE(b.wing);
  std::optional<Dataset> run;
  std::optional<script::Scene> scene;
  ASSERT_NO_FATAL_FAILURE(drive_survey(b, "storey_building_wing", 1, &run, &scene));
  // The furthest the robot got past the east wall, along the wing's axis.
  const double east = point(*scene->find("w0_east"), "from").first;
  const double angle = b.wing_angle_deg * kRadiansPerDegree;
  double furthest = 0.0, west = east;
  for (const TruthSample& t : run->truth) {
    furthest = std::max(furthest, (t.pose.x - east) / std::cos(angle));
    west = std::min(west, t.pose.x);
  }
  EXPECT_GT(furthest, 4.0);
  // With no stairs, the hall at the west end is a room the survey drives into too.
  EXPECT_LT(west, 2.0);
}

// The atrium: over seeds, a void over the stair hall's south part in the floors of the first
// storeys, railed (wood or glass); the floor of each such storey has the void as a second hole.
// A two-storey building's survey drives the first storey's gallery, south of the void.
TEST(BuildingGenerator, AnAtriumOpensTheHallsFloorsAndTheSurveyDrivesItsGallery) {
  int atriums = 0, glass = 0;
  for (unsigned long long seed = 1; seed <= 40; ++seed) {
    const GeneratedBuilding b = generate_building(seed);
    if (b.gallery_storeys == 0) continue;
    ++atriums;
    glass += b.glass_parapet;
    EXPECT_LT(b.gallery_storeys, b.storeys) << seed;
    DiagnosticList d;
    const std::optional<script::Scene> scene =
        script::load_scene_from_string(b.script, "generated.scene", {}, d);
    ASSERT_TRUE(scene) << d.to_string();
    for (int k = 1; k < b.storeys; ++k) {
      const script::Element* floor = scene->find("floor" + std::to_string(k));
      ASSERT_NE(floor, nullptr);
      EXPECT_EQ(floor->value("holes")->items.size(), k <= b.gallery_storeys ? 2u : 1u) << seed;
      EXPECT_EQ(scene->find("gallery" + std::to_string(k) + "_s") != nullptr,
                k <= b.gallery_storeys)
          << seed;
    }
  }
  EXPECT_GT(atriums, 3);
  EXPECT_GT(glass, 0);
  EXPECT_LT(glass, atriums);

  BuildingGeneratorOptions two;
  two.min_storeys = two.max_storeys = 2;
  two.gallery_chance = 1.0;
  two.wing_chance = 0.0;
  GeneratedBuilding b;
  for (unsigned long long seed = 1; seed <= 10 && b.gallery_storeys == 0; ++seed)
    b = generate_building(seed, two);
  ASSERT_EQ(b.gallery_storeys, 1);
  std::optional<Dataset> run;
  std::optional<script::Scene> scene;
  ASSERT_NO_FATAL_FAILURE(drive_survey(b, "storey_building_atrium", 1, &run, &scene));
  const script::Value* rail = scene->find("gallery1_s")->value("from");
  const double void_x0 = rail->items[0].number, south = rail->items[1].number;
  const script::Value* east = scene->find("gallery1_e")->value("from");
  int on_gallery = 0;  // samples on the first storey south of the void, beside it
  for (const TruthSample& t : run->truth)
    on_gallery += t.level == "first" && t.pose.y < south && t.pose.x > void_x0 &&
                  t.pose.x < east->items[0].number;
  EXPECT_GT(on_gallery, 20);
}

// The mezzanine: over seeds, a level of its own part way up the top storey's hall (2 to 4
// risers below a storey's height, never over a storey an atrium opens), with a stair up to it,
// its floor, a parapet along its edge and the hall's walls raised above the storey's to give it
// headroom. A one-storey building's survey drives under it, climbs it and tours it to its edge.
TEST(BuildingGenerator, AMezzanineIsALevelPartWayUpTheTopStoreysHallAndTheSurveyDrivesIt) {
  int mezzanines = 0, glass = 0;
  for (unsigned long long seed = 1; seed <= 40; ++seed) {
    const GeneratedBuilding b = generate_building(seed);
    if (!b.mezzanine) continue;
    ++mezzanines;
    glass += b.mezzanine_glass_parapet;
    EXPECT_TRUE(b.storeys == 1 || b.gallery_storeys < b.storeys - 1) << seed;
    DiagnosticList d;
    const std::optional<script::Scene> scene =
        script::load_scene_from_string(b.script, "generated.scene", {}, d);
    ASSERT_TRUE(scene) << d.to_string();
    const script::Element* stairs = nullptr;
    for (const script::Element& e : scene->elements())
      if (e.kind() == "stairs" && e.value("to")->text == "mezzanine") stairs = &e;
    ASSERT_NE(stairs, nullptr) << seed;
    const std::string top = script::level_of(*scene, *stairs);
    const double storey_z = scene->find(top)->value("z")->number;
    const double storey_height = scene->find(top)->value("height")->number;
    EXPECT_NEAR(scene->find("mezzanine")->value("z")->number - storey_z, b.mezzanine_rise, 1e-3);
    EXPECT_GE(b.mezzanine_rise, 2.1) << seed;
    EXPECT_LE(b.mezzanine_rise, storey_height - 0.25) << seed;
    const script::Element* floor = scene->find("floor_mezzanine");
    ASSERT_NE(floor, nullptr) << seed;
    EXPECT_EQ(script::level_of(*scene, *floor), "mezzanine");
    ASSERT_NE(scene->find("mezzanine_edge_s"), nullptr) << seed;
    // Its walls its own above its floor, the storey's below it.
    const script::Element* west = scene->find("mezzanine_w");
    ASSERT_NE(west, nullptr) << seed;
    EXPECT_EQ(script::level_of(*scene, *west), "mezzanine");
    EXPECT_GE(west->value("height")->number, 2.3) << seed;
    const script::Element* below = scene->find("w" + std::to_string(b.storeys - 1) + "_west");
    ASSERT_NE(below, nullptr) << seed;
    EXPECT_NEAR(below->value("height")->number, b.mezzanine_rise, 0.01) << seed;
    const script::Element* raised = scene->find("hall" + std::to_string(b.storeys - 1) + "_high_e");
    ASSERT_NE(raised, nullptr) << seed;
    EXPECT_GE(raised->value("base")->number + raised->value("height")->number,
              b.mezzanine_rise + 2.3)
        << seed;
  }
  EXPECT_GT(mezzanines, 5);
  EXPECT_LT(mezzanines, 30);
  EXPECT_GT(glass, 0);
  EXPECT_LT(glass, mezzanines);
  BuildingGeneratorOptions none;
  none.mezzanine_chance = 0.0;
  EXPECT_FALSE(generate_building(5, none).mezzanine);

  BuildingGeneratorOptions one;
  one.max_storeys = 1;
  one.mezzanine_chance = 1.0;
  one.split_level_chance = one.wing_chance = 0.0;
  const GeneratedBuilding b = generate_building(1, one);
  ASSERT_TRUE(b.mezzanine);
  std::optional<Dataset> run;
  std::optional<script::Scene> scene;
  ASSERT_NO_FATAL_FAILURE(drive_survey(b, "storey_building_mezzanine", 1, &run, &scene));
  const script::Value* outline = scene->find("floor_mezzanine")->value("points");
  const double edge = outline->items[1].items[0].number;
  std::vector<std::string> visits;
  double furthest = 0.0;  // east on the mezzanine, standing on its floor
  int under = 0;          // samples on the ground storey under it
  for (const TruthSample& t : run->truth) {
    if (visits.empty() || visits.back() != t.level) visits.push_back(t.level);
    if (t.level == "mezzanine" && std::abs(t.pose.z - b.mezzanine_rise) < 0.02)
      furthest = std::max(furthest, t.pose.x);
    under += t.level == "ground" && t.pose.x < edge - 0.5;
  }
  EXPECT_EQ(visits, (std::vector<std::string>{"ground", "mezzanine", "ground"}));
  EXPECT_GT(furthest, edge - 1.0);
  EXPECT_GT(under, 100);
}

}  // namespace
}  // namespace storey::sim
