#include "storey/slam/visual_odometry.hpp"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>

namespace storey::slam {

Eigen::Matrix3d rotation_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d camera_in_robot(const CameraCalibration& camera) {
  const Pose3& m = camera.camera_to_robot;
  // The camera body frame (x forward, y left, z up) in the robot frame, then the optical axes:
  // optical x = -body y, optical y = -body z, optical z = body x.
  Eigen::Matrix3d optical;
  optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotation_rpy(m.roll, m.pitch, m.yaw) * optical;
  t.translation() = Eigen::Vector3d(m.x, m.y, m.z);
  return t;
}

std::optional<StereoImage> read_stereo_image(const std::filesystem::path& dataset_directory,
                                             const StereoFrame& frame) {
  StereoImage out;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(dataset_directory / frame.left, ec) ||
      !std::filesystem::is_regular_file(dataset_directory / frame.disparity, ec))
    return std::nullopt;  // OpenCV would print a warning of its own
  out.grey = cv::imread((dataset_directory / frame.left).string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat disparity =
      cv::imread((dataset_directory / frame.disparity).string(), cv::IMREAD_UNCHANGED);
  if (out.grey.empty() || disparity.empty() || disparity.size() != out.grey.size())
    return std::nullopt;
  disparity.convertTo(out.disparity, CV_32F, disparity.depth() == CV_16U ? 1.0 / 256.0 : 1.0);
  return out;
}

std::optional<StereoMotion> stereo_motion(const StereoImage& a, const StereoImage& b,
                                          const CameraCalibration& camera,
                                          const VisualOdometryOptions& options) {
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(a.grey, corners, options.max_features, options.feature_quality,
                          options.min_feature_distance);
  if (corners.size() < 3) return std::nullopt;
  std::vector<cv::Point2f> tracked;
  std::vector<unsigned char> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(a.grey, b.grey, corners, tracked, status, error,
                           cv::Size(options.klt_window, options.klt_window), options.klt_levels);
  // 3D points of the matches with a disparity in both frames.
  const double fb = camera.fx * camera.baseline;
  const auto point = [&](const StereoImage& s, const cv::Point2f& px, Eigen::Vector3d* p) -> bool {
    const int u = static_cast<int>(std::lround(px.x)), v = static_cast<int>(std::lround(px.y));
    if (u < 0 || v < 0 || u >= s.disparity.cols || v >= s.disparity.rows) return false;
    const float d = s.disparity.at<float>(v, u);
    if (!(d >= options.min_disparity)) return false;
    const double z = fb / d;
    *p = {(px.x - camera.cx) * z / camera.fx, (px.y - camera.cy) * z / camera.fy, z};
    return true;
  };
  std::vector<Eigen::Vector3d> p0, p1;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    if (!status[i]) continue;
    Eigen::Vector3d x0, x1;
    if (point(a, corners[i], &x0) && point(b, tracked[i], &x1)) {
      p0.push_back(x0);
      p1.push_back(x1);
    }
  }
  const int n = static_cast<int>(p0.size());
  if (n < std::max(3, options.min_inliers)) return std::nullopt;
  // Inlier threshold from the stereo depth error sigma_z = z^2 sigma_d / (f b).
  std::vector<double> threshold(p0.size());
  for (std::size_t i = 0; i < p0.size(); ++i) {
    const double z = std::max(p0[i].z(), p1[i].z());
    threshold[i] =
        std::max(options.min_inlier_distance, 3.0 * z * z * options.disparity_sigma / fb);
  }
  const auto fit = [&](const std::vector<int>& idx) {
    Eigen::Matrix3Xd src(3, idx.size()), dst(3, idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k) {
      src.col(static_cast<Eigen::Index>(k)) = p0[static_cast<std::size_t>(idx[k])];
      dst.col(static_cast<Eigen::Index>(k)) = p1[static_cast<std::size_t>(idx[k])];
    }
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.matrix() = Eigen::umeyama(src, dst, false);
    return t;
  };
  const auto inliers_of = [&](const Eigen::Isometry3d& t) {
    std::vector<int> in;
    for (int i = 0; i < n; ++i)
      if ((t * p0[static_cast<std::size_t>(i)] - p1[static_cast<std::size_t>(i)]).norm() <
          threshold[static_cast<std::size_t>(i)])
        in.push_back(i);
    return in;
  };
  std::mt19937 rng(static_cast<std::uint32_t>(options.seed));
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> best;
  for (int it = 0; it < options.ransac_iterations; ++it) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    // Triplets whose points are nearly collinear fix no rotation.
    const Eigen::Vector3d u = p0[static_cast<std::size_t>(j)] - p0[static_cast<std::size_t>(i)];
    const Eigen::Vector3d v = p0[static_cast<std::size_t>(k)] - p0[static_cast<std::size_t>(i)];
    if (u.cross(v).norm() < 1e-3) continue;
    const std::vector<int> in = inliers_of(fit({i, j, k}));
    if (in.size() > best.size()) best = in;
  }
  if (static_cast<int>(best.size()) < options.min_inliers) return std::nullopt;
  // Least squares on the inliers, twice: the refit may take in a few more.
  Eigen::Isometry3d t = fit(best);
  const std::vector<int> again = inliers_of(t);
  if (again.size() >= best.size()) t = fit(again);
  StereoMotion m;
  // Points in frame b are t * points in frame a, so the camera moved by t^-1.
  m.camera_motion = t.inverse();
  m.matches = n;
  m.inliers = static_cast<int>(std::max(best.size(), again.size()));
  return m;
}

}  // namespace storey::slam
