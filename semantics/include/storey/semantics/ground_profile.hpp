// The ground in front of the robot from one stereo frame: the height of the stereo points, in
// the robot frame, in bins of distance ahead along its axis (paper 004, section 5: the 3D data
// the stairs and ramps classifier reads). Flat ground reads 0 in every bin, a stair up its
// treads' heights, a ramp a straight rise.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "storey/core/dataset.hpp"

namespace storey::semantics {

struct GroundProfileOptions {
  double min_distance = 0.4;  // m ahead of the robot's origin, first bin's near edge
  double max_distance = 3.0;  // m, last bin's far edge
  double bin = 0.1;           // m
  double half_width = 0.4;    // m either side of the robot's axis
  int min_points = 10;        // a bin with fewer points has no height
  int stride = 2;             // pixels between the disparities read, each way
};

struct GroundProfile {
  std::vector<double> distance;  // m, each bin's middle
  std::vector<double> height;    // m, the median height of its points; NaN without enough
  std::vector<double> spread;    // m, their interquartile range (a riser spreads a bin)
  std::vector<int> points;
};

// `disparity`: pixels, CV_32F, 0 where there is none (StereoImage::disparity).
GroundProfile ground_profile(const cv::Mat& disparity, const CameraCalibration& camera,
                             const GroundProfileOptions& options);

}  // namespace storey::semantics
