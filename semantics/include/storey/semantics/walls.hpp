// Walls from a level's occupancy map, as Iocchi et al. do it (paper 004, section 5, Fig. 2): a
// threshold on the map, the probabilistic Hough transform, the segments sorted by length with
// the short ones dropped and those overlapping longer ones suppressed, then close extremities
// of different walls joined. Beyond the paper: the building's dominant directions from an
// angle histogram and snapping to them, collinear merging, the wall's thickness from the two
// faces the laser saw (or its centre line placed behind the one face it saw), and doorways:
// gaps between two collinear walls the robot could see or drive through.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "storey/core/occupancy_grid.hpp"

namespace storey::semantics {

struct WallSegment {
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();  // centre line, m
  double thickness = 0.0;  // m, between the faces seen; the default where one face was seen
  int faces = 1;           // 2: the laser saw both faces (thickness measured)
  // Seen from one side over a storey below's open floor: a gallery's or a stair hole's railing,
  // given a railing's thickness (extract_building).
  bool railing = false;
  double length() const { return (to - from).norm(); }
};

// An opening in a wall: `offset` along it from its `from` end to the opening's centre.
struct Doorway {
  std::size_t wall = 0;              // index into the walls
  double offset = 0.0, width = 0.0;  // m
  bool driven_through = false;       // the trajectory crossed it (else: seen through)
  // Its leaf, when the laser saw it standing open from a jamb (a short wall there, taken out
  // of the walls): how far it is turned, as the door element's `open` and `hinge` say it.
  bool leaf_seen = false;
  double open = 0.0;  // rad, positive to the wall's left
  bool hinge_at_end = false;
};

struct WallExtractionOptions {
  // Step 1: a cell at least this likely occupied is a wall pixel (map_server's occupied_thresh;
  // the paper: "low intensity pixels represent walls"); at most free_threshold is free space.
  double occupied_threshold = 0.65;
  double free_threshold = 0.196;
  // Beyond the paper: wall pixels closer than close_gap are joined (a morphological closing)
  // before the transform, so that a wall the laser saw as dots is one line (0: none).
  double close_gap = 0.1;  // m
  // Step 2, cv::HoughLinesP: one cell and one degree of resolution, as many votes as cells in
  // hough_vote_length (at least 3), segments at least hough_min_length long with gaps of at most
  // hough_max_gap.
  double hough_vote_length = 0.4;  // m
  double hough_min_length = 0.3;   // m
  double hough_max_gap = 0.3;      // m
  // Beyond the paper: segments within snap_tolerance_deg of a dominant direction (a peak of the
  // length-weighted angle histogram) turn to it about their middle; a direction holds when it
  // has dominant_min_share of the length (0: no snapping).
  double snap_tolerance_deg = 10.0;
  double dominant_min_share = 0.1;
  // Step 3: shorter segments are dropped (chairs, tables: the paper's reason), and each is
  // enclosed in a rectangle overlap_width wide (the laser's error); one whose rectangle lies
  // more than max_overlap_ratio inside those of longer kept segments is dropped.
  double min_segment_length = 0.5;  // m
  double overlap_width = 0.1;       // m
  double max_overlap_ratio = 0.5;
  // Beyond the paper: parallel segments (within merge_angle_deg) whose lines are closer than
  // merge_offset and whose ends are at most merge_gap apart along them are one wall.
  double merge_angle_deg = 3.0;
  double merge_offset = 0.08;  // m
  double merge_gap = 0.25;     // m
  // Two faces of one wall: parallel segments min_thickness .. max_thickness apart, overlapping
  // along half the shorter at least, with no free space between them.
  double min_thickness = 0.06;  // m
  double max_thickness = 0.45;  // m
  // A wall seen from one side only gets this thickness, its centre line behind the face seen.
  double default_thickness = 0.15;  // m
  // The side a face was seen from: the free one within 3.5 cells of it. Rays that graze a wall
  // from far off leave the cells next to it unknown (a hall's long walls): then the side free
  // within free_side_reach, the other not, is the side seen from.
  double free_side_reach = 1.0;  // m
  // Step 4: an extremity joins the nearest extremity of another wall within join_distance (the
  // paper: the length threshold of step 3), at their lines' crossing when they are not
  // parallel; an extremity that near the side of another wall meets it there (a T junction).
  double join_distance = 0.5;  // m
  // Beyond the paper: walls joined to each other (ends that met, T junctions) make a structure;
  // a structure with less than min_structure_length of walls that fits in a square of
  // max_furniture_size is furniture (a desk's panels, a bench) and left to the obstacles.
  double min_structure_length = 4.0;  // m
  double max_furniture_size = 2.5;    // m
  // Doorways: a gap of door_min_width .. door_max_width between two collinear walls whose cells
  // the laser saw free, with free space on both sides of the wall line. A wall from one of its
  // jambs (within leaf_reach), as long as the gap within leaf_length_tolerance and turned
  // from the wall, is the door's leaf standing open.
  double door_min_width = 0.6;          // m
  double door_max_width = 1.6;          // m
  double leaf_reach = 0.2;              // m
  double leaf_length_tolerance = 0.35;  // share of the gap
};

// The images of the paper's Fig. 2 (a) to (e), top row first as the map's PGM shows it: the
// map, the threshold, the Hough segments, those left after the overlap test, and the walls
// joined (doorways in green, faces in grey, centre lines in colour).
struct WallDebugImages {
  cv::Mat map, threshold, hough, suppressed, joined;
  // The five with the names their files take: a_map, b_threshold, c_hough,
  // d_overlaps_removed, e_joined.
  std::vector<std::pair<const char*, const cv::Mat*>> steps() const {
    return {{"a_map", &map},
            {"b_threshold", &threshold},
            {"c_hough", &hough},
            {"d_overlaps_removed", &suppressed},
            {"e_joined", &joined}};
  }
};

struct WallExtraction {
  std::vector<WallSegment> walls;
  std::size_t furniture_segments = 0;  // dropped as furniture (WallExtractionOptions)
  std::size_t other_levels_walls = 0;  // dropped as another level's (extract_building)
  std::size_t shared_walls = 0;        // dropped as written by a level near in height (the same)
  std::size_t flight_walls = 0;        // dropped as a flight's sides (drop_walls_in_flights)
  std::vector<Doorway> doorways;
  std::vector<double> dominant_directions;  // rad in [0, pi), strongest first
};

// Removes the walls marked in `drop` (one flag a wall), and the doorways in them; the other
// doorways are pointed at their walls' new places. Returns how many walls went.
std::size_t drop_walls(WallExtraction* extraction, const std::vector<bool>& drop);

// `trajectory` (the robot's positions on this level, the map's frame; may be empty) marks the
// doorways driven through.
WallExtraction extract_walls(const OccupancyGrid& map, const WallExtractionOptions& options,
                             const std::vector<Eigen::Vector2d>& trajectory = {},
                             WallDebugImages* debug = nullptr);

}  // namespace storey::semantics
