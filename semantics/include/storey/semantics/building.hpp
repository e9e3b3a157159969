// The building's structures from the SLAM stage's maps (paper 004, section 5): per level its
// walls and doorways (walls.hpp), its floors (the free space's outline) and its obstacles (the
// paper's small columns: occupied cells no wall explains, clustered into boxes), written as a
// scene script whose ids stay the same when the maps change a little.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/core/occupancy_grid.hpp"
#include "storey/semantics/flights.hpp"
#include "storey/semantics/walls.hpp"

namespace storey::semantics {

struct FloorOptions {
  double close_gap = 0.2;   // m; free space closer than this is one (speckle, a chair's legs)
  double min_area = 1.0;    // m^2; smaller free regions are no floor
  double simplify = 0.075;  // m; the outline's largest deviation from the free space's edge
};

struct ObstacleOptions {
  // An occupied cell within wall_margin of a wall's face is the wall's.
  double wall_margin = 0.1;  // m
  int min_cells = 2;         // smaller clusters are noise (a single speckle)
  double cluster_gap = 0.1;  // m; occupied cells this near are one obstacle
  double height = 1.0;       // m; a 2D laser does not see how tall: this is written
  double max_size = 2.0;     // m; a longer cluster is clutter along a wall, not an obstacle
  // An obstacle stands in free space: at least this share of the cells two and three cells
  // around it seen free (speckle at the edge of what the laser saw, and clutter in a wall's
  // corner, are not obstacles).
  double min_free_around = 0.5;
};

struct ExtractionOptions {
  WallExtractionOptions walls;
  FloorOptions floors;
  ObstacleOptions obstacles;
  FlightOptions flights;  // the stairs and ramps of a run (storey extract --run)
  // Levels at most this far apart in height (split levels, a step between them) share the
  // walls between them: a wall both write is kept on the first level only (0: each keeps its
  // own). Storeys further apart have walls of their own where their plans coincide.
  double shared_wall_level_gap = 1.0;  // m
  // A wall seen from one side whose line a storey below (further down than
  // shared_wall_level_gap) has open floor under on both sides stands over a void: the railing
  // or balustrade round a gallery, a mezzanine or a stair's hole. It gets this thickness, its
  // centre line that far behind the face seen (0: the walls' default_thickness stays).
  double railing_thickness = 0.05;  // m
  // The map's size at most, in million pixels; a larger map image is refused from its header
  // (MapReadOptions::max_pixels); a larger map image is refused from its header
  // (MapReadOptions::max_pixels)
  double max_map_megapixels = 100.0;
};

// An outline in the map frame, counter-clockwise.
using Polygon = std::vector<Eigen::Vector2d>;

struct Obstacle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d size = Eigen::Vector2d::Zero();  // m, along its yaw and across
  double yaw = 0.0;                                // rad
  double height = 0.0;                             // m (ObstacleOptions::height)
  int cells = 0;
};

struct LevelStructures {
  std::string map_id;        // the level's id in levels.yaml ("0", "1", ...)
  std::string source;        // the map file it came from, for the script's comments
  double z = 0.0;            // m
  LevelAlignment transform;  // the level's frame in the building's
  WallExtraction walls;      // in the level's frame
  std::vector<Polygon> floors;
  std::vector<double> floor_areas;  // m^2
  std::vector<Obstacle> obstacles;
  // What the floors came from, for cutting them where a flight climbs to the level
  // (add_flights): the robot's positions on the level (its frame) and the map's cell size.
  std::vector<Eigen::Vector2d> trajectory;
  double resolution = 0.05;  // m
};

struct Building {
  std::vector<LevelStructures> levels;
  std::vector<Flight> flights;  // stairs and ramps from the run's stereo frames (flights.hpp)
};

// The outlines of the free space, cut along the walls (a doorway's wall closes it, so each room
// is a floor of its own); with a trajectory, only the regions the robot drove through (what it
// saw through a doorway belongs to the room or level beyond).
std::vector<Polygon> free_space_outlines(const OccupancyGrid& map, const FloorOptions& options,
                                         double free_threshold,
                                         const std::vector<WallSegment>& walls = {},
                                         const std::vector<Eigen::Vector2d>& trajectory = {},
                                         std::vector<double>* areas = nullptr);

std::vector<Obstacle> find_obstacles(const OccupancyGrid& map, const WallExtraction& walls,
                                     const ObstacleOptions& options, double occupied_threshold,
                                     double free_threshold);

// One level's structures; `trajectory` (the robot's positions on it, the map's frame) marks the
// doorways driven through.
LevelStructures extract_level(const OccupancyGrid& map, const ExtractionOptions& options,
                              const std::vector<Eigen::Vector2d>& trajectory = {},
                              WallDebugImages* debug = nullptr);

// Every level of a map directory (storey map's output); `debug` (may be empty) is given each
// level's images as they are made. A wall that bounds none of its level's floors but lies on a
// wall of another level that bounds one of that level's is the other level's (seen through an
// opening) and is dropped.
Building extract_building(
    const MultiLevelMap& map, const ExtractionOptions& options,
    const std::function<void(const std::string& level_id, const WallDebugImages&)>& debug = {});

// Turns each flight onto its level's nearest dominant wall direction (or one square to it)
// within `max_deg`, about its foot: a flight's axis from the robot's heading is a few degrees
// off, a building's stairs run along its walls.
void snap_flights_to_walls(Building* building, double max_deg = 10.0);

// Drops the walls that lie (four fifths of their length or more) on a flight's footprint grown
// by `margin`, on the level it starts from: the laser on the lower level sees a flight's sides
// and its first riser as walls (on the upper one, the flight is below the laser's plane and the
// walls along it are the rails round its hole). Returns how many went.
std::size_t drop_walls_in_flights(Building* building, double margin = 0.15);

// The levels' heights where stairs join them: SLAM's height difference comes from visual
// odometry over the climb (a few per cent off), the risers measured in the stereo points are
// within about one. Going out from the first level of each group of levels that stairs join
// (whose height stays), each level that stairs climb to or from a level already placed is moved
// to that level's height plus or minus the flights' count x rise (their mean where several
// join the two); flights whose risers disagree with
// SLAM's difference by more than a third of one join nothing (format_building_scene keeps their
// own rise). The flights' level differences, and the ramps' rises to a moved level, follow.
void level_heights_from_stairs(Building* building);

// The floors of a level that flights climb to, less what lies over each flight: its footprint
// (from its foot to its head, its width and `margin` either side) is cut out, and a piece of
// floor the cut parts from every place the robot stood on the level goes (places on the flight
// and up to `beyond_foot` past its foot are either level's, and count only where no other does):
// a mezzanine's laser sees over the notch of its stair into the hall below, free space that is
// the hall's. A floor the footprint does not reach stays as it is. Returns how many floors
// changed.
std::size_t cut_floors_over_flights(Building* building, const FloorOptions& options = {},
                                    double margin = 0.15, double beyond_foot = 1.5);

// A run's flights (detect_flights) added to the building: turned onto their levels' walls
// (snap_flights_to_walls), the levels' heights placed by the stairs (level_heights_from_stairs),
// the walls on a flight dropped (drop_walls_in_flights), and the floors over a flight cut
// (cut_floors_over_flights), after which a wall that bounds none of its level's floors any more
// but another level's is dropped as extract_building drops one; then the railings round the
// stairs' holes, whose flights' sides are gone (find_railings).
void add_flights(Building* building, std::vector<Flight> flights,
                 const ExtractionOptions& options = {});

// The walls seen from one side that a storey below (further down than shared_wall_level_gap)
// has open floor under, on both sides of most of them, and no wall under: railings round a
// gallery, a mezzanine or a stair's hole, given railing_thickness behind the face seen (a wall
// once found one is left as it is). extract_building and add_flights call it.
void find_railings(Building* building, const ExtractionOptions& options);

// The scene script: levels, floors, walls, doors, obstacles, stairs and ramps in the building's
// frame, a comment on where each came from. Ids come from where an element is (its level and its
// middle, to half a metre), so that a small change of the maps keeps them.
std::string format_building_scene(const Building& building, const std::string& title);

}  // namespace storey::semantics
