#include "storey/sim/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "scratch_path.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"

namespace storey::sim {
namespace {

namespace fs = std::filesystem;

TEST(SimOptions, ReadBackWhatIsPrintedAndRejectUnknownKeys) {
  SimOptions s;
  s.laser.range_sigma = 0.03;
  s.imu.yaw_drift = 0.001;
  const fs::path dir = storey::scratch_path("storey_sim_settings");
  fs::create_directories(dir);
  std::string why;
  ASSERT_TRUE(write_file_atomically(dir / "s.yaml", format_sim_options(s), &why));
  SimOptions back;
  DiagnosticList d;
  ASSERT_TRUE(read_sim_options(dir / "s.yaml", &back, d)) << d.to_string();
  EXPECT_NEAR(back.laser.range_sigma, 0.03, 1e-9);
  EXPECT_NEAR(back.imu.yaw_drift, 0.001, 1e-6);
  EXPECT_EQ(format_sim_options(back), format_sim_options(s));
  // The camera and the laser mounts are settings too.
  ASSERT_TRUE(write_file_atomically(
      dir / "mounts.yaml",
      "camera:\n  width: 320\n  mount_pitch_deg: 40\n  mount_y: -0.045\nlaser_mount:\n  z: 0.5\n",
      &why));
  SimOptions mounts;
  DiagnosticList m;
  ASSERT_TRUE(read_sim_options(dir / "mounts.yaml", &mounts, m)) << m.to_string();
  EXPECT_EQ(mounts.calibration.camera.width, 320);
  EXPECT_NEAR(mounts.calibration.camera.camera_to_robot.pitch, 40 * kRadiansPerDegree, 1e-9);
  EXPECT_NEAR(mounts.calibration.camera.camera_to_robot.y, -0.045, 1e-9);
  EXPECT_NEAR(mounts.calibration.laser_to_robot.z, 0.5, 1e-9);
  ASSERT_TRUE(write_file_atomically(dir / "fx.yaml", "camera:\n  baseline: 0\n", &why));
  DiagnosticList fx;
  EXPECT_FALSE(read_sim_options(dir / "fx.yaml", &mounts, fx));
  EXPECT_NE(fx.to_string().find("fx.yaml:2:13: error: 'camera.baseline' must be a number in 0.001 "
                                ".. 10"),
            std::string::npos)
      << fx.to_string();
  ASSERT_TRUE(write_file_atomically(dir / "bad.yaml", "laser:\n  rnage_sigma: 0.1\n", &why));
  DiagnosticList bad;
  EXPECT_FALSE(read_sim_options(dir / "bad.yaml", &back, bad));
  EXPECT_NE(bad.to_string().find("bad.yaml:2:3: error: unknown setting 'laser.rnage_sigma'"),
            std::string::npos)
      << bad.to_string();
}

TEST(SimOptions, RatesArePositiveCountsWholeAndMountsOfAnySign) {
  const fs::path dir = storey::scratch_path("storey_sim_settings");
  fs::create_directories(dir);
  std::string why;
  ASSERT_TRUE(write_file_atomically(dir / "ranges.yaml",
                                    "laser:\n  readings: 4000\n  rate: 0\nimu:\n  accel_sigma: -1\n"
                                    "laser_mount:\n  yaw_deg: -90\n  x: nope\n",
                                    &why));
  SimOptions s;
  DiagnosticList d;
  EXPECT_FALSE(read_sim_options(dir / "ranges.yaml", &s, d));
  const std::string text = d.to_string();
  EXPECT_NE(text.find("ranges.yaml:2:13: error: 'laser.readings' must be a whole number in 1 .. "
                      "3600"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("ranges.yaml:3:9: error: 'laser.rate' must be a number in 0.1 .. 100"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("ranges.yaml:5:16: error: 'imu.accel_sigma' must be a number in 0 .. 10"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("ranges.yaml:8:6: error: 'laser_mount.x' must be a number in -10 .. 10\n"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("laser_mount.yaw_deg"), std::string::npos) << text;  // -90 is a mount's
  EXPECT_NEAR(s.calibration.laser_to_robot.yaw, -90 * kRadiansPerDegree, 1e-12);
}

TEST(SimOptions, SettingsThatHungOrAbortedTheSimulatorAreErrors) {
  const fs::path dir = storey::scratch_path("storey_sim_hostile_settings");
  fs::create_directories(dir);
  struct Case {
    std::string yaml, expected;
  };
  const std::vector<Case> cases = {
      {"robot:\n  rate: 1e-300\n",
       "s.yaml:2:9: error: 'robot.rate' must be a number in 10 .. 1000"},
      {"robot:\n  rate: 1e12\n", "'robot.rate' must be a number in 10 .. 1000"},
      {"stereo:\n  rate: 1e6\n", "'stereo.rate' must be a number in 0.01 .. 30"},
      {"robot:\n  turn_rate_deg: 0\n", "'robot.turn_rate_deg' must be a number in 1 .. 1000"},
      {"robot:\n  speed: .nan\n", "'robot.speed' must be a number in 0.01 .. 10"},
      {"camera:\n  fx: -1\n", "'camera.fx' must be a number in 1 .. 100000"},
      {"camera:\n  width: abc\n", "'camera.width' must be a whole number in 1 .. 8192"},
      {"stereo:\n  min_disparity: 100\n",
       "stereo.min_disparity must be below stereo.max_disparity"},
      {"laser:\n  rate: 50\nrobot:\n  rate: 20\n", "must be at most robot.rate"},
      {"camera:\n  width: 100\n", "camera.cx and camera.cy must lie inside the image"},
  };
  for (const Case& c : cases) {
    std::string why;
    ASSERT_TRUE(write_file_atomically(dir / "s.yaml", c.yaml, &why)) << why;
    SimOptions s;
    DiagnosticList d;
    EXPECT_FALSE(read_sim_options(dir / "s.yaml", &s, d)) << c.yaml;
    EXPECT_NE(d.to_string().find(c.expected), std::string::npos) << c.yaml << d.to_string();
  }
}

}  // namespace
}  // namespace storey::sim
