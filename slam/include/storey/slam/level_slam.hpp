// The interface of a 2D SLAM back end, as the multi-level pipeline (map_recording) drives it: one
// instance maps one level. It takes the level's scans in time order, each with the robot's
// odometry pose and the laser's mount, and on entering the level again a pose to start from;
// it gives the robot's pose at every scan, the level's occupancy grid and its statistics. The
// grid SLAM (Slam2d) is the first back end; make_level_slam (mapping.hpp) makes one by name.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/occupancy_grid.hpp"
#include "storey/slam/rigid2.hpp"

namespace storey::slam {

// What a back end did. Each fills what it has: a back end with no submaps or loop closures
// leaves them at 0; what only one back end has (its own figures) stays on its own class.
struct SlamStatistics {
  std::size_t scans = 0, submaps = 0;  // scans that joined the map (the motion filter's)
  std::size_t loop_searches = 0, loop_closures = 0, optimizations = 0;
  std::size_t rejected_loop_closures = 0;   // found, then dropped as outliers
  std::size_t loop_full_searches = 0;       // loop searches that needed branch and bound
  std::size_t ambiguous_loop_closures = 0;  // matches dropped by the uniqueness test
  // Loop closures whose match slid along their scan's weakest direction further than
  // loop_translation_sigma (PoseGraphOptions::loop_spread_limit): held more loosely that way.
  std::size_t sliding_loop_closures = 0;
  // Matches that corrected the graph too much to be believed alone, and found no other to agree
  // with when they were made (one may confirm them later).
  std::size_t unconfirmed_loop_closures = 0;
  std::size_t empty_scans = 0;  // scans with no usable reading (kept with odometry's motion)
  std::size_t failed_optimizations = 0;  // solves left non-finite: the estimate before kept
  double widest_loop_window = 0.0;  // m; the widest +- window a branch-and-bound loop search had
  // The motion model's calibrated scales at the end (1: the sigmas as configured).
  double translation_sigma_scale = 1.0, rotation_sigma_scale = 1.0;
  // Wall seconds: in add_scan in all, searching loop closures (there or at the end), and
  // optimising the graph.
  double scan_seconds = 0.0, loop_seconds = 0.0, optimization_seconds = 0.0;
};

class LevelSlam {
 public:
  virtual ~LevelSlam() = default;

  // One scan: its readings, the robot's odometry pose, the laser's pose in the robot frame.
  virtual void add_scan(const LaserScan& scan, const Rigid2& odometry,
                        const Rigid2& laser_in_robot) = 0;
  // The next scan's pose in the map frame is `pose` give or take the sigmas, whatever odometry
  // says: a level entered again after a transition, placed by visual odometry. The first scan
  // given a pose puts the map frame there.
  virtual void set_next_pose(const Rigid2& pose, double translation_sigma,
                             double rotation_sigma) = 0;
  // No more scans: what is left to optimise is done.
  virtual void finish() = 0;

  // The robot's pose at each scan added, in the map frame (the first scan's pose is the origin
  // unless a pose was set).
  virtual std::vector<Rigid2> trajectory() const = 0;
  // The level's occupancy grid at `resolution` m per cell.
  virtual OccupancyGrid occupancy_grid(double resolution) const = 0;
  virtual const SlamStatistics& statistics() const = 0;
  // What stopped the back end from mapping the level (a grid beyond its cell limit); empty
  // when nothing did. The trajectory and grid are not to be used then.
  virtual std::string failure() const { return {}; }
};

}  // namespace storey::slam
