// Stereo visual odometry over the frames of a level transition (Iocchi et al., "Building
// multi-level planar maps integrating LRF, stereo vision and IMU sensors", IV.B): KLT features
// tracked from one left image to the next, 3D points from the disparity and the calibration,
// RANSAC over triplets of matches for the rigid motion, least squares on the inliers.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>

#include "storey/core/dataset.hpp"

namespace storey::slam {

struct VisualOdometryOptions {
  int max_features = 200;              // goodFeaturesToTrack (paper: about 200)
  double feature_quality = 0.01;       // relative corner strength
  double min_feature_distance = 10.0;  // pixels between features
  int klt_window = 21;                 // pixels, calcOpticalFlowPyrLK's window
  int klt_levels = 3;                  // pyramid levels
  double min_disparity = 1.0;          // pixels; less is too far to trust
  double disparity_sigma = 0.5;        // pixels, for the depth-dependent inlier threshold
  double min_inlier_distance = 0.03;   // m; matches within max(this, 3 sigma_z) are inliers
  int ransac_iterations = 300;
  int min_inliers = 8;
  int seed = 1;  // RANSAC's draws, for the same result on every run
};

// A stereo frame's left image in grey and its disparity in pixels (0: none).
struct StereoImage {
  cv::Mat grey;       // CV_8U
  cv::Mat disparity;  // CV_32F
};

// Reads frames.csv's two images (the disparity PNG holds disparity x 256); nullopt when either
// is missing or unreadable.
std::optional<StereoImage> read_stereo_image(const std::filesystem::path& dataset_directory,
                                             const StereoFrame& frame);

struct StereoMotion {
  Eigen::Isometry3d camera_motion = Eigen::Isometry3d::Identity();  // camera 0 -> camera 1
  int matches = 0, inliers = 0;
};

// The camera's motion from frame a to frame b (optical frame: x right, y down, z forward).
std::optional<StereoMotion> stereo_motion(const StereoImage& a, const StereoImage& b,
                                          const CameraCalibration& camera,
                                          const VisualOdometryOptions& options);

// The left camera's pose in the robot frame (x forward, y left, z up), optical axes.
Eigen::Isometry3d camera_in_robot(const CameraCalibration& camera);

// Rotation of roll, pitch, yaw (z-y-x, REP-103).
Eigen::Matrix3d rotation_rpy(double roll, double pitch, double yaw);

}  // namespace storey::slam
