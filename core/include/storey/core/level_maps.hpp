// The level maps format: the SLAM stage's output and the semantic stage's input, whichever SLAM
// made it. One occupancy map per level, each level's place in the building (z, and the 4-DOF
// transform dx dy dz dtheta that aligns it with the first), and the trajectory with the level of
// every scan.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/core/occupancy_grid.hpp"
#include "storey/core/trajectory.hpp"

namespace storey {

struct LevelAlignment {
  double dx = 0.0, dy = 0.0, dz = 0.0, dtheta = 0.0;  // m, rad: level frame -> building frame
};

struct LevelMap {
  std::string id;  // "0", "1", ...
  double z = 0.0;  // m, the floor's height
  LevelAlignment transform;
  OccupancyGrid grid{0.05, {0.0, 0.0}, 1, 1};
  std::size_t scans = 0;
};

struct MultiLevelMap {
  std::vector<LevelMap> levels;
  std::vector<TimedPose> trajectory;  // in each scan's level frame
  std::vector<std::size_t> level_of;  // per trajectory entry, an index into levels
};

// A map in grey (occupied dark, free white, unknown mid-grey) with a trajectory over it in red
// from a green start to a blue end, as a PNG; small maps are scaled up so that the path stays
// visible (MAPS/level_ID_trajectory.png).
std::vector<unsigned char> trajectory_png(const OccupancyGrid& grid,
                                          const std::vector<TimedPose>& poses);

// MAPS/levels.yaml, MAPS/level_ID.{pgm,yaml} (map_server), MAPS/level_ID_trajectory.png (the
// trajectory drawn over the map) and MAPS/trajectory.txt ("timestamp x y theta level"). The
// directory is made whole or not at all; an existing MAPS must be an earlier output.
bool write_multi_level_map(const MultiLevelMap& map, const std::filesystem::path& directory,
                           DiagnosticList& diagnostics);

// Reads MAPS/levels.yaml and the level maps it names (files in MAPS; at most 1000 levels, each
// id unique, of letters, digits and '_'; every number finite).
std::optional<MultiLevelMap> read_multi_level_map(const std::filesystem::path& directory,
                                                  DiagnosticList& diagnostics,
                                                  const MapReadOptions& options = {});

// The files read_multi_level_map (a directory) or read_map (a map_server YAML) reads: the YAML
// files, the images they name and the trajectory; a command writes over none of them.
std::vector<std::filesystem::path> map_input_files(const std::filesystem::path& maps);

}  // namespace storey
