// 2D SLAM of one level, after Cartographer (Hess et al. 2016): local SLAM matches each scan
// against the active submap (correlative search, then least squares) and inserts it; global SLAM
// searches every finished submap for loop closures by branch and bound and optimises the sparse
// pose graph of scans and submaps with Ceres.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/occupancy_grid.hpp"
#include "storey/slam/level_slam.hpp"
#include "storey/slam/probability_grid.hpp"
#include "storey/slam/rigid2.hpp"
#include "storey/slam/scan_matching.hpp"

namespace storey::slam {

struct ScanFilterOptions {
  double min_range = 0.05;               // m; shorter readings are dropped (the robot itself)
  double max_range = 30.0;               // m; longer readings are rays with no return
  double missing_data_ray_length = 5.0;  // m; how far a ray with no return clears the grid
  double voxel_size = 0.025;             // m; matching uses one point per voxel
  // Cartographer's motion filter: a scan joins the map (submaps, pose graph) only when the
  // robot moved this far or turned this much since the last that did, or this long passed;
  // the others are matched for their pose and ride on the last scan that joined.
  double min_node_distance = 0.2;  // m
  double min_node_angle = 0.05;    // rad
  double max_node_interval = 5.0;  // s
  // Odometry between consecutive scans that moves further or turns more than this (or is not
  // finite) is a fault of the log, not motion: it is not believed (believe_odometry).
  double max_odometry_step = 10.0;                    // m
  double max_odometry_turn = 3.14159265358979323846;  // rad (pi: any finite turn)
};

struct LocalSlamOptions {
  int scans_per_submap = 30;  // each submap holds this many scans; two overlap at any time
  ProbabilityGridOptions grid;
  CorrelativeSearchOptions search;  // around the odometry's prediction
  // Grids of 1 .. 4 cells: the window is 6 cells each way, and deeper grids only cost their
  // making at every scan (the search is exact at any depth).
  int branch_and_bound_depth = 3;
  int precompute_every = 1;  // the search's grids are made anew after this many scans
  LeastSquaresMatchOptions refine;
  // The odometry motion model (Thrun et al., Probabilistic Robotics, 5.4): the prediction's
  // standard deviations grow with the distance and the angle odometry reports.
  double translation_sigma = 0.02;             // m, at rest
  double translation_sigma_per_metre = 0.2;    // m per metre driven
  double translation_sigma_per_radian = 0.05;  // m per radian turned
  double rotation_sigma = 0.005;               // rad, at rest
  double rotation_sigma_per_radian = 0.1;      // rad per radian turned
  double rotation_sigma_per_metre = 0.05;      // rad per metre driven
  // Where the IMU's heading turns the prediction (MappingOptions::imu_heading), its turn is a
  // gyro's, not the wheels': these replace the two above (a gyro's scale error of 1 %, and a
  // drift of 5 mrad a metre at walking pace). The calibration below scales them as it would.
  // (The test site's survey: its street level, entered facing the open street, took a
  // heading 6 deg off from scans of few returns within a second with the wheels' sigmas.)
  double imu_rotation_sigma_per_radian = 0.01;
  double imu_rotation_sigma_per_metre = 0.005;
  // Calibration of that model from the data: odometry's errors against the laser's own match
  // (least squares without the prior) over the last `calibration_window` scans that fix their
  // pose (scan_conditioning at least calibration_min_conditioning) scale the sigmas above: their
  // 90th percentile in sigmas over that of errors drawn from the model, within
  // [calibration_min_scale, calibration_max_scale], once calibration_min_scans were seen
  // (calibration_window 0: the sigmas as given).
  int calibration_window = 100;
  int calibration_min_scans = 20;
  double calibration_min_conditioning = 0.2;
  double calibration_min_scale = 0.05;
  double calibration_max_scale = 1.0;
  double motion_penalty = 0.002;  // correlative score lost per squared sigma from the prediction
  double prior_weight = 0.1;      // least squares: the pull to the prediction per sigma
  // Scans whose normals all point one way (scan_conditioning below this: a facade, a corridor
  // without ends) are pulled to the prediction with degenerate_prior_weight instead.
  double degenerate_conditioning = 0.2;
  double degenerate_prior_weight = 10.0;
  // A level entered again (set_next_pose) starts new submaps there instead of matching against
  // the ones left where the robot last was on it.
  bool restart_submaps_on_entry = true;
  // Scans are matched against a submap once it holds this many; until then they keep odometry's
  // motion and all join the map.
  int min_scans_to_match = 5;
};

struct LoopClosureOptions {
  double max_distance = 10.0;  // m; submaps whose centre is further from the scan are skipped
  // +- 4 m, +- 45 deg at most, score 0.55 (Cartographer's min_score), the heading step set by
  // 10 m; the uniqueness test: no pose further than 0.3 m from the match within 0.02 of its
  // score. The window searched is the drift both ends gathered (max_correction below) within
  // these. Scans that see one straight wall (scan_conditioning below
  // local.degenerate_conditioning) search within degenerate_linear_window and
  // degenerate_angular_window instead. (Issue 19: at +- 2 m and 30 deg for every scan, loops
  // that odometry of another noise let drift further were never closed: fhw's runs 0.28 ..
  // 0.90 m ATE, 0.17 .. 0.58 m at 4 m and 45 deg; but at 4 m and 45 deg for every scan too, the
  // test site's street closed false loops along its facade: 9 cm, then 30 cm; 8 cm with the
  // narrower window for its degenerate scans. A step set by 5 m halves the Intel log's search
  // time, but the test site's survey then misses loop closures: street ATE 2.2 to 3.1 cm.)
  CorrelativeSearchOptions search{.linear_window = 4.0,
                                  .angular_window = 0.785398163397448,
                                  .min_score = 0.55,
                                  .angular_step_range = 10.0,
                                  .ambiguity_radius = 0.3,
                                  .ambiguity_margin = 0.02};
  double degenerate_linear_window = 2.0;    // m
  double degenerate_angular_window = 0.52;  // rad (30 deg)
  int branch_and_bound_depth = 5;           // precomputed grids of 1 .. 2^(depth-1) cells
  int sample_every = 3;  // try one scan in this many against each finished submap
  // A scan with loop closures to this many submaps is searched no further (0: no limit): a
  // corridor driven twenty times would otherwise be searched against every earlier pass, most
  // searches failing, the graph no better for the ones that succeed.
  int max_closures_per_scan = 3;
  // And a scan whose branch-and-bound searches failed this many times (0: no limit): the search
  // work of a scan is then bounded. (Issue 19: Freiburg 079 80 s to 39 s, ATE 7.1 cm either
  // way; the Intel log 16 s to 11 s, 0.059 to 0.057 m; the test site's survey 19 s to 13 s,
  // ATE within 1 mm a level.)
  int max_failed_searches_per_scan = 5;
  int min_scan_gap = 30;  // submaps with a scan nearer than this in the recording are skipped
  // Least squares from the graph's estimate first: a score this much above min_score, reached
  // within quick_max_move, is a loop closure without the search (a negative margin: always
  // search).
  double quick_accept_margin = 0.1;
  double quick_max_move = 0.3;     // m
  bool require_free_space = true;  // search only submaps that saw the scan's place as free
  // Scans that fix the pose poorly (one straight wall: scan_conditioning below this) close no
  // loops: they would slide along the wall.
  double min_conditioning = 0.0;
  // A loop closure may move a scan from the graph's estimate by max_correction plus the drift
  // both ends gathered since their last loop closures (drift_per_metre of the way driven,
  // drift_per_radian of the turns; three sigmas of a level entry's uncertainty): a match
  // further off is a false one (a corridor shifted along itself). The search window shrinks to
  // it. 0: no limit.
  double max_correction = 0.3;    // m
  double drift_per_metre = 0.1;   // m per metre
  double drift_per_radian = 0.1;  // m per radian
  // And in heading: the search covers max_heading_correction plus the heading drift of both ends
  // (heading_drift_per_metre, heading_drift_per_radian; three sigmas of a level entry's), within
  // its angular window. 0: the whole window.
  double max_heading_correction = 0.1;  // rad
  // A loop closure that moves its scan from the graph's estimate further than max_correction
  // or max_heading_correction is believed only when another such closure, of a scan at most
  // agreement_scans away in the recording, implies the same motion between the two scans as the
  // graph holds, within agreement_distance and agreement_angle (0 scans: each closure is
  // believed alone). Off by default: on the corrected logs with issue 19's noise it held back
  // the true closures that correct a long loop's drift (fhw 0.38 .. 0.90 m ATE became 0.40 ..
  // 1.65 m; at 0.5 m and 5 deg, no better), and the test site's false ones are shifted the same
  // way in neighbouring scans, so they agree.
  int agreement_scans = 0;
  double agreement_distance = 0.2;         // m
  double agreement_angle = 0.035;          // rad (2 deg)
  double heading_drift_per_metre = 0.01;   // rad per metre
  double heading_drift_per_radian = 0.05;  // rad per radian
  LeastSquaresMatchOptions refine{.occupied_space_weight = 20.0, .rotation_weight = 1.0};
  double cache_mb = 24.0;  // MiB of precomputed grids kept for reuse
};

struct PoseGraphOptions {
  int optimize_every_n_scans = 30;
  double consecutive_translation_sigma = 0.1;  // m; local SLAM's motion between two scans
  double consecutive_rotation_sigma = 0.026;   // rad (1.5 deg)
  double submap_translation_sigma = 0.1;       // m; a scan's pose in the submaps it was added to
  double submap_rotation_sigma = 0.026;        // rad
  double loop_translation_sigma = 0.05;        // m; a loop closure's
  double loop_rotation_sigma = 0.01;           // rad
  double huber_scale = 1.0;  // in sigmas: loop closures further off than this count linearly
  double loop_outlier_sigmas = 0.0;  // loop closures left further off are dropped (0: never)
  // A loop closure's translation sigma along the direction its scan fixes least, and across it,
  // is at least how far its match slides that way before the score falls by the uniqueness
  // test's margin (loop.search.ambiguity_margin) on both sides, up to this (m; 0: the
  // isotropic loop_translation_sigma for every closure). A corridor's match slid along it says
  // little about where along it the scan is, and the graph is told so.
  double loop_spread_limit = 4.0;
  int max_iterations = 50;
};

struct Slam2dOptions {
  ScanFilterOptions filter;
  LocalSlamOptions local;
  LoopClosureOptions loop;
  PoseGraphOptions graph;
  // Cells of any one grid (a submap, the level's map): a log that needs more fails with
  // failure() naming mapping.max_map_cells, before the grid is allocated.
  double max_map_cells = 1e8;
};

// The grid SLAM back end (LevelSlam): scan matching into submaps, loop closure by branch and
// bound, and a pose graph, after Cartographer (Hess et al. 2016).
class Slam2d : public LevelSlam {
 public:
  explicit Slam2d(const Slam2dOptions& options);
  ~Slam2d();
  Slam2d(const Slam2d&) = delete;
  Slam2d& operator=(const Slam2d&) = delete;

  // The LevelSlam calls, as that interface says.
  void add_scan(const LaserScan& scan, const Rigid2& odometry,
                const Rigid2& laser_in_robot) override;
  void set_next_pose(const Rigid2& pose, double translation_sigma, double rotation_sigma) override;
  // Searches what is left for loop closures and optimises the whole graph once more.
  void finish() override;
  std::vector<Rigid2> trajectory() const override;
  // The occupancy grid of every scan at its optimised pose.
  OccupancyGrid occupancy_grid(double resolution) const override;
  const SlamStatistics& statistics() const override;
  std::string failure() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The laser pose each scan was taken from, in its robot frame (odometry^-1 laser), and the
// robot's odometry pose; scans with no pose in the log take odometry from ODOM messages.
struct ScanInput {
  const LaserScan* scan = nullptr;
  Rigid2 odometry, laser_in_robot;
};
std::vector<ScanInput> scan_inputs(const Dataset& log);

// Odometry a log's scans cannot have had: a step between consecutive scans further than
// filter.max_odometry_step, a turn beyond max_odometry_turn, a laser mount further than
// max_odometry_step from the robot, or values that are not finite. Each such step becomes no
// motion (the scan matcher then finds the scan's pose around the last one) and each mount the
// one before; `fault(input, what)` is told of each. Where one was found, the odometry chain is
// rebuilt from the identity out of the believed steps; otherwise the inputs stay as they are.
// Returns the number of faults.
std::size_t believe_odometry(
    std::vector<ScanInput>* inputs, const ScanFilterOptions& filter,
    const std::function<void(const ScanInput&, const std::string&)>& fault = {});

struct TimedTrajectory {
  std::vector<double> timestamps;
  std::vector<Rigid2> poses;
};

// Maps a whole log: `progress` is told the number of scans done.
TimedTrajectory run_slam_2d(const Dataset& log, const Slam2dOptions& options,
                            SlamStatistics* statistics, OccupancyGrid* map, double map_resolution,
                            const std::function<void(std::size_t)>& progress = {});

}  // namespace storey::slam
