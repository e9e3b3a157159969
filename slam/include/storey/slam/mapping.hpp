// The SLAM stage end to end: a recording in, the multi-level map out.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/diagnostic.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/slam/level_identity.hpp"
#include "storey/slam/level_slam.hpp"
#include "storey/slam/slam_2d.hpp"
#include "storey/slam/visual_odometry.hpp"

namespace storey::slam {

// Plane-to-plane transitions from the IMU (Iocchi et al., IV.A): a threshold on the pitch.
struct TransitionOptions {
  double pitch_threshold = 0.035;  // rad (2 deg); |pitch| above it: between two planes
  double join_gap = 1.0;           // s; excursions closer than this are one transition
  double margin = 0.5;             // s; a transition starts and ends this much wider
};

// 1D SLAM on z (IV.D): a level at each transition, merged with a known one within this.
struct LevelOptions {
  // A level reached again is the nearest known one within max(merge_distance, 3 sigma) of the
  // z measured, sigma the spread of both estimates; each transition adds
  // (dz_sigma + dz_sigma_per_metre |dz|) to the spread, and a merge fuses the two estimates.
  double merge_distance = 0.025;     // m (the test site's corridor is 5 cm below the lab)
  double dz_sigma = 0.01;            // m per transition
  double dz_sigma_per_metre = 0.04;  // m per metre climbed
  // Uncertainty of a re-entered level's first pose, per stereo frame of the transition.
  double translation_sigma_per_frame = 0.03;  // m
  double fallback_sigma_factor = 4.0;         // IMU and odometry instead of stereo: this much wider
  // The turn through a transition is the mean of three measurements weighted by these: the
  // stereo chain's (per frame pair), odometry's and the IMU's heading change (the mean of its
  // readings within imu_yaw_window of either end).
  double visual_yaw_sigma_per_pair = 0.01;     // rad
  double odometry_yaw_sigma = 0.003;           // rad
  double odometry_yaw_sigma_per_metre = 0.01;  // rad per metre driven
  double imu_yaw_sigma = 0.005;                // rad; 0: the IMU's heading is not used
  double imu_yaw_window = 0.25;                // s
  // A frame pair's stereo motion is used only within this of odometry's, in the plane, and
  // its climb within the climbs dead reckoning allows (climb_bounds) or within
  // vertical_agreement of dead reckoning's own.
  double odometry_agreement = 0.1;            // m
  double odometry_agreement_per_metre = 0.3;  // m per metre driven
  double vertical_agreement = 0.03;           // m
  // Beyond the paper (issue 20): the candidates within the height gate told apart by the first
  // scan on the level, matched against each one's map.
  LevelIdentityOptions identity;
};

struct MappingOptions {
  // The 2D SLAM back end that maps each level (slam_backend_names()); `slam` is the grid's.
  std::string backend = "grid";
  Slam2dOptions slam;
  TransitionOptions transitions;
  LevelOptions levels;
  VisualOdometryOptions visual_odometry;
  double map_resolution = 0.05;  // m per cell of the written maps
  // The IMU's heading (a gyro's, which drifts far less than wheels do on turns) replaces
  // odometry's turns between scans; odometry keeps the distances.
  bool imu_heading = true;
  // Limits on the CARMEN log read (CarmenLimits; docs/dataset-format.md, "Limits on input").
  int input_max_line_bytes = 16 << 20;  // bytes
  int input_max_readings = 100000;
  CarmenLimits carmen_limits() const;
  // The options each level's SLAM runs with: where the IMU's heading turns the prediction
  // (imu_heading, and a run with IMU readings), local matching's rotation sigmas are the
  // IMU's (LocalSlamOptions::imu_rotation_sigma_per_radian and _per_metre).
  MappingOptions for_levels(bool has_imu) const;
};

// The 2D SLAM back ends by name: "grid" (Slam2d).
const std::vector<std::string>& slam_backend_names();

// A back end for one level, options.backend's with its options; nullptr for an unknown name.
std::unique_ptr<LevelSlam> make_level_slam(const MappingOptions& options);

// One transition between planes and the motion measured through it.
struct Transition {
  double start = 0.0, end = 0.0;                             // s
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();  // robot at start -> at end
  int frames = 0;                                            // stereo frames chained
  int fallback_pairs = 0;  // frame pairs measured by IMU and odometry instead
  double yaw_sigma = 0.0;  // rad; of the turn in `motion`
  std::size_t from_level = 0, to_level = 0;
  // How the level entered was told: by height alone, or by the first scan after it matched
  // against the candidates' maps (level_identity.hpp): a level the height did not put first
  // (`recognised`), a new one although the height fit a known one (`told_apart`), or the
  // nearest in height although two or more known levels were near enough and the scan told
  // none of them apart (`undecided`: map_recording warns). decide_level's verdict, or kHeight
  // where no scan was asked.
  using Identity = LevelDecision::Kind;
  Identity identity = Identity::kHeight;
};

// The intervals of a recording's IMU readings with |pitch| above the threshold, joined and
// widened.
std::vector<Transition> detect_transitions(const std::vector<ImuReading>& imu,
                                           const TransitionOptions& options);

// The robot's motion between two times from odometry and the IMU's pitch (dead reckoning),
// in levelled frames. Wheels measure the distance along the ground: on a flight, cos(pitch) of
// each increment between the scans' odometry poses is its motion in the plane (a stair's 30 deg
// taken as the plane's put the storey above 15 % of the flight's length too far on), and the
// climb is the distance between the ends times the mean of -sin(pitch) over the span (REP-103:
// nose up is negative pitch).
Eigen::Isometry3d dead_reckoning(const std::vector<ScanInput>& inputs,
                                 const std::vector<ImuReading>& imu, double t0, double t1);

// The climbs dead reckoning allows between two times: the distance driven times -sin(pitch) at
// the least and the most the IMU read over them (from the reading nearest t0 to the first at or
// after t1). Where the pitch changes (a flight's foot, its head) odometry cannot say where in
// the span it did: truth +8.6 cm, dead reckoning's mean +0.8, these bounds 0 to +22 cm.
std::pair<double, double> climb_bounds(const std::vector<ScanInput>& inputs,
                                       const std::vector<ImuReading>& imu, double t0, double t1);

// The camera's motion (optical frame) between two times as dead reckoning predicts it:
// odometry's motion in the plane, the IMU's pitch along the distance driven for the climb, and
// the IMU's roll and pitch at both ends. Visual odometry starts from it through a transition.
Eigen::Isometry3d predicted_camera_motion(const std::vector<ScanInput>& inputs,
                                          const std::vector<ImuReading>& imu,
                                          const CameraCalibration& camera, double t0, double t1);

// 1D SLAM on z (IV.D): a level after each transition (its motion's dz), merged with the nearest
// known level within the gate of LevelOptions; each level's height and variance fused over its
// visits. Sets each transition's from_level and to_level; returns the levels' heights (the
// first is z = 0).
std::vector<double> level_heights(std::vector<Transition>* transitions,
                                  const LevelOptions& options);

// The 1D SLAM on z as it goes: after a transition climbing dz from the current level, the known
// levels within the gate (nearest first), and the level entered.
class LevelHeights {
 public:
  explicit LevelHeights(const LevelOptions& options) : options_(options) {}
  std::vector<std::size_t> candidates(double dz) const;
  // Enters level k (a new one at the height reached when k is size()); returns its index.
  std::size_t enter(std::size_t k, double dz);
  std::size_t current() const { return current_; }
  std::size_t size() const { return z_.size(); }
  const std::vector<double>& z() const { return z_; }

 private:
  double step_variance(double dz) const;
  LevelOptions options_;
  std::vector<double> z_ = {0.0}, variance_ = {0.0};
  std::size_t current_ = 0;
  double running_variance_ = 0.0;  // of the running z
};

struct MappingReport {
  SlamStatistics slam;  // summed over the levels
  std::vector<Transition> transitions;
  double wall_seconds = 0.0;
  double data_seconds = 0.0;  // from the first scan to the last
  // False where the scans' timestamps cannot time the log (scan_clock says why; data_seconds
  // means nothing then).
  bool usable_clock = true;
  std::size_t odometry_faults = 0;  // steps and mounts not believed (believe_odometry)
};

// A recording with IMU readings is cut at its transitions into levels (1D SLAM on z, the motion
// through each transition by stereo visual odometry read from `dataset_directory`), each
// level mapped by its own 2D SLAM and aligned with the 4 parameters dx dy dz dtheta; without IMU
// readings it is one level. `progress(fraction)` is called as scans are mapped. Warnings (scans
// with no usable reading, timestamps going backwards) go to diagnostics; nullopt with an error when
// nothing can be mapped.
std::optional<MultiLevelMap> map_recording(const Dataset& recording, const MappingOptions& options,
                                           DiagnosticList& diagnostics, MappingReport* report,
                                           const std::function<void(double)>& progress = {},
                                           const std::filesystem::path& dataset_directory = {});

}  // namespace storey::slam
