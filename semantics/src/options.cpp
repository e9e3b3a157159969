#include "storey/semantics/options.hpp"

#include "storey/core/settings_table.hpp"

namespace storey::semantics {
namespace {

const std::vector<detail::SettingKey<ExtractionOptions>>& keys() {
  static const std::vector<detail::SettingKey<ExtractionOptions>> list = {
      {"walls", "occupied_threshold", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.occupied_threshold, nullptr, nullptr};
       },
       "a cell at least this likely occupied is a wall pixel (step 1)"},
      {"walls", "free_threshold", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.free_threshold, nullptr, nullptr};
       },
       "and at most this likely is free space"},
      {"walls", "close_gap", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.close_gap, nullptr, nullptr};
       },
       "m; wall pixels closer than this are joined before the Hough transform"},
      {"walls", "hough_vote_length", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.hough_vote_length, nullptr, nullptr};
       },
       "m; a Hough line needs as many votes as cells in this (step 2)"},
      {"walls", "hough_min_length", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.hough_min_length, nullptr, nullptr};
       },
       "m; shorter Hough segments are not reported"},
      {"walls", "hough_max_gap", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.hough_max_gap, nullptr, nullptr};
       },
       "m; gaps a Hough segment bridges"},
      {"walls", "snap_tolerance_deg", 1, 0, 45,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.snap_tolerance_deg, nullptr, nullptr};
       },
       "deg; segments this near a dominant direction turn to it (0: no snapping)"},
      {"walls", "dominant_min_share", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.dominant_min_share, nullptr, nullptr};
       },
       "a dominant direction holds this share of the segments' length at least"},
      {"walls", "min_segment_length", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.min_segment_length, nullptr, nullptr};
       },
       "m; shorter segments are dropped (step 3; chairs, tables)"},
      {"walls", "overlap_width", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.overlap_width, nullptr, nullptr};
       },
       "m; the rectangle around each segment (the laser's error)"},
      {"walls", "max_overlap_ratio", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.max_overlap_ratio, nullptr, nullptr};
       },
       "a segment more inside longer ones' rectangles than this is dropped"},
      {"walls", "merge_angle_deg", 1, 0, 45,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.merge_angle_deg, nullptr, nullptr};
       },
       "deg; parallel within this"},
      {"walls", "merge_offset", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.merge_offset, nullptr, nullptr};
       },
       "m; lines this near, and"},
      {"walls", "merge_gap", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.merge_gap, nullptr, nullptr};
       },
       "m; ends this near along them, are one wall"},
      {"walls", "min_thickness", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.min_thickness, nullptr, nullptr};
       },
       "m; two parallel faces this far apart at least,"},
      {"walls", "max_thickness", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.max_thickness, nullptr, nullptr};
       },
       "m; and at most, are one wall's"},
      {"walls", "default_thickness", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.default_thickness, nullptr, nullptr};
       },
       "m; a wall seen from one side, its centre line behind the face"},
      {"walls", "free_side_reach", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.free_side_reach, nullptr, nullptr};
       },
       "m; the side a face was seen from: free this near, the other not"},
      {"walls", "join_distance", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.join_distance, nullptr, nullptr};
       },
       "m; extremities this near join (step 4), and T junctions"},
      {"walls", "min_structure_length", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.min_structure_length, nullptr, nullptr};
       },
       "m; joined walls shorter in all than this,"},
      {"walls", "max_furniture_size", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.max_furniture_size, nullptr, nullptr};
       },
       "m; that fit in this square, are furniture (left to the obstacles)"},
      {"walls", "door_min_width", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.door_min_width, nullptr, nullptr};
       },
       "m; a gap between collinear walls the laser saw through, this wide at least,"},
      {"walls", "door_max_width", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.door_max_width, nullptr, nullptr};
       },
       "m; and at most, is a doorway"},
      {"walls", "leaf_reach", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.leaf_reach, nullptr, nullptr};
       },
       "m; a wall from a jamb within this,"},
      {"walls", "leaf_length_tolerance", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.walls.leaf_length_tolerance, nullptr, nullptr};
       },
       "as long as the opening within this share, is the door's leaf"},
      {"floors", "close_gap", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.floors.close_gap, nullptr, nullptr};
       },
       "m; free space closer than this is one"},
      {"floors", "min_area", 1, 0, 1e6,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.floors.min_area, nullptr, nullptr};
       },
       "m2; smaller free regions are no floor"},
      {"floors", "simplify", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.floors.simplify, nullptr, nullptr};
       },
       "m; the outline's largest deviation from the free space's edge"},
      {"obstacles", "wall_margin", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.obstacles.wall_margin, nullptr, nullptr};
       },
       "m; occupied cells this near a wall's body are the wall's"},
      {"obstacles", "min_cells", 1, 1, 1000000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{nullptr, &o.obstacles.min_cells, nullptr};
       },
       "cells; smaller clusters are noise"},
      {"obstacles", "cluster_gap", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.obstacles.cluster_gap, nullptr, nullptr};
       },
       "m; occupied cells this near are one obstacle"},
      {"obstacles", "height", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.obstacles.height, nullptr, nullptr};
       },
       "m; written as the obstacle's height (a 2D laser does not see it)"},
      {"obstacles", "max_size", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.obstacles.max_size, nullptr, nullptr};
       },
       "m; longer clusters are clutter, not obstacles"},
      {"obstacles", "min_free_around", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.obstacles.min_free_around, nullptr, nullptr};
       },
       "share of the cells two and three cells around an obstacle seen free, at least"},
      {"flights", "min_frames", 1, 1, 1e6,
       [](ExtractionOptions& o) {
         return detail::SettingRef{nullptr, &o.flights.min_frames, nullptr};
       },
       "fewer fused frames of one class are not a flight"},
      {"flights", "half_width", 1, 0.1, 10,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.half_width, nullptr, nullptr};
       },
       "m either side of the robot's axis: the points measured"},
      {"flights", "max_distance", 1, 0.5, 20,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.max_distance, nullptr, nullptr};
       },
       "m ahead"},
      {"flights", "level_pitch_deg", 1, 0, 45,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.level_pitch_deg, nullptr, nullptr};
       },
       "deg; frames with the robot tilted more are not measured from"},
      {"flights", "crossing_time", 1, 0, 100000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.crossing_time, nullptr, nullptr};
       },
       "s after a detection within which the level change is its"},
      {"flights", "merge_distance", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.merge_distance, nullptr, nullptr};
       },
       "m between two detections' middles that are one flight"},
      {"flights", "max_ramp_slope_deg", 1, 1, 89,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.max_ramp_slope_deg, nullptr, nullptr};
       },
       "deg; a steeper ramp is stairs, or nothing"},
      {"fusion", "stay", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.stay, nullptr, nullptr};
       },
       "the probability that a frame keeps the class of the one before (Viterbi)"},
      {"fusion", "check_distance", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.check_distance, nullptr, nullptr};
       },
       "m driven on past a detection before the IMU checks it"},
      {"fusion", "max_turn_deg", 1, 0, 180,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.max_turn_deg, nullptr, nullptr};
       },
       "deg; turning more on the way, the detection is not checked"},
      {"fusion", "min_climb", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.min_climb, nullptr, nullptr};
       },
       "m; climbing less, a detection was a false positive"},
      {"fusion", "hold", 1, 0, 100000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.hold, nullptr, nullptr};
       },
       "s over which the IMU's pitch is held (its median)"},
      {"fusion", "stairs_pitch_deg", 1, 0, 90,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.stairs_pitch_deg, nullptr, nullptr};
       },
       "deg; a held pitch this steep is stairs, less a ramp"},
      {"fusion", "place", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{nullptr, nullptr, &o.flights.fusion.place};
       },
       "the IMU places each confirmed flight, and the frames about it are labelled by it"},
      {"fusion", "min_tilt_deg", 1, 0, 90,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.min_tilt_deg, nullptr, nullptr};
       },
       "deg of tilt (less the level pitch) that places a flight"},
      {"fusion", "min_length", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.min_length, nullptr, nullptr};
       },
       "m; a placed flight is at least this long"},
      {"fusion", "place_width", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.place_width, nullptr, nullptr};
       },
       "m; the width a placed flight is labelled with"},
      {"fusion", "stairs_up_shift", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.stairs_up_shift, nullptr, nullptr};
       },
       "m; going up, a flight's edges lie this far on from where the robot tilts"},
      {"fusion", "stairs_down_shift", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.stairs_down_shift, nullptr, nullptr};
       },
       "m; going down, this far back"},
      {"fusion", "view_near", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.view.near, nullptr, nullptr};
       },
       "m; a frame labelled by a placed flight looks at the ground from here"},
      {"fusion", "view_far", 1, 0, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.view.far, nullptr, nullptr};
       },
       "m; to here"},
      {"fusion", "view_step", 1, 0.01, 1000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.view.step, nullptr, nullptr};
       },
       "m between the points it looks at"},
      {"fusion", "view_share", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.view.share, nullptr, nullptr};
       },
       "share of those points on the flight that labels the frame by it"},
      {"fusion", "view_max_angle_deg", 1, 0, 90,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.flights.fusion.view.max_angle_deg, nullptr, nullptr};
       },
       "deg; looking across a flight more than this, a frame is left alone"},
      {"building", "shared_wall_level_gap", 1, 0, 100,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.shared_wall_level_gap, nullptr, nullptr};
       },
       "m; levels at most this far apart in height write the walls between them once (0: "
       "each its own)"},
      {"building", "railing_thickness", 1, 0, 1,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.railing_thickness, nullptr, nullptr};
       },
       "m; a wall seen from one side over a storey below's open floor is a railing this thick "
       "(0: the default thickness)"},
      {"maps", "max_megapixels", 1, 0.01, 2000,
       [](ExtractionOptions& o) {
         return detail::SettingRef{&o.max_map_megapixels, nullptr, nullptr};
       },
       "million pixels (width x height); a larger map image is refused before it is read"},
  };
  return list;
}

}  // namespace

bool read_extraction_options(const std::filesystem::path& path, ExtractionOptions* options,
                             DiagnosticList& diagnostics) {
  ExtractionOptions read = *options;
  if (!detail::read_settings(path, keys(), &read, diagnostics)) return false;
  if (read.walls.min_thickness > read.walls.max_thickness) {
    diagnostics.error({path.string(), 0, 0}, "walls.min_thickness must not exceed max_thickness");
    return false;
  }
  if (read.flights.fusion.view.near > read.flights.fusion.view.far) {
    diagnostics.error({path.string(), 0, 0}, "fusion.view_near must not exceed view_far");
    return false;
  }
  if (read.walls.door_min_width > read.walls.door_max_width) {
    diagnostics.error({path.string(), 0, 0}, "walls.door_min_width must not exceed door_max_width");
    return false;
  }
  *options = read;
  return true;
}

std::string format_extraction_options(const ExtractionOptions& options) {
  return detail::format_settings(
      keys(), options,
      "# storey extract settings (storey extract --config FILE); units in each comment\n");
}

}  // namespace storey::semantics
