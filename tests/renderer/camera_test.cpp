#include "storey/renderer/camera.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "renderer_test_util.hpp"

#include "scratch_path.hpp"
#include "storey/core/angles.hpp"

namespace storey::renderer {
namespace {

// storey's z-up world point to the glTF frame.
Eigen::Vector3d gltf(double x, double y, double z) {
  return {x, z, -y};
}

Eigen::Vector3d forward(const Camera& c) {
  return -c.world.block<3, 1>(0, 2).normalized();
}

TEST(Camera, ViewsArePlacedAsTheScriptSays) {
  auto m = testing::model_from_script(
      "add floor f points=[(0, 0), (4, 0), (4, 4)]\n"
      "navigate view v at=(1, 2, 1.5) yaw=90 pitch=-30 fov=50\n");
  ASSERT_TRUE(m);
  DiagnosticList d;
  auto c = view_camera(*m, "v", d);
  ASSERT_TRUE(c) << d.to_string();
  EXPECT_TRUE(c->position().isApprox(gltf(1, 2, 1.5), 1e-6));
  // Looking along +y (north) and 30 degrees down, in glTF coordinates.
  const Eigen::Vector3d expected =
      gltf(0, std::cos(30 * kRadiansPerDegree), -std::sin(30 * kRadiansPerDegree));
  EXPECT_TRUE(forward(*c).isApprox(expected, 1e-6)) << forward(*c).transpose();
  EXPECT_NEAR(c->yfov, 50 * kRadiansPerDegree, 1e-6);
  EXPECT_FALSE(view_camera(*m, "nope", d));
  EXPECT_NE(d.to_string().find("no view 'nope' (the cameras are: v)"), std::string::npos)
      << d.to_string();
}

TEST(Camera, PathsGiveFramesAtTheirFrameRateThroughTheirKeys) {
  auto m = testing::model_from_script(
      "add floor f points=[(0, 0), (10, 0), (10, 10)]\n"
      "navigate path p speed=2 fps=10 eye=1.5 points=[(0, 0), (4, 0), (4, 6)]\n");
  ASSERT_TRUE(m);
  for (PathInterpolation mode : {PathInterpolation::kAsAuthored, PathInterpolation::kSmooth}) {
    DiagnosticList d;
    auto w = path_walkthrough(*m, "p", 0.0, mode, d);
    ASSERT_TRUE(w) << d.to_string();
    EXPECT_DOUBLE_EQ(w->fps, 10.0);
    // 10 m at 2 m/s: 5 s, so 51 frames.
    ASSERT_EQ(w->frames.size(), 51u);
    EXPECT_TRUE(w->frames[0].position().isApprox(gltf(0, 0, 1.5), 1e-5));
    EXPECT_TRUE(w->frames[20].position().isApprox(gltf(4, 0, 1.5), 1e-5));  // key at 2 s
    EXPECT_TRUE(w->frames[50].position().isApprox(gltf(4, 6, 1.5), 1e-5));
    // Along the first segment the camera looks east.
    EXPECT_TRUE(forward(w->frames[0]).isApprox(gltf(1, 0, 0), 1e-5));
  }
  DiagnosticList d;
  auto twice = path_walkthrough(*m, "p", 20.0, PathInterpolation::kSmooth, d);
  ASSERT_TRUE(twice);
  EXPECT_EQ(twice->frames.size(), 101u);
}

TEST(Camera, SmoothPathsHaveNoCornerWhereLinearOnesDo) {
  auto m = testing::model_from_script(
      "add floor f points=[(0, 0), (10, 0), (10, 10)]\n"
      "navigate path p speed=1 fps=50 points=[(0, 0), (4, 0), (4, 4)]\n");
  ASSERT_TRUE(m);
  DiagnosticList d;
  auto linear = path_walkthrough(*m, "p", 0, PathInterpolation::kAsAuthored, d);
  auto smooth = path_walkthrough(*m, "p", 0, PathInterpolation::kSmooth, d);
  ASSERT_TRUE(linear && smooth);
  // Velocity just before and after the corner at frame 200 (t = 4 s).
  auto turn = [](const Walkthrough& w) {
    const Eigen::Vector3d before = w.frames[200].position() - w.frames[199].position();
    const Eigen::Vector3d after = w.frames[201].position() - w.frames[200].position();
    return std::acos(std::clamp(before.normalized().dot(after.normalized()), -1.0, 1.0));
  };
  EXPECT_GT(turn(*linear), 80 * kRadiansPerDegree);
  EXPECT_LT(turn(*smooth), 5 * kRadiansPerDegree);
}

TEST(Camera, TrajectoryFilesAreFollowed) {
  const auto dir = storey::scratch_path("storey_camera_test");
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "t.txt");
    f << "# t x y z yaw pitch roll\n100 0 0 1 0 0 0\n101 1 0 1 90 0 0\n102 1 1 1 90 0 0\n";
  }
  DiagnosticList d;
  auto keys = read_trajectory((dir / "t.txt").string(), d);
  ASSERT_TRUE(keys) << d.to_string();
  ASSERT_EQ(keys->size(), 3u);
  Walkthrough w =
      keys_walkthrough(*keys, 4.0, 60 * kRadiansPerDegree, PathInterpolation::kAsAuthored);
  ASSERT_EQ(w.frames.size(), 9u);
  EXPECT_TRUE(w.frames[4].position().isApprox(gltf(1, 0, 1), 1e-6));
  EXPECT_TRUE(forward(w.frames[4]).isApprox(gltf(0, 1, 0), 1e-6));
  {
    std::ofstream f(dir / "bad.txt");
    f << "0 0 0 1 0 0 0\n1 0 0\n";
  }
  DiagnosticList bad;
  EXPECT_FALSE(read_trajectory((dir / "bad.txt").string(), bad));
  EXPECT_NE(bad.to_string().find("bad.txt:2:"), std::string::npos) << bad.to_string();
}

TEST(Camera, FitCameraSeesTheWholeModel) {
  auto m = testing::model_from_script("add box b at=(5, 5) size=(10, 2, 3)\n");
  ASSERT_TRUE(m);
  const Camera c = fit_camera(*m);
  const Eigen::Matrix4d vp = c.projection(4.0 / 3.0) * c.view();
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner =
        m->bounds.cast<double>().corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
    const Eigen::Vector4d clip = vp * corner.homogeneous();
    const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
    EXPECT_LE(ndc.cwiseAbs().maxCoeff(), 1.0) << corner.transpose();
  }
}

TEST(Camera, DefaultCameraIsTheStartView) {
  auto m = testing::model_from_script(
      "add box crate at=(0, 0) size=(1, 1, 1)\nnavigate view a at=(5, 0, 1) yaw=180\n"
      "navigate view b at=(0, 5, 1) yaw=-90\nnavigate start b\n");
  ASSERT_TRUE(m);
  EXPECT_TRUE(default_camera(*m).position().isApprox(gltf(0, 5, 1), 1e-6));
}

}  // namespace
}  // namespace storey::renderer
