// Semantic extraction: the walls, doorways, floors and obstacles found on the test site's
// simulated survey (mapped by SLAM, measured against the world it was simulated in), and on
// real maps (Willow Garage's map_server map; ACES and Freiburg 079 mapped from their corrected
// poses), with the time each takes. Prints figures; never fails on time. The five steps' images
// of every map go to out/semantics-bench/.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "storey/core/dataset.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/building.hpp"
#include "storey/semantics/evaluation.hpp"
#include "storey/slam/mapping.hpp"
#include "storey/slam/options.hpp"

namespace fs = std::filesystem;
using namespace storey;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Extracts, writes the images, and prints a line; returns the building.
semantics::Building extract(const std::string& name, const MultiLevelMap& maps,
                            const fs::path& images) {
  const auto start = std::chrono::steady_clock::now();
  const semantics::Building b = semantics::extract_building(
      maps, semantics::ExtractionOptions{},
      [&](const std::string& level, const semantics::WallDebugImages& d) {
        for (const auto& [step, image] : d.steps())
          cv::imwrite((images / fmt::format("{}_level_{}_{}.png", name, level, step)).string(),
                      *image);
      });
  const double seconds = seconds_since(start);
  std::size_t walls = 0, doors = 0, floors = 0, obstacles = 0, furniture = 0;
  double length = 0.0;
  for (const semantics::LevelStructures& l : b.levels) {
    walls += l.walls.walls.size();
    for (const semantics::WallSegment& w : l.walls.walls) length += w.length();
    doors += l.walls.doorways.size();
    floors += l.floors.size();
    obstacles += l.obstacles.size();
    furniture += l.walls.furniture_segments;
  }
  fmt::print("{:<22} {:>6} {:>8.1f} {:>7} {:>7} {:>9} {:>10} {:>9.3f}\n", name, walls, length,
             doors, floors, obstacles, furniture, seconds);
  return b;
}

std::optional<MultiLevelMap> map_log(const fs::path& log_path, double* seconds) {
  DiagnosticList d;
  Dataset log;
  if (!read_carmen_log(log_path, &log, d)) return std::nullopt;
  slam::MappingReport report;
  const auto start = std::chrono::steady_clock::now();
  auto maps = slam::map_recording(log, slam::MappingOptions{}, d, &report);
  *seconds = seconds_since(start);
  return maps;
}

}  // namespace

// semantics_bench [DATASET [SETTINGS.yaml]]: the simulated survey (out/survey by default, as
// tools/demo.sh writes it), mapped with the default settings or those of storey map --config.
int main(int argc, char** argv) {
  const fs::path root = STOREY_SOURCE_DIR;
  const fs::path data = root / ".." / "shared" / "data";
  const fs::path images = root / "out" / "semantics-bench";
  fs::create_directories(images);
  fmt::print("{:<22} {:>6} {:>8} {:>7} {:>7} {:>9} {:>10} {:>9}\n", "map", "walls", "wall m",
             "doors", "floors", "obstacles", "furniture", "extract s");

  const fs::path survey = argc > 1 ? fs::path(argv[1]) : root / "out" / "survey";
  std::optional<semantics::SemanticErrors> survey_errors;
  double survey_slam_seconds = 0.0;
  if (fs::exists(survey / "dataset.yaml")) {
    DiagnosticList d;
    const std::optional<Dataset> run = read_dataset(survey, d);
    slam::MappingOptions options;
    if (run && (argc <= 2 || slam::read_mapping_options(argv[2], &options, d))) {
      slam::MappingReport report;
      const auto start = std::chrono::steady_clock::now();
      const std::optional<MultiLevelMap> maps =
          slam::map_recording(*run, options, d, &report, {}, survey);
      survey_slam_seconds = seconds_since(start);
      const std::optional<script::Scene> truth =
          script::load_scene(survey / "truth" / "world.scene", {}, d);
      if (maps && truth) {
        const semantics::Building b = extract("survey (SLAM maps)", *maps, images);
        const std::optional<script::Scene> extracted = script::load_scene_from_string(
            semantics::format_building_scene(b, "survey"), "survey.scene", {}, d);
        semantics::SemanticEvaluationOptions eo;
        eo.laser_height = run->calibration.laser_to_robot.z;
        if (extracted)
          survey_errors = semantics::evaluate_semantics(*extracted, *truth, *maps, run->truth, eo);
      }
    }
    if (d.has_errors()) fmt::print(stderr, "{}", d.to_string());
  } else {
    fmt::print("{:<22} absent ({}: run bash tools/demo.sh)\n", "survey", survey.string());
  }

  const fs::path willow = data / "ros-maps/willow/willow-full.yaml";
  if (fs::exists(willow)) {
    DiagnosticList d;
    std::optional<OccupancyGrid> grid = read_map(willow, d);
    if (grid) {
      MultiLevelMap maps;
      LevelMap level;
      level.id.assign(1, '0');  // (GCC 12 warns wrongly of overlap on = "0" here)
      level.grid = std::move(*grid);
      maps.levels.push_back(std::move(level));
      extract("willow (map_server)", maps, images);
    }
  }
  const std::pair<const char*, const char*> logs[] = {
      {"aces-corrected.log.gz", "aces (SLAM maps)"},
      {"freiburg-079-corrected.log.gz", "freiburg-079 (SLAM maps)"}};
  for (const auto& [file, label] : logs) {
    const fs::path log = data / "carmen" / file;
    if (!fs::exists(log)) continue;
    double seconds = 0.0;
    const std::optional<MultiLevelMap> maps = map_log(log, &seconds);
    if (maps) extract(label, *maps, images);
  }

  if (survey_errors) {
    const semantics::SemanticErrors& e = *survey_errors;
    fmt::print("\nsurvey against its world (SLAM {:.1f} s; maps aligned within {:.3f} m rms):\n",
               survey_slam_seconds, e.alignment_rmse);
    for (const semantics::LevelSemanticErrors& l : e.per_level)
      fmt::print(
          "  level {} ({}): recall {:.1f}% of {:.1f} m seen, precision {:.1f}% of {:.1f} m\n",
          l.level, l.truth_level, 100.0 * l.recalled_length / std::max(l.truth_seen_length, 1e-9),
          l.truth_seen_length, 100.0 * l.precise_length / std::max(l.extracted_length, 1e-9),
          l.extracted_length);
    fmt::print(
        "  walls: recall {:.1f}%, precision {:.1f}% by length; {} ends {:.3f} m from the "
        "truth's; doorways {} of {} found, centres {:.3f} m off\n",
        100.0 * e.recall(), 100.0 * e.precision(), e.endpoints, e.endpoint_error_mean,
        e.doors_found, e.truth_doors_seen, e.door_centre_error_mean);
  }
  fmt::print("images: {}\n", images.string());
  return 0;
}
