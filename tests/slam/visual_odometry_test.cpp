// Stereo visual odometry on frames ray cast in the test: a camera moving down a textured box
// (floor, ceiling, two walls, an end wall), the disparity exact plus Gaussian noise.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "storey/slam/visual_odometry.hpp"

namespace storey::slam {
namespace {

CameraCalibration small_camera() {
  CameraCalibration c;
  c.width = 320;
  c.height = 240;
  c.fx = c.fy = 200.0;
  c.cx = 159.5;
  c.cy = 119.5;
  c.baseline = 0.12;
  return c;
}

// A box in the optical frame of the first camera (x right, y down, z forward): walls at
// x = +-2, floor at y = 1.2, ceiling at y = -1.5, end wall at z = 9. Each face has its own
// blurred-noise texture, indexed by its two in-plane coordinates at 2 cm a texel.
class TexturedBox {
 public:
  TexturedBox() {
    cv::RNG rng(7);
    for (cv::Mat& t : texture_) {
      cv::Mat noise(512, 512, CV_32F);
      rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
      cv::GaussianBlur(noise, t, cv::Size(0, 0), 1.5);
      cv::normalize(t, t, 20.0, 235.0, cv::NORM_MINMAX);
    }
  }

  // The image and disparity a camera at `pose` (camera -> box frame) sees.
  StereoImage render(const Eigen::Isometry3d& pose, const CameraCalibration& c,
                     double disparity_sigma, std::mt19937* rng) const {
    std::normal_distribution<double> noise(0.0, disparity_sigma);
    StereoImage out;
    out.grey = cv::Mat(c.height, c.width, CV_8U);
    out.disparity = cv::Mat(c.height, c.width, CV_32F, cv::Scalar(0));
    for (int v = 0; v < c.height; ++v)
      for (int u = 0; u < c.width; ++u) {
        const Eigen::Vector3d ray_camera((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
        const Eigen::Vector3d o = pose.translation(), d = pose.linear() * ray_camera;
        double best = 1e9;
        double value = 0.0;
        // (axis, plane, face, the two in-plane axes)
        const struct {
          int axis;
          double at;
          int face, s, t;
        } planes[] = {{0, -2.0, 0, 2, 1},
                      {0, 2.0, 1, 2, 1},
                      {1, 1.2, 2, 0, 2},
                      {1, -1.5, 3, 0, 2},
                      {2, 9.0, 4, 0, 1}};
        for (const auto& p : planes) {
          if (std::abs(d[p.axis]) < 1e-9) continue;
          const double k = (p.at - o[p.axis]) / d[p.axis];
          if (k <= 0.0 || k >= best) continue;
          const Eigen::Vector3d x = o + k * d;
          best = k;
          value = sample(texture_[static_cast<std::size_t>(p.face)], x[p.s] / 0.02 + 256.0,
                         x[p.t] / 0.02 + 256.0);
        }
        out.grey.at<unsigned char>(v, u) =
            static_cast<unsigned char>(std::clamp(value, 0.0, 255.0));
        // Depth along the camera's axis.
        const double z = best * ray_camera.z();
        out.disparity.at<float>(v, u) = static_cast<float>(c.fx * c.baseline / z + noise(*rng));
      }
    return out;
  }

 private:
  static double sample(const cv::Mat& t, double x, double y) {
    const double fx = std::floor(x), fy = std::floor(y);
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const auto at = [&](int xx, int yy) {
      return static_cast<double>(
          t.at<float>(((yy % t.rows) + t.rows) % t.rows, ((xx % t.cols) + t.cols) % t.cols));
    };
    const double ax = x - fx, ay = y - fy;
    return (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) +
           ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1));
  }

  std::array<cv::Mat, 5> texture_;
};

// Camera poses down the box: 25 cm a frame, climbing 3 cm and turning 1.5 deg.
std::vector<Eigen::Isometry3d> truth_poses(int frames) {
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int k = 0; k < frames; ++k) {
    poses.push_back(pose);
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = Eigen::AngleAxisd(0.026, Eigen::Vector3d::UnitY()).toRotationMatrix();
    step.translation() = Eigen::Vector3d(0.0, -0.03, 0.25);
    pose = pose * step;
  }
  return poses;
}

struct Sequence {
  std::vector<std::optional<StereoImage>> frames;
  std::vector<Eigen::Isometry3d> truth;        // camera motion of each pair
  std::vector<Eigen::Isometry3d> predictions;  // the truth, a little off, as dead reckoning is
};

Sequence make_sequence(int frames) {
  static const TexturedBox box;
  const CameraCalibration c = small_camera();
  std::mt19937 rng(3);
  std::normal_distribution<double> off(0.0, 0.02);
  Sequence s;
  const std::vector<Eigen::Isometry3d> poses = truth_poses(frames);
  for (const Eigen::Isometry3d& p : poses) s.frames.emplace_back(box.render(p, c, 0.2, &rng));
  for (std::size_t k = 1; k < poses.size(); ++k) {
    s.truth.push_back(poses[k - 1].inverse() * poses[k]);
    Eigen::Isometry3d predicted = s.truth.back();
    predicted.translation() += Eigen::Vector3d(off(rng), off(rng), off(rng));
    s.predictions.push_back(predicted);
  }
  return s;
}

double translation_error(const StereoMotion& m, const Eigen::Isometry3d& truth) {
  return (m.camera_motion.translation() - truth.translation()).norm();
}

double rotation_error(const StereoMotion& m, const Eigen::Isometry3d& truth) {
  return Eigen::AngleAxisd(truth.linear().transpose() * m.camera_motion.linear()).angle();
}

// The papers' method: least squares in 3D on the inliers, where the end wall's points, 9 m
// off with 0.2 pixel of disparity noise, are 0.6 m deep in error; a few centimetres is what it
// gives.
TEST(VisualOdometry, AFramePairGivesTheCameraMotion) {
  const Sequence s = make_sequence(2);
  const std::optional<StereoMotion> m =
      stereo_motion(*s.frames[0], *s.frames[1], small_camera(), VisualOdometryOptions{});
  ASSERT_TRUE(m);
  EXPECT_GE(m->inliers, 50);
  EXPECT_LT(translation_error(*m, s.truth[0]), 0.08);
  EXPECT_LT(rotation_error(*m, s.truth[0]), 0.015);
}

TEST(VisualOdometry, BundleAdjustmentIsCloserToTheTruthThanFramePairs) {
  const Sequence s = make_sequence(6);
  VisualOdometryOptions pairs_only;
  pairs_only.bundle_window = 0;
  VisualOdometryOptions windowed;
  windowed.bundle_window = 5;
  const auto pairs = sequence_motion(s.frames, small_camera(), pairs_only, s.predictions);
  const auto adjusted = sequence_motion(s.frames, small_camera(), windowed, s.predictions);
  ASSERT_EQ(pairs.size(), 5u);
  ASSERT_EQ(adjusted.size(), 5u);
  double pair_sum = 0.0, adjusted_sum = 0.0;
  Eigen::Isometry3d chain = Eigen::Isometry3d::Identity(), whole = Eigen::Isometry3d::Identity();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    ASSERT_TRUE(pairs[k]);
    ASSERT_TRUE(adjusted[k]);
    pair_sum += translation_error(*pairs[k], s.truth[k]);
    adjusted_sum += translation_error(*adjusted[k], s.truth[k]);
    EXPECT_LT(translation_error(*adjusted[k], s.truth[k]), 0.01) << "pair " << k;
    EXPECT_LT(rotation_error(*adjusted[k], s.truth[k]), 0.003) << "pair " << k;
    chain = chain * adjusted[k]->camera_motion;
    whole = whole * s.truth[k];
  }
  EXPECT_LT(adjusted_sum, pair_sum);
  // 1.25 m down the box and 15 cm up: the chain's end within 2 cm, its height within 1 cm.
  EXPECT_LT((chain.translation() - whole.translation()).norm(), 0.02);
  EXPECT_LT(std::abs(chain.translation().y() - whole.translation().y()), 0.01);
}

TEST(VisualOdometry, AMissingFrameLeavesItsTwoPairsWithoutAMotion) {
  Sequence s = make_sequence(5);
  s.frames[2].reset();
  for (const int window : {0, 5}) {
    SCOPED_TRACE(window);
    VisualOdometryOptions options;
    options.bundle_window = window;
    const auto motions = sequence_motion(s.frames, small_camera(), options, s.predictions);
    ASSERT_EQ(motions.size(), 4u);
    EXPECT_TRUE(motions[0]);
    EXPECT_FALSE(motions[1]);
    EXPECT_FALSE(motions[2]);
    ASSERT_TRUE(motions[3]);
    EXPECT_LT(translation_error(*motions[3], s.truth[3]), window == 0 ? 0.15 : 0.02);
  }
}

TEST(VisualOdometry, ATexturelessViewGivesNoMotion) {
  StereoImage blank;
  blank.grey = cv::Mat(240, 320, CV_8U, cv::Scalar(128));
  blank.disparity = cv::Mat(240, 320, CV_32F, cv::Scalar(10.0f));
  EXPECT_FALSE(stereo_motion(blank, blank, small_camera(), VisualOdometryOptions{}));
  const auto motions = sequence_motion({blank, blank, blank}, small_camera(), {});
  ASSERT_EQ(motions.size(), 2u);
  EXPECT_FALSE(motions[0]);
  EXPECT_FALSE(motions[1]);
}

}  // namespace
}  // namespace storey::slam
