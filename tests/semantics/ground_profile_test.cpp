#include "storey/semantics/ground_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>

#include "storey/core/angles.hpp"
#include "storey/core/rotation.hpp"

namespace storey::semantics {
namespace {

// The simulator's camera: 640 x 480, 1 m up, pitched 25 deg down.
CameraCalibration camera() {
  CameraCalibration c;
  c.camera_to_robot = {0.15, 0.045, 1.0, 0.0, 25.0 * kPi / 180.0, 0.0};
  return c;
}

// A disparity image of the ground, exact: `hit` gives the depth along a ray (robot frame
// origin and direction) at which it meets the ground, if it does within 10 m.
cv::Mat render(const CameraCalibration& c,
               const std::function<std::optional<double>(const Eigen::Vector3d&,
                                                         const Eigen::Vector3d&)>& hit) {
  const Eigen::Isometry3d to_robot = camera_in_robot(c);
  cv::Mat d = cv::Mat::zeros(c.height, c.width, CV_32F);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      // Along the ray, the optical depth grows by one per unit of this direction.
      const Eigen::Vector3d ray =
          to_robot.linear() * Eigen::Vector3d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
      const std::optional<double> t = hit(to_robot.translation(), ray);
      if (t && *t > 0.0 && *t < 10.0)
        d.at<float>(v, u) = static_cast<float>(c.fx * c.baseline / *t);
    }
  return d;
}

// The depth at which a ray meets the plane n.p = k, if ahead.
std::optional<double> plane(const Eigen::Vector3d& o, const Eigen::Vector3d& r,
                            const Eigen::Vector3d& n, double k) {
  const double den = n.dot(r);
  if (std::abs(den) < 1e-12) return std::nullopt;
  const double t = (k - n.dot(o)) / den;
  return t > 0.0 ? std::optional<double>(t) : std::nullopt;
}

// Flat floor to x0, then a step of `rise` (its riser at x0, its tread beyond).
std::optional<double> step(const Eigen::Vector3d& o, const Eigen::Vector3d& r, double x0,
                           double rise) {
  std::optional<double> best;
  const auto take = [&](std::optional<double> t,
                        const std::function<bool(const Eigen::Vector3d&)>& valid) {
    if (t && valid(o + *t * r) && (!best || *t < *best)) best = t;
  };
  take(plane(o, r, Eigen::Vector3d::UnitZ(), 0.0),
       [&](const Eigen::Vector3d& p) { return p.x() < x0; });
  take(plane(o, r, Eigen::Vector3d::UnitX(), x0),
       [&](const Eigen::Vector3d& p) { return p.z() >= 0.0 && p.z() <= rise; });
  take(plane(o, r, Eigen::Vector3d::UnitZ(), rise),
       [&](const Eigen::Vector3d& p) { return p.x() >= x0; });
  return best;
}

TEST(GroundProfile, FlatGroundIsLevelInEveryBin) {
  const CameraCalibration c = camera();
  const GroundProfile g =
      ground_profile(render(c, [](const Eigen::Vector3d& o,
                                  const Eigen::Vector3d& r) { return step(o, r, 100.0, 0.0); }),
                     c, GroundProfileOptions{});
  ASSERT_EQ(g.height.size(), 26u);
  int seen = 0;
  for (std::size_t b = 0; b < g.height.size(); ++b) {
    if (std::isnan(g.height[b])) continue;
    ++seen;
    EXPECT_NEAR(g.height[b], 0.0, 0.005) << g.distance[b];
  }
  // The camera, pitched 25 deg down from 1 m, sees the ground from about 1 m ahead on.
  EXPECT_GT(seen, 15);
}

TEST(GroundProfile, AStepUpReadsItsRiseBeyondItsEdge) {
  const CameraCalibration c = camera();
  const GroundProfile g =
      ground_profile(render(c, [](const Eigen::Vector3d& o,
                                  const Eigen::Vector3d& r) { return step(o, r, 1.8, 0.15); }),
                     c, GroundProfileOptions{});
  int before = 0, after = 0;
  for (std::size_t b = 0; b < g.height.size(); ++b) {
    if (std::isnan(g.height[b])) continue;
    if (g.distance[b] < 1.7) {
      EXPECT_NEAR(g.height[b], 0.0, 0.005) << g.distance[b];
      ++before;
    } else if (g.distance[b] > 1.9) {
      EXPECT_NEAR(g.height[b], 0.15, 0.005) << g.distance[b];
      ++after;
    }
  }
  EXPECT_GT(before, 3);
  EXPECT_GT(after, 5);
}

TEST(GroundProfile, ARampRisesAlongItsSlope) {
  const CameraCalibration c = camera();
  const double slope = 8.0 * kPi / 180.0, x0 = 1.5;
  const Eigen::Vector3d n(-std::sin(slope), 0.0, std::cos(slope));  // the ramp's plane
  const GroundProfile g = ground_profile(
      render(c,
             [&](const Eigen::Vector3d& o, const Eigen::Vector3d& r) -> std::optional<double> {
               const std::optional<double> floor = plane(o, r, Eigen::Vector3d::UnitZ(), 0.0);
               if (floor && (o + *floor * r).x() < x0) return floor;
               return plane(o, r, n, n.dot(Eigen::Vector3d(x0, 0.0, 0.0)));
             }),
      c, GroundProfileOptions{});
  int on_ramp = 0;
  for (std::size_t b = 0; b < g.height.size(); ++b) {
    if (std::isnan(g.height[b]) || g.distance[b] < x0 + 0.1) continue;
    EXPECT_NEAR(g.height[b], std::tan(slope) * (g.distance[b] - x0), 0.01) << g.distance[b];
    ++on_ramp;
  }
  EXPECT_GT(on_ramp, 5);
}

TEST(GroundProfile, NoDisparityGivesNoHeights) {
  const CameraCalibration c = camera();
  const GroundProfile g =
      ground_profile(cv::Mat::zeros(c.height, c.width, CV_32F), c, GroundProfileOptions{});
  for (double h : g.height) EXPECT_TRUE(std::isnan(h));
  for (int n : g.points) EXPECT_EQ(n, 0);
}

TEST(FitFloor, AFloorSeenTiltedReadsItsTiltAndAStepBeyondIsLeftOut) {
  // A camera pitched 0.5 deg further down than its calibration says: each ray is taken for a
  // flatter one, and the floor seems to rise ahead.
  CameraCalibration seen = camera();
  const double bias = 0.5 * kPi / 180.0;
  CameraCalibration truth = seen;
  truth.camera_to_robot.pitch += bias;
  const GroundProfile g =
      ground_profile(render(truth, [](const Eigen::Vector3d& o,
                                      const Eigen::Vector3d& r) { return step(o, r, 2.2, 0.15); }),
                     seen, GroundProfileOptions{});
  const std::optional<FloorLine> floor = fit_floor(g, {});
  ASSERT_TRUE(floor);
  EXPECT_NEAR(floor->slope, std::tan(bias), 0.002);
  EXPECT_NEAR(floor->offset, 0.0, 0.01);

  // Level: nothing to correct; a profile with too few floor bins: no line.
  const GroundProfile level =
      ground_profile(render(seen, [](const Eigen::Vector3d& o,
                                     const Eigen::Vector3d& r) { return step(o, r, 100.0, 0.0); }),
                     seen, GroundProfileOptions{});
  ASSERT_TRUE(fit_floor(level, {}));
  EXPECT_NEAR(fit_floor(level, {})->slope, 0.0, 0.001);
  GroundProfile few;
  few.distance = {0.45, 0.55, 2.0};
  few.height = {0.0, 0.0, 0.0};
  EXPECT_FALSE(fit_floor(few, {}));
}

}  // namespace
}  // namespace storey::semantics
