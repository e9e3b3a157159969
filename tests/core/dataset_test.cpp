#include "storey/core/dataset.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "storey/core/file_io.hpp"

namespace storey {
namespace {

namespace fs = std::filesystem;

Dataset sample() {
  Dataset d;
  d.name = "sample";
  d.seed = 7;
  for (int i = 0; i < 3; ++i) {
    const double t = 0.1 * i;
    d.odometry.push_back({t, {0.1 * i, -0.2 * i, 0.01 * i}, 0.3, -0.1, 0.0});
    LaserScan s;
    s.timestamp = t;
    s.ranges = {1.0 + i, 2.5, 30.0};
    s.laser = {0.15 + 0.1 * i, -0.2 * i, 0.01 * i};
    s.odometry = d.odometry.back().pose;
    d.laser.push_back(s);
    d.imu.push_back({t, 0.01, -0.02 * i, 1.5, 0.1, -0.2, 9.81});
    d.truth.push_back({t, {0.1 * i, 0.2, -0.05, 0.001, 0.002, 0.5}, i == 2 ? "corridor" : "lab"});
  }
  d.stereo.push_back({0.0, "stereo/left_000000.png", "stereo/disparity_000000.png"});
  d.calibration.camera.fx = 410.5;
  d.calibration.camera.camera_to_robot = {0.15, 0.045, 1.0, 0.0, 0.4363323, 0.0};
  d.calibration.laser_to_robot = {0.15, 0, 0.3, 0, 0, 0};
  return d;
}

fs::path write_sample(const Dataset& d, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir / "stereo");
  fs::create_directories(dir / "truth");
  std::string why;
  EXPECT_TRUE(write_file_atomically(dir / "laser.clf", format_carmen_log(d), &why));
  EXPECT_TRUE(write_file_atomically(dir / "imu.csv", format_imu_csv(d), &why));
  EXPECT_TRUE(write_file_atomically(dir / "stereo/frames.csv", format_stereo_csv(d), &why));
  EXPECT_TRUE(
      write_file_atomically(dir / "calib.yaml", format_calibration_yaml(d.calibration), &why));
  EXPECT_TRUE(write_file_atomically(dir / "truth/poses.csv", format_truth_csv(d), &why));
  EXPECT_TRUE(write_file_atomically(dir / "dataset.yaml", format_dataset_yaml(d), &why));
  return dir;
}

TEST(Dataset, RoundTripsThroughTheReaders) {
  const Dataset d = sample();
  const fs::path dir = write_sample(d, "storey_dataset_roundtrip");
  DiagnosticList diagnostics;
  std::optional<Dataset> back = read_dataset(dir, diagnostics);
  ASSERT_TRUE(back) << diagnostics.to_string();
  EXPECT_EQ(back->name, "sample");
  EXPECT_EQ(back->seed, 7u);
  ASSERT_EQ(back->laser.size(), 3u);
  ASSERT_EQ(back->odometry.size(), 3u);
  ASSERT_EQ(back->imu.size(), 3u);
  ASSERT_EQ(back->truth.size(), 3u);
  ASSERT_EQ(back->stereo.size(), 1u);
  EXPECT_EQ(back->laser[2].ranges, d.laser[2].ranges);
  EXPECT_NEAR(back->laser[1].laser.x, d.laser[1].laser.x, 1e-6);
  EXPECT_NEAR(back->odometry[2].pose.theta, d.odometry[2].pose.theta, 1e-6);
  EXPECT_NEAR(back->imu[2].pitch, d.imu[2].pitch, 1e-6);
  EXPECT_EQ(back->truth[2].level, "corridor");
  EXPECT_NEAR(back->truth[1].pose.yaw, 0.5, 1e-6);
  EXPECT_NEAR(back->calibration.camera.fx, 410.5, 1e-9);
  EXPECT_NEAR(back->calibration.camera.camera_to_robot.pitch, 0.4363323, 1e-6);
  EXPECT_EQ(back->stereo[0].disparity, "stereo/disparity_000000.png");
  // The same data gives the same bytes.
  EXPECT_EQ(format_carmen_log(*back), format_carmen_log(d));
  EXPECT_EQ(format_imu_csv(*back), format_imu_csv(d));
}

TEST(Dataset, MalformedLinesAreReportedWithTheirNumbers) {
  const fs::path dir = fs::temp_directory_path() / "storey_dataset_bad";
  fs::create_directories(dir);
  std::string why;
  ASSERT_TRUE(write_file_atomically(
      dir / "bad.clf",
      "# comment\nPARAM robot_width 0.5\nODOM 0 0 0 0 0 0 1.0 host 1.0\nFLASER 3 1.0 2.0\n", &why));
  Dataset d;
  DiagnosticList diagnostics;
  EXPECT_FALSE(read_carmen_log(dir / "bad.clf", &d, diagnostics));
  EXPECT_NE(diagnostics.to_string().find("bad.clf:4:1: error: FLASER with 3 readings"),
            std::string::npos)
      << diagnostics.to_string();
  EXPECT_EQ(d.odometry.size(), 1u);
  DiagnosticList missing;
  EXPECT_FALSE(read_dataset(dir / "nothing", missing));
  EXPECT_NE(missing.to_string().find("dataset.yaml: error:"), std::string::npos);
}

}  // namespace
}  // namespace storey
