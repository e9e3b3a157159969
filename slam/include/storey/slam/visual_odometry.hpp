// Stereo visual odometry over the frames of a level transition (Iocchi et al., "Building
// multi-level planar maps integrating LRF, stereo vision and IMU sensors", IV.B): KLT features
// tracked from one left image to the next, 3D points from the disparity and the calibration,
// RANSAC over triplets of matches for the rigid motion, least squares on the inliers; beyond
// the paper (its future work), a windowed bundle adjustment with Ceres over the frames, and
// KLT and RANSAC started from dead reckoning's prediction.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/rotation.hpp"

namespace storey::slam {

struct VisualOdometryOptions {
  int max_features = 200;              // goodFeaturesToTrack (paper: about 200)
  double feature_quality = 0.01;       // relative corner strength
  double min_feature_distance = 10.0;  // pixels between features
  int feature_grid = 4;                // corners are spread over grid x grid cells, each its share
  int klt_window = 21;                 // pixels, calcOpticalFlowPyrLK's window
  int klt_levels = 3;                  // pyramid levels
  double min_disparity = 1.0;          // pixels; less is too far to trust
  double disparity_sigma = 0.5;        // pixels, the disparity's error
  double inlier_pixels = 2.0;          // a match the motion moves this near (and its disparity
                                       // within 3 disparity_sigma) is an inlier
  // With a prediction, RANSAC keeps only motions this near it: a repeating texture (bricks)
  // gives a false consensus shifted by its period.
  double max_rotation_error = 0.035;             // rad
  double max_translation_error = 0.05;           // m
  double max_translation_error_per_metre = 0.2;  // m per metre predicted
  int ransac_iterations = 300;
  int min_inliers = 8;
  int seed = 1;  // RANSAC's draws, for the same result on every run
  // Windowed bundle adjustment over a sequence of frames (the papers' future work): features are
  // tracked from frame to frame, and each window of this many frames is solved again by Ceres
  // on the reprojection and disparity errors of every feature it sees, its earliest camera
  // that sees one held. 0 or 1: frame pairs only.
  int bundle_window = 5;
  double pixel_sigma = 0.5;     // pixels; KLT's position error, the Huber scale with it
  double outlier_sigmas = 3.0;  // observations further off are dropped and the window solved again
  int bundle_iterations = 30;   // Ceres iterations per window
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
// With a predicted motion (dead reckoning's), KLT starts each feature where the prediction puts
// it: at 1 Hz a frame pair moves features tens of pixels, and on a repeating texture (bricks)
// KLT from the same place locks onto the wrong period.
std::optional<StereoMotion> stereo_motion(const StereoImage& a, const StereoImage& b,
                                          const CameraCalibration& camera,
                                          const VisualOdometryOptions& options,
                                          const Eigen::Isometry3d* prediction = nullptr);

// The camera's motion between each frame of a sequence and the next (one fewer than the
// frames; nullopt where either frame is missing or too few features match). With
// `bundle_window` of 2 or more, features are tracked through the sequence (lost ones replaced
// by new corners), each pair's motion is found by the RANSAC of `stereo_motion` and then
// refined by bundle adjustment over sliding windows of consecutive pairs that have a motion;
// otherwise each pair is `stereo_motion`. `predictions` (one per pair; any other count: none)
// start KLT and bound RANSAC.
std::vector<std::optional<StereoMotion>> sequence_motion(
    const std::vector<std::optional<StereoImage>>& frames, const CameraCalibration& camera,
    const VisualOdometryOptions& options, const std::vector<Eigen::Isometry3d>& predictions = {});

}  // namespace storey::slam
