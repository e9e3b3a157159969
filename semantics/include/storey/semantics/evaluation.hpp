// Measuring an extracted building against a simulated world's truth: walls by length (recall
// and precision within a distance and an angle of the truth's centre lines, every metre
// written twice or on the wrong level counted false), their ends, the doorways, the floors'
// areas, the flights, and the levels the poses were put on. The truth's walls are the vertical
// structure the laser's plane cuts on each level: wall elements, and the edges of floor slabs thick
// enough to reach it. The extracted script is in the maps' frame; the run's true poses against the
// maps' trajectory give the rigid motion to the world's.
#pragma once

#include <Eigen/Core>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/script/scene.hpp"

namespace storey::semantics {

struct SemanticEvaluationOptions {
  double distance = 0.05;  // m; a piece of wall matches within this of the other's centre line
  double angle_deg = 5.0;  // and this much of its direction
  double step = 0.05;      // m between the samples taken along every wall
  // A truth wall counts where the laser saw it: an occupied cell of the level's map within this
  // of its faces. The laser's plane is laser_height above the level (the robot's calibration).
  double seen_margin = 0.1;    // m
  double laser_height = 0.3;   // m
  double door_distance = 0.3;  // m; an extracted door this near a truth door's centre finds it
};

struct LevelSemanticErrors {
  std::string level, truth_level;
  double alignment_rmse = 0.0;     // m, this level's trajectory fitted to the truth on its own
  double truth_seen_length = 0.0;  // m of truth walls the laser saw from this level
  double recalled_length = 0.0;    // m of those matched by walls extracted on their own level
  double extracted_length = 0.0;   // m of extracted walls
  // m of those matched by truth walls of the level's truth level (or slab edges), each piece of
  // truth wall by one extracted wall only.
  double precise_length = 0.0;
  // m of extracted walls that matched only pieces of truth wall another extracted wall had
  // matched (written twice), or only truth walls of another level (seen through an opening or
  // over a parapet): neither is precise.
  double duplicate_length = 0.0, wrong_level_length = 0.0;
  // The level's extracted floors against its truth level's floors, in the world's frame:
  // intersection over union of their areas (0 where either has none), and the areas (m^2).
  double floor_iou = 0.0, floor_area = 0.0, truth_floor_area = 0.0;
};

// A flight of stairs or a ramp of the truth and the extracted one that matches it (the same
// kind, middles within 1.5 m), both read from the lower level up.
struct FlightMatch {
  std::string kind, truth_id, found_id;  // found_id empty: not found
  double position_error = 0.0;           // m, the foot's middle
  double yaw_error_deg = 0.0;
  double width_error = 0.0;  // relative (0.05: 5 %)
  // Stairs: a riser's height and a tread's depth, relative; the risers' count, found - truth.
  double rise_error = 0.0, tread_error = 0.0;
  int count_error = 0;
  double slope_error_deg = 0.0;  // ramps
};

struct SemanticErrors {
  std::vector<LevelSemanticErrors> per_level;
  // Over the building: a piece of truth wall seen from two levels counts once.
  double truth_seen_length = 0.0, recalled_length = 0.0;
  double extracted_length = 0.0, precise_length = 0.0;
  double recall() const { return truth_seen_length > 0 ? recalled_length / truth_seen_length : 0; }
  double precision() const { return extracted_length > 0 ? precise_length / extracted_length : 0; }
  // Ends of extracted walls within 0.5 m of a truth wall's end: how far, on average.
  std::size_t endpoints = 0;
  double endpoint_error_mean = 0.0;  // m
  std::size_t truth_doors_seen = 0, doors_found = 0;
  double door_centre_error_mean = 0.0;  // m
  // The open truth doors seen but not found: id, and the centre of their opening in the world.
  std::vector<std::pair<std::string, Eigen::Vector2d>> missed_doors;
  // The extracted doors with no truth door (open or closed) within door_distance: their ids.
  std::vector<std::string> false_doors;
  double alignment_rmse = 0.0;        // m, the maps' trajectory against the truth
  std::vector<FlightMatch> flights;   // one per truth flight
  std::size_t extracted_flights = 0;  // stairs and ramps in the extracted script
  std::size_t false_flights = 0;      // extracted ones that match no truth flight
  double duplicate_length = 0.0, wrong_level_length = 0.0;  // m, over all levels
  // Where the map put the robot against where it was: poses by truth level, then by the map's.
  std::map<std::string, std::map<std::string, std::size_t>> level_assignment;
  // Elements by kind (walls, doors, floors, stairs, ramps, steps, columns, obstacles): how
  // many the extraction wrote and how many the world has.
  std::map<std::string, std::pair<std::size_t, std::size_t>> element_counts;
};

// Per level, the map (three pixels a cell, top row first) with the truth's walls the laser saw
// in green where extracted walls match them and in red where none does, and the extracted
// walls in blue where they match the truth and in orange where they do not.
struct SemanticEvaluationImage {
  std::string level;
  cv::Mat image;
};

// `extracted`: storey extract's script; `truth`: the world the run was simulated in;
// `maps`: the maps it was extracted from; `truth_poses`: the run's truth/poses.csv.
SemanticErrors evaluate_semantics(const script::Scene& extracted, const script::Scene& truth,
                                  const MultiLevelMap& maps,
                                  const std::vector<TruthSample>& truth_poses,
                                  const SemanticEvaluationOptions& options,
                                  std::vector<SemanticEvaluationImage>* images = nullptr);

}  // namespace storey::semantics
