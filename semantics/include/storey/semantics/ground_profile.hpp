// The ground in front of the robot from one stereo frame: the height of the stereo points, in
// the robot frame, in bins of distance ahead along its axis (paper 004, section 5: the 3D data
// the stairs and ramps classifier reads). Flat ground reads 0 in every bin, a stair up its
// treads' heights, a ramp a straight rise; levelled by the IMU's tilt, a ramp the robot is on
// still reads its rise.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "storey/core/dataset.hpp"

namespace storey::semantics {

struct GroundProfileOptions {
  double min_distance = 0.4;  // m ahead of the robot's origin, first bin's near edge
  double max_distance = 3.0;  // m, last bin's far edge
  double bin = 0.1;           // m
  // Beyond max_distance, coarser bins out to far_distance (the floor below a flight going
  // down shows only there); far_distance <= max_distance: none.
  double far_distance = 0.0;  // m
  double far_bin = 0.5;       // m
  double half_width = 0.4;    // m either side of the robot's axis
  int min_points = 10;        // a bin with fewer points has no height
  int stride = 2;             // pixels between the disparities read, each way
};

// The bins' near edges, from min_distance on.
std::vector<double> profile_bin_edges(const GroundProfileOptions& options);

struct GroundProfile {
  std::vector<double> distance;  // m, each bin's middle
  std::vector<double> height;    // m, the median height of its points; NaN without enough
  std::vector<double> spread;    // m, their interquartile range (a riser spreads a bin)
  std::vector<int> points;
};

// The robot's tilt from the IMU (REP-103 roll and pitch, rad): the points are levelled by it,
// so that x runs ahead along the heading and z up against gravity from the robot's origin.
struct Tilt {
  double roll = 0.0, pitch = 0.0;
};

// The stereo points in front of the robot, levelled: x ahead, y left, z up (m), every
// `stride`-th pixel each way, within `half_width` of the axis and from `min_distance` to
// `max_distance` (or `far_distance`) ahead. `disparity`: pixels, CV_32F, 0 where there is none.
std::vector<Eigen::Vector3d> ground_points(const cv::Mat& disparity,
                                           const CameraCalibration& camera,
                                           const GroundProfileOptions& options, Tilt tilt = {});

// The profile of those points (StereoImage::disparity).
GroundProfile ground_profile(const cv::Mat& disparity, const CameraCalibration& camera,
                             const GroundProfileOptions& options, Tilt tilt = {});
GroundProfile ground_profile(const std::vector<Eigen::Vector3d>& points,
                             const GroundProfileOptions& options);

// The floor the robot stands on as the profile's nearest bins see it: height = offset + slope *
// distance ahead. Level, it reads 0 and 0; an IMU whose pitch is biased, or a camera mounted a
// little off its calibration, tilts it. Only the bins nearer than `max_distance` and within
// `max_height` of 0 (not a step, a ramp's far end) are fitted, twice: the second time without
// the bins more than `max_residual` off the first line. nullopt with fewer than `min_bins`.
struct FloorLine {
  double offset = 0.0;  // m
  double slope = 0.0;   // m of height per m ahead
};
struct FloorFitOptions {
  double max_distance = 1.6;    // m
  double max_height = 0.05;     // m
  double max_residual = 0.015;  // m
  int min_bins = 6;
};
std::optional<FloorLine> fit_floor(const GroundProfile& profile, const FloorFitOptions& options);

}  // namespace storey::semantics
