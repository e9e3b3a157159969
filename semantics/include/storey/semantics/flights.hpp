// Stairs and ramps of a recording (paper 004, section 5): the classifier's fused detections
// (ground_classifier.hpp), measured in the stereo points of the frames that saw them (rise,
// tread, count, width of stairs; slope, length, width of ramps, the slope from the IMU where
// the robot drove it) and placed in the maps between the two levels the robot's trajectory
// passes from one to the other. A flight driven up and down again is one flight.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/semantics/ground_classifier.hpp"

namespace storey::semantics {

// A flight written as the script's stairs and ramps are, from the lower level up.
struct Flight {
  std::string kind;                     // "stairs" or "ramp"
  std::size_t level = 0;                // the level it starts from (an index into the maps' levels)
  std::optional<std::size_t> to_level;  // the level it arrives at, when the robot crossed it
  Eigen::Vector2d at = Eigen::Vector2d::Zero();  // m, the start edge's middle, `level`'s frame
  double yaw = 0.0;                              // rad, the direction up the flight
  double width = 0.0;                            // m
  std::size_t width_points = 0;                  // the stereo points it was measured on
  double rise = 0.0;  // m: a riser (stairs, as the images measure it) or the whole height (ramp)
  double level_difference = 0.0;  // m between the two levels by SLAM (stairs, when crossed)
  int count = 0;                  // risers (stairs)
  double tread = 0.0;             // m (stairs)
  double tread_error = 0.0;       // m, the tread's standard error by its frames' spread
  double slope = 0.0;             // rad (ramps)
  double length = 0.0;            // m, horizontal
  bool slope_from_imu = false;
  // Seen from its lower level (going up): its place is then in that level's own frame, not
  // through SLAM's alignment of the levels, and is the one kept when views are merged.
  bool seen_from_below = false;
  std::size_t frames = 0;                    // stereo frames that saw it
  double first_seen = 0.0, last_seen = 0.0;  // s
};

struct FlightOptions {
  GroundFusionOptions fusion;
  int min_frames = 3;            // fewer fused frames of one class are not a flight
  double half_width = 2.0;       // m either side of the robot's axis: the points measured
  double max_distance = 4.0;     // m ahead
  double level_pitch_deg = 3.0;  // frames with the robot tilted more are not measured from
  double crossing_time = 60.0;   // s after a detection within which the level change is its
  // m between two detections' middles that are one flight (or half the longer one's length)
  double merge_distance = 1.0;
  double max_ramp_slope_deg = 18.0;  // a steeper "ramp" is stairs, or nothing
};

struct FlightDetection {
  RunGroundFrames frames;
  std::vector<GroundFrame> classified;    // the network's probabilities per frame
  std::vector<GroundClass> fused;         // after fusion and the IMU check
  std::vector<GroundCrossing> crossings;  // where the robot drove on them, by the IMU
  // The floor as the frames fused flat see it, the median of their fit_floor: the points a
  // flight is measured in are levelled by it (an IMU's pitch bias of half a degree lowers a
  // tread 3 m ahead by 2.6 cm, and shortens a riser by the tread's share of that).
  FloorLine floor;
  std::vector<Flight> flights;
};

// `run_directory` holds `run` (a dataset with stereo frames); `maps` its SLAM maps.
// `progress(fraction)` is called as the frames are read. A frame that cannot be read is an error
// at its file.
bool detect_flights(const std::filesystem::path& run_directory, const Dataset& run,
                    const MultiLevelMap& maps, const GroundClassifier& classifier,
                    const FlightOptions& options, FlightDetection* out, DiagnosticList& diagnostics,
                    const std::function<void(double)>& progress = {});

// The middle of the flight's footprint, in its level's frame.
Eigen::Vector2d flight_middle(const Flight& f);

}  // namespace storey::semantics
