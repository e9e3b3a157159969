#include "storey/slam/visual_odometry.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Geometry>
#include <array>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>

namespace storey::slam {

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

namespace {

// The 3D point (optical frame) of a pixel from the disparity there; false where it has none.
bool point_at(const StereoImage& s, const cv::Point2f& px, const CameraCalibration& camera,
              double min_disparity, Eigen::Vector3d* p, double* disparity = nullptr) {
  const int u = static_cast<int>(std::lround(px.x)), v = static_cast<int>(std::lround(px.y));
  if (u < 0 || v < 0 || u >= s.disparity.cols || v >= s.disparity.rows) return false;
  const float d = s.disparity.at<float>(v, u);
  if (!(d >= min_disparity)) return false;
  const double z = camera.fx * camera.baseline / d;
  *p = {(px.x - camera.cx) * z / camera.fx, (px.y - camera.cy) * z / camera.fy, z};
  if (disparity) *disparity = d;
  return true;
}

// Where a pixel of frame a should be in frame b when the camera moves by `motion` (a -> b): its
// 3D point moved, or, without a disparity, its ray turned (a point far away).
cv::Point2f predicted_pixel(const StereoImage& a, const cv::Point2f& px,
                            const CameraCalibration& camera, double min_disparity,
                            const Eigen::Isometry3d& motion) {
  Eigen::Vector3d p;
  Eigen::Vector3d q;
  if (point_at(a, px, camera, min_disparity, &p)) {
    q = motion.inverse() * p;
  } else {
    q = motion.linear().transpose() *
        Eigen::Vector3d((px.x - camera.cx) / camera.fx, (px.y - camera.cy) / camera.fy, 1.0);
  }
  if (!(q.z() > 1e-3)) return px;
  return {static_cast<float>(camera.fx * q.x() / q.z() + camera.cx),
          static_cast<float>(camera.fy * q.y() / q.z() + camera.cy)};
}

// KLT from a to b, each feature started where the prediction puts it when there is one.
void track_features(const StereoImage& a, const StereoImage& b,
                    const std::vector<cv::Point2f>& from, const CameraCalibration& camera,
                    const VisualOdometryOptions& options, const Eigen::Isometry3d* prediction,
                    std::vector<cv::Point2f>* to, std::vector<unsigned char>* status) {
  std::vector<float> error;
  int flags = 0;
  to->clear();
  if (prediction) {
    for (const cv::Point2f& px : from)
      to->push_back(predicted_pixel(a, px, camera, options.min_disparity, *prediction));
    flags = cv::OPTFLOW_USE_INITIAL_FLOW;
  }
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  const cv::Size window(options.klt_window, options.klt_window);
  cv::calcOpticalFlowPyrLK(a.grey, b.grey, from, *to, *status, error, window, options.klt_levels,
                           criteria, flags);
}

// Up to `count` corners, spread over a grid of feature_grid x feature_grid cells (each cell's
// share, its quality relative to its own strongest) so that one strong texture (bricks) does
// not take them all; `mask` (empty: none) marks where corners may be.
std::vector<cv::Point2f> detect_corners(const cv::Mat& grey, int count, const cv::Mat& mask,
                                        const VisualOdometryOptions& options) {
  std::vector<cv::Point2f> out;
  if (count <= 0) return out;
  const int grid = std::max(1, options.feature_grid);
  const int per_cell = std::max(1, (count + grid * grid - 1) / (grid * grid));
  for (int gy = 0; gy < grid; ++gy)
    for (int gx = 0; gx < grid; ++gx) {
      const cv::Rect cell(gx * grey.cols / grid, gy * grey.rows / grid,
                          (gx + 1) * grey.cols / grid - gx * grey.cols / grid,
                          (gy + 1) * grey.rows / grid - gy * grey.rows / grid);
      if (cell.width < 3 || cell.height < 3) continue;
      std::vector<cv::Point2f> corners;
      cv::goodFeaturesToTrack(grey(cell), corners, per_cell, options.feature_quality,
                              options.min_feature_distance, mask.empty() ? cv::Mat() : mask(cell));
      for (const cv::Point2f& c : corners)
        out.emplace_back(c.x + static_cast<float>(cell.x), c.y + static_cast<float>(cell.y));
    }
  return out;
}

struct RigidFit {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  // p1 = transform * p0
  std::vector<int> inliers;
};

// RANSAC over triplets of matches, then least squares on the inliers. `predicted` (p0 into
// p1's frame; may be null) rules out triplets whose motion is far from it.
std::optional<RigidFit> fit_rigid_motion(const std::vector<Eigen::Vector3d>& p0,
                                         const std::vector<Eigen::Vector3d>& p1,
                                         const CameraCalibration& camera,
                                         const VisualOdometryOptions& options,
                                         const Eigen::Isometry3d* predicted) {
  const int n = static_cast<int>(p0.size());
  if (n < std::max(3, options.min_inliers)) return std::nullopt;
  const double fb = camera.fx * camera.baseline;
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
  // A match is an inlier when the motion puts its point of frame a within inlier_pixels of
  // where frame b sees it, and its disparity within 3 disparity_sigma: in the image, where the
  // errors are, rather than in 3D, where a far point's depth error would let anything in.
  const auto inliers_of = [&](const Eigen::Isometry3d& t) {
    std::vector<int> in;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d q = t * p0[static_cast<std::size_t>(i)];
      const Eigen::Vector3d& b = p1[static_cast<std::size_t>(i)];
      if (!(q.z() > 1e-3)) continue;
      const double du = camera.fx * (q.x() / q.z() - b.x() / b.z());
      const double dv = camera.fy * (q.y() / q.z() - b.y() / b.z());
      const double dd = fb * (1.0 / q.z() - 1.0 / b.z());
      if (du * du + dv * dv < options.inlier_pixels * options.inlier_pixels &&
          std::abs(dd) < 3.0 * options.disparity_sigma)
        in.push_back(i);
    }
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
    const Eigen::Isometry3d t = fit({i, j, k});
    // A rotation far from the prediction's (the IMU's attitude and heading) is an aliasing
    // texture's false consensus.
    if (predicted && (Eigen::AngleAxisd(predicted->linear().transpose() * t.linear()).angle() >
                          options.max_rotation_error ||
                      (predicted->translation() - t.translation()).norm() >
                          options.max_translation_error + options.max_translation_error_per_metre *
                                                              predicted->translation().norm()))
      continue;
    const std::vector<int> in = inliers_of(t);
    if (in.size() > best.size()) best = in;
  }
  if (static_cast<int>(best.size()) < options.min_inliers) return std::nullopt;
  // Least squares on the inliers, twice: the refit may take in a few more.
  RigidFit out;
  out.transform = fit(best);
  std::vector<int> again = inliers_of(out.transform);
  if (again.size() >= best.size()) {
    out.transform = fit(again);
    out.inliers = std::move(again);
  } else {
    out.inliers = std::move(best);
  }
  return out;
}

// One sighting of a tracked feature: its frame, pixel and disparity (0: none there; RANSAC's
// inliers all have one).
struct Sighting {
  int frame = 0;
  double u = 0.0, v = 0.0, disparity = 0.0;
  bool inlier = false;    // RANSAC took it for its frame pair: only those are adjusted
  bool rejected = false;  // by bundle adjustment
};

using Track = std::vector<Sighting>;

// The 3D point (optical frame) of a sighting that has a disparity.
Eigen::Vector3d point_of(const Sighting& s, const CameraCalibration& camera) {
  const double z = camera.fx * camera.baseline / s.disparity;
  return {(s.u - camera.cx) * z / camera.fx, (s.v - camera.cy) * z / camera.fy, z};
}

// Reprojection of a point (world frame) into a camera (world -> camera as angle-axis and
// translation): the left image's pixel and the disparity, each over its sigma.
struct StereoReprojectionCost {
  double u, v, disparity, fx, fy, cx, cy, fb, pixel_sigma, disparity_sigma;
  template <typename T>
  bool operator()(const T* camera, const T* point, T* residual) const {
    T p[3];
    ceres::AngleAxisRotatePoint(camera, point, p);
    p[0] += camera[3];
    p[1] += camera[4];
    p[2] += camera[5];
    if (!(p[2] > T(1e-3))) return false;  // behind the camera: not a step Ceres may take
    residual[0] = (T(fx) * p[0] / p[2] + T(cx) - T(u)) / T(pixel_sigma);
    residual[1] = (T(fy) * p[1] / p[2] + T(cy) - T(v)) / T(pixel_sigma);
    residual[2] = (T(fb) / p[2] - T(disparity)) / T(disparity_sigma);
    return true;
  }
};

// Features tracked through the frames: corners of the first frame (and new ones wherever
// tracks were lost) followed by KLT; the motion of each pair by RANSAC on the tracks seen in
// both, whose outliers end there.
std::vector<std::optional<StereoMotion>> track_and_fit(
    const std::vector<std::optional<StereoImage>>& frames, const CameraCalibration& camera,
    const VisualOdometryOptions& options, const std::vector<Eigen::Isometry3d>& predictions,
    std::vector<Track>* tracks) {
  const int n = static_cast<int>(frames.size());
  std::vector<std::optional<StereoMotion>> motions(frames.size() > 0 ? frames.size() - 1 : 0);
  std::vector<std::size_t> active;  // tracks followed into the next frame
  for (int k = 0; k < n; ++k) {
    const std::optional<StereoImage>& image = frames[static_cast<std::size_t>(k)];
    if (!image) {
      active.clear();
      continue;
    }
    const auto sighting_at = [&](const cv::Point2f& px) {
      Sighting s{k, px.x, px.y, 0.0, false, false};
      Eigen::Vector3d unused;
      point_at(*image, px, camera, options.min_disparity, &unused, &s.disparity);
      return s;
    };
    if (!active.empty()) {
      const StereoImage& previous = *frames[static_cast<std::size_t>(k - 1)];
      std::vector<cv::Point2f> from, to;
      for (std::size_t t : active)
        from.emplace_back(static_cast<float>((*tracks)[t].back().u),
                          static_cast<float>((*tracks)[t].back().v));
      const Eigen::Isometry3d* prediction =
          predictions.empty() ? nullptr : &predictions[static_cast<std::size_t>(k - 1)];
      std::vector<unsigned char> status;
      track_features(previous, *image, from, camera, options, prediction, &to, &status);
      std::vector<std::size_t> followed;
      for (std::size_t i = 0; i < active.size(); ++i) {
        if (!status[i] || to[i].x < 0 || to[i].y < 0 || to[i].x > image->grey.cols - 1 ||
            to[i].y > image->grey.rows - 1)
          continue;
        (*tracks)[active[i]].push_back(sighting_at(to[i]));
        followed.push_back(active[i]);
      }
      // The pair's motion from the tracks with a 3D point in both frames.
      std::vector<Eigen::Vector3d> p0, p1;
      std::vector<std::size_t> of;
      for (std::size_t t : followed) {
        const Track& track = (*tracks)[t];
        const Sighting& a = track[track.size() - 2];
        const Sighting& b = track.back();
        if (a.disparity > 0.0 && b.disparity > 0.0) {
          const Eigen::Vector3d x0 = point_of(a, camera), x1 = point_of(b, camera);
          p0.push_back(x0);
          p1.push_back(x1);
          of.push_back(t);
        }
      }
      active.clear();
      const std::optional<Eigen::Isometry3d> points_motion =
          prediction ? std::optional<Eigen::Isometry3d>(prediction->inverse()) : std::nullopt;
      if (std::optional<RigidFit> fit = fit_rigid_motion(
              p0, p1, camera, options, points_motion ? &*points_motion : nullptr)) {
        StereoMotion m;
        m.camera_motion = fit->transform.inverse();
        m.matches = static_cast<int>(p0.size());
        m.inliers = static_cast<int>(fit->inliers.size());
        motions[static_cast<std::size_t>(k - 1)] = m;
        // Only the inliers go on: an outlier (a feature that slid along an edge, a moving
        // thing) or a track without a disparity at either end, which RANSAC could not check,
        // ends here, and only sightings RANSAC took are adjusted.
        for (int i : fit->inliers) {
          Track& track = (*tracks)[of[static_cast<std::size_t>(i)]];
          track[track.size() - 2].inlier = true;
          track.back().inlier = true;
          active.push_back(of[static_cast<std::size_t>(i)]);
        }
      } else {
        active = followed;
      }
    }
    // New corners away from the tracks followed, up to max_features in all.
    const int wanted = options.max_features - static_cast<int>(active.size());
    if (wanted > 0) {
      cv::Mat mask(image->grey.size(), CV_8U, cv::Scalar(255));
      for (std::size_t t : active)
        cv::circle(mask,
                   cv::Point(static_cast<int>(std::lround((*tracks)[t].back().u)),
                             static_cast<int>(std::lround((*tracks)[t].back().v))),
                   static_cast<int>(std::ceil(options.min_feature_distance)), cv::Scalar(0), -1);
      for (const cv::Point2f& c : detect_corners(image->grey, wanted, mask, options)) {
        tracks->push_back({sighting_at(c)});
        active.push_back(tracks->size() - 1);
      }
    }
  }
  return motions;
}

// Camera -> world of each frame from `first` to `last` (world: the first's camera frame),
// refined by bundle adjustment over sliding windows, each window's first camera held.
std::vector<Eigen::Isometry3d> bundle_adjust(
    const std::vector<std::optional<StereoMotion>>& motions, int first, int last,
    const CameraCalibration& camera, const VisualOdometryOptions& options,
    std::vector<Track>* tracks) {
  std::vector<Eigen::Isometry3d> pose(static_cast<std::size_t>(last - first + 1),
                                      Eigen::Isometry3d::Identity());
  for (int k = first; k < last; ++k)
    pose[static_cast<std::size_t>(k - first + 1)] =
        pose[static_cast<std::size_t>(k - first)] *
        motions[static_cast<std::size_t>(k)]->camera_motion;
  const double fb = camera.fx * camera.baseline;
  for (int w = first + 1; w <= last; ++w) {
    const int a = std::max(first, w - options.bundle_window + 1);
    // World -> camera of the window's frames, as angle-axis and translation.
    std::vector<std::array<double, 6>> cameras(static_cast<std::size_t>(w - a + 1));
    for (int k = a; k <= w; ++k) {
      const Eigen::Isometry3d to_camera = pose[static_cast<std::size_t>(k - first)].inverse();
      const Eigen::AngleAxisd aa(to_camera.linear());
      const Eigen::Vector3d r = aa.angle() * aa.axis();
      const Eigen::Vector3d t = to_camera.translation();
      cameras[static_cast<std::size_t>(k - a)] = {r.x(), r.y(), r.z(), t.x(), t.y(), t.z()};
    }
    // The tracks seen at least twice in the window (sightings RANSAC took, each with a
    // disparity), each with a point from its first sighting there.
    struct Feature {
      Track* track;
      Eigen::Vector3d point;
    };
    std::vector<Feature> features;
    for (Track& track : *tracks) {
      int seen = 0;
      const Sighting* anchor = nullptr;
      for (const Sighting& s : track) {
        if (s.frame < a || s.frame > w || s.rejected || !s.inlier) continue;
        if (seen++ == 0) anchor = &s;
      }
      if (seen < 2) continue;
      features.push_back({&track, pose[static_cast<std::size_t>(anchor->frame - first)] *
                                      point_of(*anchor, camera)});
    }
    if (features.empty()) continue;
    for (int pass = 0; pass < 2; ++pass) {
      ceres::Problem problem;
      std::vector<std::pair<Sighting*, ceres::ResidualBlockId>> blocks;
      for (Feature& f : features)
        for (Sighting& s : *f.track) {
          if (s.frame < a || s.frame > w || s.rejected || !s.inlier) continue;
          double* cam = cameras[static_cast<std::size_t>(s.frame - a)].data();
          const ceres::ResidualBlockId id = problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<StereoReprojectionCost, 3, 6, 3>(
                  new StereoReprojectionCost{s.u, s.v, s.disparity, camera.fx, camera.fy, camera.cx,
                                             camera.cy, fb, options.pixel_sigma,
                                             options.disparity_sigma}),
              new ceres::HuberLoss(1.0), cam, f.point.data());
          blocks.emplace_back(&s, id);
        }
      // The earliest camera of the window that sees a feature is held (the gauge).
      for (std::array<double, 6>& c : cameras)
        if (problem.HasParameterBlock(c.data())) {
          problem.SetParameterBlockConstant(c.data());
          break;
        }
      ceres::Solver::Options solver;
      solver.linear_solver_type = ceres::DENSE_SCHUR;
      solver.max_num_iterations = options.bundle_iterations;
      solver.logging_type = ceres::SILENT;
      solver.num_threads = 1;
      ceres::Solver::Summary summary;
      ceres::Solve(solver, &problem, &summary);
      // Sightings further off than outlier_sigmas are dropped, and the window solved again.
      bool dropped = false;
      for (auto& [s, id] : blocks) {
        double cost = 0.0;
        double residual[3] = {0.0, 0.0, 0.0};
        if (!problem.EvaluateResidualBlock(id, false, &cost, residual, nullptr)) continue;
        for (int i = 0; i < 3; ++i)
          if (std::abs(residual[i]) > options.outlier_sigmas) {
            s->rejected = true;
            dropped = true;
          }
      }
      if (!dropped) break;
    }
    for (int k = a + 1; k <= w; ++k) {
      const std::array<double, 6>& c = cameras[static_cast<std::size_t>(k - a)];
      const Eigen::Vector3d r(c[0], c[1], c[2]);
      Eigen::Isometry3d to_camera = Eigen::Isometry3d::Identity();
      if (r.norm() > 0.0)
        to_camera.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
      to_camera.translation() = Eigen::Vector3d(c[3], c[4], c[5]);
      pose[static_cast<std::size_t>(k - first)] = to_camera.inverse();
    }
  }
  return pose;
}

}  // namespace

std::optional<StereoMotion> stereo_motion(const StereoImage& a, const StereoImage& b,
                                          const CameraCalibration& camera,
                                          const VisualOdometryOptions& options,
                                          const Eigen::Isometry3d* prediction) {
  const std::vector<cv::Point2f> corners =
      detect_corners(a.grey, options.max_features, cv::Mat(), options);
  if (corners.size() < 3) return std::nullopt;
  std::vector<cv::Point2f> tracked;
  std::vector<unsigned char> status;
  track_features(a, b, corners, camera, options, prediction, &tracked, &status);
  // 3D points of the matches with a disparity in both frames.
  std::vector<Eigen::Vector3d> p0, p1;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    if (!status[i]) continue;
    Eigen::Vector3d x0, x1;
    if (point_at(a, corners[i], camera, options.min_disparity, &x0) &&
        point_at(b, tracked[i], camera, options.min_disparity, &x1)) {
      p0.push_back(x0);
      p1.push_back(x1);
    }
  }
  const std::optional<Eigen::Isometry3d> points_motion =
      prediction ? std::optional<Eigen::Isometry3d>(prediction->inverse()) : std::nullopt;
  const std::optional<RigidFit> fit =
      fit_rigid_motion(p0, p1, camera, options, points_motion ? &*points_motion : nullptr);
  if (!fit) return std::nullopt;
  StereoMotion m;
  // Points in frame b are t * points in frame a, so the camera moved by t^-1.
  m.camera_motion = fit->transform.inverse();
  m.matches = static_cast<int>(p0.size());
  m.inliers = static_cast<int>(fit->inliers.size());
  return m;
}

std::vector<std::optional<StereoMotion>> sequence_motion(
    const std::vector<std::optional<StereoImage>>& frames, const CameraCalibration& camera,
    const VisualOdometryOptions& options, const std::vector<Eigen::Isometry3d>& predictions) {
  // One prediction a pair, or none at all.
  const bool predicted = !frames.empty() && predictions.size() + 1 == frames.size();
  const std::vector<Eigen::Isometry3d> none;
  if (options.bundle_window < 2) {
    std::vector<std::optional<StereoMotion>> motions(frames.size() > 0 ? frames.size() - 1 : 0);
    for (std::size_t k = 1; k < frames.size(); ++k)
      if (frames[k - 1] && frames[k])
        motions[k - 1] = stereo_motion(*frames[k - 1], *frames[k], camera, options,
                                       predicted ? &predictions[k - 1] : nullptr);
    return motions;
  }
  std::vector<Track> tracks;
  std::vector<std::optional<StereoMotion>> motions =
      track_and_fit(frames, camera, options, predicted ? predictions : none, &tracks);
  // Each run of consecutive pairs with a motion is adjusted on its own.
  const int pairs = static_cast<int>(motions.size());
  for (int first = 0; first < pairs;) {
    if (!motions[static_cast<std::size_t>(first)]) {
      ++first;
      continue;
    }
    int last = first;
    while (last < pairs && motions[static_cast<std::size_t>(last)]) ++last;
    // Frames first..last, pairs first..last-1.
    const std::vector<Eigen::Isometry3d> pose =
        bundle_adjust(motions, first, last, camera, options, &tracks);
    for (int k = first; k < last; ++k)
      motions[static_cast<std::size_t>(k)]->camera_motion =
          pose[static_cast<std::size_t>(k - first)].inverse() *
          pose[static_cast<std::size_t>(k - first + 1)];
    first = last;
  }
  return motions;
}

}  // namespace storey::slam
