// The SLAM stage end to end on a simulated run: the test site's building, a short tour from the
// laboratory down to the street and back up to the office, mapped with the test site's settings;
// and the semantic extraction on its maps.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "scratch_path.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/building.hpp"
#include "storey/semantics/evaluation.hpp"
#include "storey/semantics/flights.hpp"
#include "storey/sim/ground_worlds.hpp"
#include "storey/sim/simulate.hpp"
#include "storey/slam/evaluation.hpp"
#include "storey/slam/mapping.hpp"
#include "storey/slam/options.hpp"

namespace storey::pipeline {
namespace {
using namespace storey::slam;

namespace fs = std::filesystem;

// A stairs world of the generator (odd seeds are stairs) that no model was trained on.
constexpr unsigned long long kStairsWorldSeed = 2001;

// Office -> corridor -> street -> corridor again -> office again: five visits of three
// levels, two of them to a level already known. Short, so that it stays quick under the
// sanitizers.
const char* kTour =
    "include \"building.scene\"\n"
    "change office_door open=90\n"
    "navigate path tour level=lab eye=1.0 pitch=-25 fps=2 points=[\n"
    "  (12, 7.5), (12, 3.6), (14, 3.6), (14, 1), (12.5, 1), (12.5, 0.9), (14, 0.9),\n"
    "  (14, 3.6), (12, 3.6), (12, 6.5), (15, 6.5),\n"
    "]\n";

struct TourRun {
  fs::path dir;
  std::optional<Dataset> dataset;
};

// Simulated once for the tests below.
const TourRun& tour() {
  static const TourRun run = [] {
    TourRun r;
    // One directory per process: ctest runs the tests below side by side, each simulating.
    const fs::path base = storey::scratch_path("storey_mapping_tour_" + std::to_string(::getpid()));
    fs::remove_all(base);
    fs::create_directories(base);
    const fs::path site = fs::path(STOREY_SOURCE_DIR) / "examples" / "test-site";
    fs::copy_file(site / "building.scene", base / "building.scene");
    fs::copy_file(site / "materials.scene", base / "materials.scene");
    std::string why;
    EXPECT_TRUE(write_file_atomically(base / "tour.scene", kTour, &why)) << why;
    sim::SimulateRequest request;
    request.world = base / "tour.scene";
    request.path = "tour";
    request.output = base / "run";
    // A quarter of the camera's pixels: a quicker render, still enough features for the steps.
    CameraCalibration& c = request.options.calibration.camera;
    c.width /= 2;
    c.height /= 2;
    c.fx /= 2;
    c.fy /= 2;
    c.cx = (c.width - 1) / 2.0;
    c.cy = (c.height - 1) / 2.0;
    sim::SimulateReport report;
    DiagnosticList d;
    EXPECT_TRUE(sim::simulate(request, &report, d)) << d.to_string();
    r.dir = request.output;
    r.dataset = read_dataset(r.dir, d);
    EXPECT_TRUE(r.dataset) << d.to_string();
    return r;
  }();
  return run;
}

MappingOptions test_site_options() {
  MappingOptions options;
  DiagnosticList d;
  EXPECT_TRUE(read_mapping_options(
      fs::path(STOREY_SOURCE_DIR) / "examples" / "test-site" / "slam.yaml", &options, d))
      << d.to_string();
  return options;
}

// The tour mapped with the test site's settings, once for the tests below. (With the defaults
// its street, 24 s in front of one facade with two turns on the spot, is 4.6 to 8.2 cm over
// four simulator seeds, above these tests' 5 cm: the facade fixes nothing along it, and a turn
// on the spot moves the pose along it by up to 7 cm. The demo's survey, driven longer there,
// is 3.4 cm with the defaults.)
struct TourMap {
  std::optional<MultiLevelMap> map;
  MappingReport report;
  DiagnosticList diagnostics;
};
const TourMap& tour_map() {
  static const TourMap mapped = [] {
    TourMap m;
    const TourRun& run = tour();
    if (run.dataset)
      m.map =
          map_recording(*run.dataset, test_site_options(), m.diagnostics, &m.report, {}, run.dir);
    return m;
  }();
  return mapped;
}

TEST(MapRecording, FindsTheThreeLevelsTheirHeightsAndMapsEachWithinFiveCentimetres) {
  const TourRun& run = tour();
  ASSERT_TRUE(run.dataset);
  const TourMap& mapped = tour_map();
  const DiagnosticList& d = mapped.diagnostics;
  const MappingReport& report = mapped.report;
  const std::optional<MultiLevelMap>& map = mapped.map;
  ASSERT_TRUE(map) << d.to_string();
  EXPECT_FALSE(d.has_errors()) << d.to_string();
  // Down the step, down the stair, up the stair, up the step: at least those four.
  EXPECT_GE(report.transitions.size(), 4u);
  const TruthErrors e = truth_errors(*map, run.dataset->truth);
  EXPECT_EQ(e.truth_levels, 3u);
  ASSERT_EQ(e.levels, 3u) << "the corridor and the lab, visited again, are merged";
  std::vector<std::string> seen;
  for (const LevelError& l : e.per_level) {
    SCOPED_TRACE(l.truth_level);
    seen.push_back(l.truth_level);
    EXPECT_LT(l.ate_rmse, 0.05);
    EXPECT_GT(l.rpe.pairs, 100u);
    EXPECT_LT(l.rpe.translation_rmse, 0.05);  // per metre driven
    EXPECT_LT(l.rpe.rotation_rmse, 0.02);
    // The target is 1 cm, met on the survey (3 mm, 7 mm); here the half-size camera
    // finds too few features on 4 of the stair's 8 frame pairs, and IMU and odometry read the
    // way down short (the street: 2.1 cm, the corridor 4 mm). Before 24290c1 the street was
    // 1.1 cm: dead reckoning then took the flight's length along the slope as its length in
    // the plane, and other pairs agreed with it.
    EXPECT_LT(std::abs(l.z_error), 0.025);
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<std::string>{"corridor", "lab", "street"}));
  // The last scan, in the office again, is on the level of the first.
  EXPECT_EQ(map->level_of.front(), map->level_of.back());
}

// The next stage on the same maps: the building's walls against the world the tour was driven
// through (docs/semantics.md; the survey, which sees more, gives 97.6 % and 97.1 %). The levels are
// fitted to the world one by one: their alignment to each other is SLAM's, 12 cm off here.
TEST(MapRecording, TheToursMapsGiveTheBuildingsWalls) {
  const TourRun& run = tour();
  ASSERT_TRUE(run.dataset);
  const std::optional<MultiLevelMap>& map = tour_map().map;
  ASSERT_TRUE(map) << tour_map().diagnostics.to_string();
  DiagnosticList d;
  const semantics::Building building =
      semantics::extract_building(*map, semantics::ExtractionOptions{});
  const std::optional<script::Scene> extracted = script::load_scene_from_string(
      semantics::format_building_scene(building, "tour"), "tour-building.scene", {}, d);
  const std::optional<script::Scene> truth =
      script::load_scene(run.dir / "truth" / "world.scene", {}, d);
  ASSERT_TRUE(extracted && truth) << d.to_string();
  semantics::SemanticEvaluationOptions options;
  options.laser_height = run.dataset->calibration.laser_to_robot.z;
  const semantics::SemanticErrors e =
      semantics::evaluate_semantics(*extracted, *truth, *map, run.dataset->truth, options);
  for (const semantics::LevelSemanticErrors& l : e.per_level) EXPECT_LT(l.alignment_rmse, 0.05);
  // The tour sees less than the survey, much of it in passing through doors (the laboratory's
  // partition as dots from the office), and a shelf stands against the office's east wall:
  // recall 82 % and precision 80 % here, every metre written twice or on another level counted
  // false (88 % before they were): the corridor writes 7.1 m of the laboratory's walls again,
  // its alignment to the laboratory 12 cm off (SLAM's), beyond the 10 cm within which split
  // levels' shared walls are written once, and 3.3 m of the laboratory's match only the
  // corridor's walls.
  EXPECT_GT(e.truth_seen_length, 50.0);  // 68 m, each piece once
  EXPECT_GT(e.recall(), 0.75);
  EXPECT_GT(e.precision(), 0.75);
  EXPECT_LT(e.endpoint_error_mean, 0.1);
}

// The whole pipeline on a generated world the classifier was not trained on (the training
// worlds are seeds 1 to 148, the held-out ones 1001 to 1016): driven up a flight of stairs and back
// down, mapped, extracted with the stairs, and measured against the world.
TEST(GroundWorld, TheStairsOfAWorldNotTrainedOnAreFoundMeasuredAndPlaced) {
  const sim::GroundWorld world = sim::make_ground_world(kStairsWorldSeed);
  ASSERT_EQ(world.element, "stairs");
  const fs::path base = storey::scratch_path("storey_ground_world_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  DiagnosticList d;
  ASSERT_TRUE(sim::ensure_ground_world(kStairsWorldSeed, base, {}, {}, d)) << d.to_string();
  const fs::path run_dir = base / "run";
  const std::optional<Dataset> run = read_dataset(run_dir, d);
  ASSERT_TRUE(run) << d.to_string();
  const std::optional<MultiLevelMap> map =
      map_recording(*run, MappingOptions{}, d, nullptr, {}, run_dir);
  ASSERT_TRUE(map) << d.to_string();
  ASSERT_EQ(map->levels.size(), 2u);

  semantics::Building building = semantics::extract_building(*map, semantics::ExtractionOptions{});
  semantics::FlightDetection detection;
  ASSERT_TRUE(semantics::detect_flights(run_dir, *run, *map, semantics::GroundClassifier::builtin(),
                                        {}, &detection, d))
      << d.to_string();
  semantics::add_flights(&building, detection.flights);
  ASSERT_EQ(building.flights.size(), 1u);
  EXPECT_EQ(building.flights[0].kind, "stairs");
  ASSERT_TRUE(building.flights[0].to_level);
  EXPECT_NE(*building.flights[0].to_level, building.flights[0].level);

  const std::optional<script::Scene> extracted = script::load_scene_from_string(
      semantics::format_building_scene(building, "ground world"), "building.scene", {}, d);
  const std::optional<script::Scene> truth =
      script::load_scene(run_dir / "truth" / "world.scene", {}, d);
  ASSERT_TRUE(extracted && truth) << d.to_string();
  const semantics::SemanticErrors e = semantics::evaluate_semantics(
      *extracted, *truth, *map, run->truth, semantics::SemanticEvaluationOptions{});
  ASSERT_EQ(e.flights.size(), 1u);
  const semantics::FlightMatch& f = e.flights[0];
  ASSERT_FALSE(f.found_id.empty());
  // The targets: rise and tread within 5 %.
  EXPECT_LT(std::abs(f.rise_error), 0.05);
  EXPECT_LT(std::abs(f.tread_error), 0.05);
  EXPECT_EQ(f.count_error, 0);
  EXPECT_LT(std::abs(f.width_error), 0.1);
  // Placed within 15 cm of where the lower level's map has it: that map itself is off the
  // world by its fit's error (a corridor with few features along it, 0.65 m in this world:
  // SLAM's, not this stage's).
  double fit = 0.0;
  for (const semantics::LevelSemanticErrors& l : e.per_level)
    if (l.truth_level == "low") fit = l.alignment_rmse;
  EXPECT_LT(f.position_error, fit + 0.15);
  EXPECT_LT(f.yaw_error_deg, 2.0);
  fs::remove_all(base);
}

TEST(MapRecording, AMissingStereoFrameFallsBackToImuAndOdometryWithAWarning) {
  const TourRun& run = tour();
  ASSERT_TRUE(run.dataset);
  // The frames of the stair down and up (between the corridor and the street) are gone.
  Dataset damaged = *run.dataset;
  std::size_t removed = 0;
  for (StereoFrame& f : damaged.stereo) {
    const auto truth =
        std::find_if(damaged.truth.begin(), damaged.truth.end(),
                     [&](const TruthSample& t) { return t.timestamp >= f.timestamp; });
    if (truth != damaged.truth.end() && truth->pose.z < -0.1 && truth->pose.z > -0.9) {
      f.left = "stereo/missing_left.png";
      ++removed;
    }
  }
  ASSERT_GT(removed, 0u);
  DiagnosticList d;
  MappingReport report;
  const std::optional<MultiLevelMap> map =
      map_recording(damaged, test_site_options(), d, &report, {}, run.dir);
  ASSERT_TRUE(map) << d.to_string();
  EXPECT_NE(d.to_string().find("stereo frame(s) of a transition are missing"), std::string::npos)
      << d.to_string();
  const TruthErrors e = truth_errors(*map, damaged.truth);
  EXPECT_EQ(e.levels, 3u);
  for (const LevelError& l : e.per_level) EXPECT_LT(std::abs(l.z_error), 0.05) << l.truth_level;
}

}  // namespace
}  // namespace storey::pipeline
