#include "storey/core/dataset.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "scratch_path.hpp"
#include "storey/core/angles.hpp"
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
  const fs::path dir = storey::scratch_path(name);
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

TEST(Dataset, MalformedLinesAreSkippedWithTheirNumbers) {
  const fs::path dir = storey::scratch_path("storey_dataset_bad");
  fs::create_directories(dir);
  std::string why;
  ASSERT_TRUE(write_file_atomically(
      dir / "bad.clf",
      "# comment\nPARAM robot_width 0.5 host 0\nODOM 0 0 0 0 0 0 1.0 host 1.0\n"
      "FLASER 3 1.0 2.0\n"
      "FLASER 3 1.0 nan -2 0 0 0 0 0 0 2.0 host 2.0\n"
      "FLASER 3 1.0 1.0 1.0 0 0 0 0 0 0 1.5 host 1.5\n"
      "NEFF 1 2 3\n",
      &why));
  Dataset d;
  DiagnosticList diagnostics;
  ASSERT_TRUE(read_carmen_log(dir / "bad.clf", &d, diagnostics)) << diagnostics.to_string();
  const std::string text = diagnostics.to_string();
  EXPECT_NE(text.find("bad.clf:4:1: warning: skipped: FLASER with 3 readings needs 14 fields"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("bad.clf:6:1: warning: timestamp 1.500 is earlier"), std::string::npos)
      << text;
  EXPECT_NE(text.find("2 readings were NaN or not positive"), std::string::npos) << text;
  ASSERT_EQ(d.laser.size(), 2u);
  EXPECT_EQ(d.laser[0].ranges, (std::vector<double>{1.0, 0.0, 0.0}));
  ASSERT_EQ(d.parameters.size(), 1u);
  EXPECT_EQ(d.parameters[0].first, "robot_width");
  EXPECT_EQ(d.odometry.size(), 1u);
  // A log without any scan is an error; so is a missing dataset.
  ASSERT_TRUE(write_file_atomically(dir / "empty.clf", "ODOM 0 0 0 0 0 0 1.0 host 1.0\n", &why));
  DiagnosticList empty;
  EXPECT_FALSE(read_carmen_log(dir / "empty.clf", &d, empty));
  EXPECT_NE(empty.to_string().find("empty.clf: error: no laser scans"), std::string::npos);
  DiagnosticList missing;
  EXPECT_FALSE(read_dataset(dir / "nothing", missing));
  EXPECT_NE(missing.to_string().find("dataset.yaml: error:"), std::string::npos);
}

TEST(Dataset, ReadsRobotLaserAndRawLaserMessages) {
  const fs::path dir = storey::scratch_path("storey_dataset_robotlaser");
  fs::create_directories(dir);
  std::string why;
  // ROBOTLASER1: type, start, fov, resolution, max range, accuracy, remission mode, 3 ranges,
  // 0 remissions, laser pose, robot pose, tv, rv, 3 safety values, timestamps.
  ASSERT_TRUE(write_file_atomically(
      dir / "r.clf",
      "ROBOTLASER1 0 -1.5708 3.1416 0.0175 81.9 0.01 0 3 1.5 1.6 1.7 0 0.1 0.2 0.3 0.0 0.2 0.3 "
      "0 0 0.5 0.5 0 12.5 host 12.5\n"
      "RAWLASER2 0 -0.5 1.0 0.5 30 0.01 0 3 2.0 2.0 2.0 2 10 20 13.0 host 13.0\n",
      &why));
  Dataset d;
  DiagnosticList diagnostics;
  ASSERT_TRUE(read_carmen_log(dir / "r.clf", &d, diagnostics)) << diagnostics.to_string();
  ASSERT_EQ(d.laser.size(), 2u);
  EXPECT_EQ(d.laser[0].sensor, "ROBOTLASER1");
  EXPECT_NEAR(d.laser[0].angle(2), -1.5708 + 2 * 0.0175, 1e-9);
  EXPECT_NEAR(d.laser[0].max_range, 81.9, 1e-9);
  EXPECT_NEAR(d.laser[0].laser.x, 0.1, 1e-9);
  EXPECT_NEAR(d.laser[0].odometry.theta, 0.3, 1e-9);
  EXPECT_NEAR(d.laser[0].timestamp, 12.5, 1e-9);
  EXPECT_EQ(d.laser[1].sensor, "RAWLASER2");
  EXPECT_FALSE(d.laser[1].has_pose);
  EXPECT_EQ(d.laser[1].remissions, (std::vector<double>{10, 20}));
}

// The shared CARMEN logs: the Intel lab (plain), ACES and Freiburg 079 (gzip).
// The diagnostics of reading the sample dataset with one file replaced by `text`, the
// directory's path left out.
std::string error_with(const std::string& file, const std::string& text) {
  const fs::path dir = write_sample(sample(), "storey_dataset_hostile");
  std::string why;
  EXPECT_TRUE(write_file_atomically(dir / file, text, &why));
  DiagnosticList d;
  EXPECT_FALSE(read_dataset(dir, d)) << file << ": " << text;
  std::string out = d.to_string();
  for (std::size_t at; (at = out.find(dir.string() + "/")) != std::string::npos;)
    out.erase(at, dir.string().size() + 1);
  return out;
}

std::string calibration_with(const std::string& line, const std::string& replacement) {
  std::string text = format_calibration_yaml(sample().calibration);
  const std::size_t at = text.find(line);
  EXPECT_NE(at, std::string::npos) << line;
  text.replace(at, line.size(), replacement);
  return error_with("calib.yaml", text);
}

TEST(Dataset, EveryCalibrationNumberIsRangeCheckedAtItsLine) {
  EXPECT_EQ(calibration_with("fx: 410.500000", "fx: -1"),
            "calib.yaml:5:7: error: camera.fx must be a number above 0 and at most 100000\n");
  EXPECT_EQ(calibration_with("fx: 410.500000", "fx: .nan"),
            "calib.yaml:5:7: error: camera.fx must be a number above 0 and at most 100000\n");
  EXPECT_EQ(calibration_with("baseline: 0.090000", "baseline: 0"),
            "calib.yaml:9:13: error: camera.baseline must be a number above 0 and at most 10\n");
  EXPECT_EQ(calibration_with("width: 640", "width: abc"),
            "calib.yaml:3:10: error: camera.width must be a number in 1 .. 100000\n");
  EXPECT_EQ(calibration_with("height: 480", "height: 480.5"),
            "calib.yaml:4:11: error: camera.height must be a whole number in 1 .. 100000\n");
  EXPECT_EQ(calibration_with("laser_max_range: 30.000000", "laser_max_range: .inf"),
            "calib.yaml:12:18: error: laser_max_range must be a number above 0 and at most "
            "10000\n");
  EXPECT_EQ(calibration_with("  fy: 400.000000\n", ""),
            "calib.yaml:3:3: error: camera.fy is missing\n");
  // Without the camera's pose, which is then 0 (found by fuzz_dataset: asking a missing key's
  // node whether it is a mapping threw YAML::InvalidNode out of the reader).
  std::string text = format_calibration_yaml(sample().calibration);
  text.replace(text.find("  camera_to_robot:"), 17, "  camera_to_robbot:");
  const fs::path file = storey::scratch_path("storey_calib_no_pose.yaml");
  std::string why;
  ASSERT_TRUE(write_file_atomically(file, text, &why));
  Calibration c;
  DiagnosticList d;
  EXPECT_TRUE(read_calibration_yaml(file, &c, d)) << d.to_string();
  EXPECT_EQ(c.camera.camera_to_robot.pitch, 0.0);
  EXPECT_EQ(c.camera.fx, 410.5);
  EXPECT_NE(calibration_with("roll: 0.000000", "roll: .nan")
                .find("camera.camera_to_robot.roll must be a number in -360 .. 360"),
            std::string::npos);
}

TEST(Dataset, TimestampsMustIncrease) {
  EXPECT_EQ(error_with("imu.csv",
                       "timestamp,roll_deg,pitch_deg,yaw_deg,ax,ay,az\n1,0,0,0,0,0,9.8\n"
                       "0.5,0,0,0,0,0,9.8\n"),
            "imu.csv:3:1: error: timestamps must increase: 0.5 is not after 1.000000 on the row "
            "before\n");
  EXPECT_EQ(error_with("imu.csv",
                       "timestamp,roll_deg,pitch_deg,yaw_deg,ax,ay,az\n2,0,0,0,0,0,9.8\n"
                       "2,0,0,0,0,0,9.8\n"),
            "imu.csv:3:1: error: timestamps must increase: 2 is not after 2.000000 on the row "
            "before\n");
  EXPECT_NE(error_with("truth/poses.csv",
                       "timestamp,x,y,z,roll_deg,pitch_deg,yaw_deg,level\n1,0,0,0,0,0,0,a\n"
                       "0,0,0,0,0,0,0,a\n")
                .find("truth/poses.csv:3:1: error: timestamps must increase"),
            std::string::npos);
  EXPECT_NE(
      error_with("stereo/frames.csv", "timestamp,left,disparity\n1,a.png,b.png\n0,a.png,b.png\n")
          .find("stereo/frames.csv:3:1: error: timestamps must increase"),
      std::string::npos);
}

TEST(Dataset, FilesOutsideTheDatasetAndBrokenManifestsAreErrors) {
  EXPECT_EQ(error_with("stereo/frames.csv", "timestamp,left,disparity\n0,../../etc/passwd,b.png\n"),
            "stereo/frames.csv:2:1: error: a frame's images must be files in the dataset "
            "directory (relative paths without '..')\n");
  EXPECT_EQ(error_with("dataset.yaml", "laser: /dev/zero\n"),
            "dataset.yaml:1:8: error: 'laser' must name a file in the dataset directory\n");
  EXPECT_EQ(error_with("dataset.yaml", "laser: [a, b]\n"),
            "dataset.yaml:1:8: error: 'laser' must be text\n");
  EXPECT_EQ(error_with("dataset.yaml", "simulated: 3\nlaser: laser.clf\n"),
            "dataset.yaml:1:12: error: 'simulated' must be {seed}\n");
  EXPECT_EQ(error_with("dataset.yaml", "just text"),
            "dataset.yaml:1:1: error: expected a dataset manifest: format, laser, imu, stereo, "
            "calibration\n");
}

TEST(Dataset, ReadsTheSharedCarmenLogs) {
  const fs::path data = STOREY_SHARED_DATA;
  if (!fs::exists(data / "carmen/intel-raw.clf"))
    GTEST_SKIP() << data << "/carmen is missing (../shared/data is needed)";
  struct Case {
    const char* file;
    std::size_t scans, odometry, parameters, readings;
  };
  for (const Case& c : {Case{"carmen/intel-raw.clf", 910, 0, 0, 180},
                        Case{"carmen/aces-corrected.log.gz", 440, 7814, 4, 180},
                        Case{"carmen/freiburg-079-corrected.log.gz", 4791, 9725, 187, 360}}) {
    SCOPED_TRACE(c.file);
    Dataset d;
    DiagnosticList diagnostics;
    ASSERT_TRUE(read_carmen_log(data / c.file, &d, diagnostics)) << diagnostics.to_string();
    EXPECT_EQ(d.laser.size(), c.scans);
    EXPECT_EQ(d.odometry.size(), c.odometry);
    EXPECT_EQ(d.parameters.size(), c.parameters);
    EXPECT_EQ(d.laser.front().ranges.size(), c.readings);
  }
  // The Intel log's four scans whose timestamps go back are reported, and kept.
  Dataset intel;
  DiagnosticList diagnostics;
  ASSERT_TRUE(read_carmen_log(data / "carmen/intel-raw.clf", &intel, diagnostics));
  std::size_t earlier = 0;
  for (const Diagnostic& m : diagnostics.items())
    if (m.message.find("is earlier than the line before") != std::string::npos) ++earlier;
  EXPECT_EQ(earlier, 4u);
}

// A FLASER line of `n` readings (all `range`) with the pose fields given.
std::string flaser(int n, const std::string& range = "1.0",
                   const std::string& tail = "0 0 0 0 0 0 1.0 host 1.0") {
  std::string line = "FLASER " + std::to_string(n);
  for (int i = 0; i < n; ++i) line += " " + range;
  return line + " " + tail + "\n";
}

TEST(CarmenLog, MoreReadingsThanDeclaredIsSkippedAtTheFirstExtraField) {
  // 3 readings declared, 4 given: the pose and time would be read one column off.
  const std::string log = flaser(3) + "FLASER 3 1.0 1.0 1.0 1.0 5 6 7 8 9 10 11 host 11\n";
  Dataset d;
  DiagnosticList diagnostics;
  ASSERT_TRUE(parse_carmen_log(log, "extra.clf", &d, diagnostics));
  ASSERT_EQ(d.laser.size(), 1u);
  const std::string text = diagnostics.to_string();
  // Field 15 (the first too many) starts at column 47.
  EXPECT_NE(text.find("extra.clf:2:47: warning: skipped: FLASER with 3 readings needs 14 fields, "
                      "not 15"),
            std::string::npos)
      << text;
  EXPECT_EQ(d.laser[0].line, 1u);
}

TEST(CarmenLog, InfIsNoReturnAndNanNoReading) {
  const std::string log = "FLASER 5 inf nan 1e400 -inf 2.5 0 0 0 0 0 0 1.0 host 1.0\n";
  Dataset d;
  DiagnosticList diagnostics;
  ASSERT_TRUE(parse_carmen_log(log, "inf.clf", &d, diagnostics)) << diagnostics.to_string();
  ASSERT_EQ(d.laser.size(), 1u);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(d.laser[0].ranges, (std::vector<double>{inf, 0.0, inf, 0.0, 2.5}));
  EXPECT_NE(diagnostics.to_string().find("2 readings were NaN or not positive"), std::string::npos)
      << diagnostics.to_string();
  EXPECT_EQ(diagnostics.to_string().find("needs"), std::string::npos) << diagnostics.to_string();
}

TEST(CarmenLog, FlaserAnglesFollowCarmensConvention) {
  // 180 or 181 readings are 1 degree apart from -90 degrees, 360 or 361 half a degree: the last
  // of 181 is at +90 degrees, the last of 180 at +89; other counts share 180 degrees.
  constexpr double kDegree = kPi / 180.0;
  for (const auto& [n, last_deg] :
       std::vector<std::pair<std::size_t, double>>{{180, 89.0},
                                                   {181, 90.0},
                                                   {360, 89.5},
                                                   {361, 90.0},
                                                   {90, 88.0},
                                                   {541, 180.0 * 540 / 541 - 90.0}}) {
    std::string log = fmt::format("FLASER {}", n);
    for (std::size_t i = 0; i < n; ++i) log += " 2.0";
    log += " 0 0 0 0 0 0 1.0 host 1.0\n";
    Dataset d;
    DiagnosticList diagnostics;
    ASSERT_TRUE(parse_carmen_log(log, "angles.clf", &d, diagnostics)) << diagnostics.to_string();
    ASSERT_EQ(d.laser.size(), 1u);
    EXPECT_NEAR(d.laser[0].angle(0), -90.0 * kDegree, 1e-12) << n;
    EXPECT_NEAR(d.laser[0].angle(n - 1), last_deg * kDegree, 1e-12) << n;
  }
  EXPECT_DOUBLE_EQ(carmen_angular_step(181), kDegree);
  EXPECT_DOUBLE_EQ(carmen_angular_step(361), 0.5 * kDegree);
  EXPECT_DOUBLE_EQ(carmen_angular_step(180), kPi / 180.0);  // the simulator's, as before
  // A scan that states its resolution keeps it.
  LaserScan stated;
  stated.ranges.assign(181, 1.0);
  stated.angular_resolution = 0.25 * kDegree;
  EXPECT_NEAR(stated.angle(180), (-90.0 + 45.0) * kDegree, 1e-12);
}

TEST(ScanClock, ClocksThatStandOrJumpBackAreNoClock) {
  const auto scans = [](const std::vector<double>& times) {
    std::vector<LaserScan> out(times.size());
    for (std::size_t i = 0; i < times.size(); ++i) out[i].timestamp = times[i];
    return out;
  };
  std::vector<double> steady;
  for (int i = 0; i < 100; ++i) steady.push_back(1000.0 + 0.2 * i);
  const ScanClock good = scan_clock(scans(steady));
  EXPECT_TRUE(good.usable) << good.problem;
  EXPECT_NEAR(good.seconds, 19.8, 1e-9);
  // A few small steps back are a clock's jitter.
  std::vector<double> jitter = steady;
  std::swap(jitter[10], jitter[11]);
  EXPECT_TRUE(scan_clock(scans(jitter)).usable);
  // All 0 (orebro's log).
  const ScanClock zeros = scan_clock(scans(std::vector<double>(100, 0.0)));
  EXPECT_FALSE(zeros.usable);
  EXPECT_NE(zeros.problem.find("99 of 99 scans have the timestamp of the scan before"),
            std::string::npos)
      << zeros.problem;
  // Printed to 6 digits: 1.23457e+09 for a minute, then 1.23458e+09.
  std::vector<double> coarse(100, 1.23457e9);
  for (int i = 60; i < 100; ++i) coarse[static_cast<std::size_t>(i)] = 1.23458e9;
  EXPECT_FALSE(scan_clock(scans(coarse)).usable);
  // A counter that wraps negative.
  std::vector<double> wrapped = steady;
  for (std::size_t i = 50; i < wrapped.size(); ++i) wrapped[i] = -2147483.0 + 0.2 * i;
  const ScanClock wrap = scan_clock(scans(wrapped));
  EXPECT_FALSE(wrap.usable);
  EXPECT_NE(wrap.problem.find("go back"), std::string::npos) << wrap.problem;
  EXPECT_NE(wrap.problem.find("at scan 51"), std::string::npos) << wrap.problem;
  // Back and forth, and not finite.
  std::vector<double> zigzag;
  for (int i = 0; i < 100; ++i) zigzag.push_back((i % 2 ? 0.5 : 0.0) + 0.01 * i);
  EXPECT_FALSE(scan_clock(scans(zigzag)).usable);
  std::vector<double> nan = steady;
  nan[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(scan_clock(scans(nan)).usable);
  EXPECT_FALSE(scan_clock(scans({5.0})).usable);
}

TEST(CarmenLog, AbsurdCountsAndNumbersAreSkippedWithTheirColumn) {
  const std::string log = "FLASER 1000000000000 1 2 3\nFLASER -5 1\nFLASER 1e400 1\n" +
                          flaser(2, "1.0", "0 0 x 0 0 0 1.0 host 1.0") +
                          "ROBOTLASER1 0 -1.5 3.1 1e300 30 0.01 0 2 1 1 0 0 0 0 0 0 0 0 0 0 0 0 1 "
                          "h 1\n" +
                          flaser(2);
  Dataset d;
  DiagnosticList diagnostics;
  ASSERT_TRUE(parse_carmen_log(log, "counts.clf", &d, diagnostics));
  EXPECT_EQ(d.laser.size(), 1u);
  const std::string text = diagnostics.to_string();
  for (const char* expected :
       {"counts.clf:1:8: warning: skipped: FLASER: the number of readings '1000000000000' is not a "
        "whole number from 0 to 100000",
        "counts.clf:2:8: warning: skipped: FLASER: the number of readings '-5'",
        "counts.clf:3:8: warning: skipped: FLASER: the number of readings '1e400'",
        "counts.clf:4:22: warning: skipped: FLASER: field 7 ('x')",
        "counts.clf:5:15: warning: skipped: ROBOTLASER1: start angle -1.5 or resolution 1e+300"})
    EXPECT_NE(text.find(expected), std::string::npos) << expected << "\n" << text;
}

TEST(CarmenLog, RobotLaserAndRawLaserNeedTheirFieldsExactly) {
  // ROBOTLASER1: 8 header fields, n readings, m remissions, 11 poses and velocities, 3 times.
  const std::string robot =
      "ROBOTLASER1 0 -1.5 3.1 0.01 30 0.01 0 2 1.0 2.0 0 0 0 0 0 0 0 0 0 0 0 0 7.0 h 7.0";
  const std::string raw = "RAWLASER1 0 -1.5 3.1 0.01 30 0.01 0 2 1.0 2.0 1 9 8.0 h 8.0";
  const std::string log = robot + "\n" + robot + " 5\n" + raw + "\n" + raw + " 5\n";
  Dataset d;
  DiagnosticList diagnostics;
  ASSERT_TRUE(parse_carmen_log(log, "robot.clf", &d, diagnostics));
  ASSERT_EQ(d.laser.size(), 2u);
  EXPECT_EQ(d.laser[0].timestamp, 7.0);
  EXPECT_EQ(d.laser[1].timestamp, 8.0);
  EXPECT_EQ(d.laser[1].remissions, std::vector<double>{9.0});
  const std::string text = diagnostics.to_string();
  EXPECT_NE(text.find("robot.clf:2:83: warning: skipped: ROBOTLASER1 with 2 readings and 0 "
                      "remissions needs 26 fields, not 27"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("robot.clf:4:61: warning: skipped: RAWLASER1 with 2 readings and 1 "
                      "remissions needs 16 fields, not 17"),
            std::string::npos)
      << text;
}

TEST(CarmenLog, EmptyLogsAndLogsOfOnlyOdometryAreErrors) {
  for (const std::string& log : {std::string(), std::string("# nothing\n\n"),
                                 std::string("ODOM 0 0 0 0 0 0 1.0 host 1.0\n")}) {
    Dataset d;
    DiagnosticList diagnostics;
    EXPECT_FALSE(parse_carmen_log(log, "none.clf", &d, diagnostics));
    EXPECT_NE(diagnostics.to_string().find("none.clf: error: no laser scans"), std::string::npos)
        << diagnostics.to_string();
  }
}

TEST(CarmenLog, BytesInMemoryReadAsTheFileDoesPlainOrGzip) {
  const fs::path dir = storey::scratch_path("storey_dataset_bytes");
  fs::create_directories(dir);
  const std::string log = flaser(3, "1.5") + "ODOM 1 2 0.5 0 0 0 2.0 host 2.0\n" +
                          flaser(3, "2.5", "1 2 0.5 1 2 0.5 2.0 host 2.0");
  std::string why;
  ASSERT_TRUE(write_file_atomically(dir / "a.clf", log, &why));
  Dataset from_file, from_bytes;
  DiagnosticList d1, d2;
  ASSERT_TRUE(read_carmen_log(dir / "a.clf", &from_file, d1));
  ASSERT_TRUE(parse_carmen_log(log, "a.clf", &from_bytes, d2));
  EXPECT_EQ(format_carmen_log(from_file), format_carmen_log(from_bytes));
  EXPECT_EQ(from_bytes.laser.size(), 2u);
  EXPECT_EQ(from_bytes.odometry.size(), 1u);
}

TEST(CarmenLog, ALineLongerThanTheLimitIsAnError) {
  CarmenLimits limits;
  limits.lines.max_line_bytes = 100;
  Dataset d;
  DiagnosticList diagnostics;
  EXPECT_FALSE(parse_carmen_log(flaser(3) + flaser(50), "long.clf", &d, diagnostics, limits));
  EXPECT_NE(diagnostics.to_string().find("long.clf:2:1: error: line longer than 100 bytes"),
            std::string::npos)
      << diagnostics.to_string();
  // A line of more fields than a scan of max_readings has is skipped before it is split.
  limits = CarmenLimits{};
  limits.max_readings = 10;
  DiagnosticList many;
  EXPECT_TRUE(parse_carmen_log(flaser(3) + flaser(60), "many.clf", &d, many, limits));
  EXPECT_NE(many.to_string().find("many.clf:2:1: warning: skipped: 71 fields, more than a message "
                                  "of at most 10 readings has"),
            std::string::npos)
      << many.to_string();
}

}  // namespace
}  // namespace storey
