// The dataset format (docs/dataset-format.md): what a robot run records, as files that other
// tools read. Laser and odometry are CARMEN log lines (FLASER, ODOM), the IMU a CSV file, the
// stereo camera PNG pairs with a CSV of timestamps, and the calibration and the manifest YAML.
// Writers give the same bytes for the same data; readers report file:line errors.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/core/file_io.hpp"

namespace storey {

// A planar pose: x, y in metres, theta in radians.
struct Pose2 {
  double x = 0.0, y = 0.0, theta = 0.0;
};

// A 6-DOF pose: position in metres, roll, pitch, yaw in radians (z-y-x order, REP-103).
struct Pose3 {
  double x = 0.0, y = 0.0, z = 0.0, roll = 0.0, pitch = 0.0, yaw = 0.0;
};

// The angle between the readings of a scan that states none (FLASER, RLASER), after CARMEN's
// convention (and GMapping's reader): 1 degree for 180 or 181 readings, 0.5 degree for 360 or
// 361, and pi / n otherwise. That is pi over carmen_readings_per_half_turn: 180 for 181
// readings (the 181st is at +90 degrees), 360 for 361, n otherwise.
std::size_t carmen_readings_per_half_turn(std::size_t readings);
double carmen_angular_step(std::size_t readings);

// A laser scan from a CARMEN log: FLASER and RLASER (n ranges from -90 degrees, as
// carmen_angular_step spaces them), ROBOTLASER1 and RAWLASER1..4 (which state their angles and
// maximum range). Ranges are in metres; "inf" (or a number beyond a double's range) is no return,
// kept as +inf; NaN and readings that are not positive are kept as 0 (invalid).
struct LaserScan {
  std::string sensor = "FLASER";  // the message: FLASER, RLASER, ROBOTLASER1, RAWLASER1..4
  double timestamp = 0.0;
  std::vector<double> ranges;                // m
  std::vector<double> remissions;            // ROBOTLASER1 and RAWLASER only
  double start_angle = -1.5707963267948966;  // rad, reading 0, in the laser's frame
  double angular_resolution = 0.0;           // rad between readings; 0: carmen_angular_step
  double max_range = 0.0;                    // m, 0: not stated (FLASER, RLASER)
  bool has_pose = true;                      // RAWLASER messages carry no pose
  Pose2 laser;                               // laser pose in the odometry frame
  Pose2 odometry;                            // robot pose by odometry
  std::uint32_t line = 0;                    // the log's line it was read from (0: not read)

  double angle(std::size_t i) const {
    const double step =
        angular_resolution > 0.0 ? angular_resolution : carmen_angular_step(ranges.size());
    return start_angle + step * static_cast<double>(i);
  }
};

// CARMEN ODOM: the robot's pose by odometry, with translational and rotational velocity.
struct OdometryReading {
  double timestamp = 0.0;
  Pose2 pose;
  double tv = 0.0, rv = 0.0, accel = 0.0;  // m/s, rad/s, m/s^2
};

// imu.csv: orientation (rad) and the accelerometer's specific force in the robot frame (m/s^2).
struct ImuReading {
  double timestamp = 0.0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  double ax = 0.0, ay = 0.0, az = 0.0;
};

// stereo/frames.csv: one stereo frame, the left colour image and its disparity (16-bit PNG of
// disparity x 256, 0 invalid), paths relative to the dataset directory.
struct StereoFrame {
  double timestamp = 0.0;
  std::string left, disparity;
};

struct CameraCalibration {
  int width = 640, height = 480;
  double fx = 400.0, fy = 400.0, cx = 319.5, cy = 239.5;  // pixels
  double baseline = 0.09;                                 // m
  Pose3 camera_to_robot;  // the left camera in the robot frame (x forward, z up); the camera
                          // looks along its x axis, pitched by the pose's pitch (REP-103)
};

struct Calibration {
  CameraCalibration camera;
  Pose3 laser_to_robot;           // the laser in the robot frame
  double laser_max_range = 30.0;  // m; readings at max range mean no return
};

// A recording's truth (simulated sets): 6-DOF poses and the level at every sensor time.
struct TruthSample {
  double timestamp = 0.0;
  Pose3 pose;
  std::string level;
};

struct Dataset {
  std::string name;        // free text
  std::string laser_file;  // the CARMEN log read (its path), for diagnostics at its lines
  std::vector<LaserScan> laser;
  std::vector<OdometryReading> odometry;
  std::vector<ImuReading> imu;
  std::vector<StereoFrame> stereo;
  Calibration calibration;
  std::vector<TruthSample> truth;                               // empty for a real recording
  std::vector<std::pair<std::string, std::string>> parameters;  // CARMEN PARAM lines
  unsigned long long seed = 0;  // simulated sets: the seed they were made with
};

// Whether the scans' timestamps are a clock that durations and rates can be read from. They
// are not when one is not finite, when the clock stands (the scans share a few values: all 0,
// or printed with too few digits), when it jumps back by more than max_jitter seconds (a
// counter that wrapped negative) or forth by more than a day, or when more than 1 in 20 steps
// go back (a clock's jitter is a few).
struct ScanClock {
  bool usable = false;
  std::string problem;        // why not, in words, for a warning ("" when usable)
  double seconds = 0.0;       // from the first scan to the last, when usable
  std::size_t backwards = 0;  // steps back, all of them where the clock is usable (its jitter)
};
ScanClock scan_clock(const std::vector<LaserScan>& scans, double max_jitter = 10.0);
// The same for timestamps of anything (poses of a trajectory).
ScanClock timestamp_clock(const std::vector<double>& timestamps, double max_jitter = 10.0);

// Text of the files. Numbers are printed with fixed precision so that the same data gives the
// same bytes.
std::string format_carmen_log(const Dataset& dataset);  // laser.clf
std::string format_imu_csv(const Dataset& dataset);     // imu.csv
std::string format_stereo_csv(const Dataset& dataset);  // stereo/frames.csv
std::string format_calibration_yaml(const Calibration& calibration);
std::string format_truth_csv(const Dataset& dataset);  // truth/poses.csv
std::string format_dataset_yaml(const Dataset& dataset);

// What a CARMEN log may hold (docs/dataset-format.md, "Limits on input").
struct CarmenLimits {
  LineLimits lines;                   // longest line, largest text (plain or decompressed)
  std::size_t max_readings = 100000;  // readings (and remissions) of one scan at most
};

// Readers. Each returns false with file:line diagnostics.
// read_carmen_log reads plain or gzip-compressed logs (by content): FLASER, RLASER, ROBOTLASER1,
// RAWLASER1..4, ODOM and PARAM. It skips other messages; a malformed line (a field count other
// than its message's, a field that is not a number, more readings than limits.max_readings) is
// skipped with a warning that gives its line and column, as are timestamps that go backwards
// and ranges that are NaN or not positive (kept as 0). It fails on a file it cannot read, a line
// longer than limits.lines.max_line_bytes, and a log with no laser scans.
bool read_carmen_log(const std::filesystem::path& path, Dataset* dataset,
                     DiagnosticList& diagnostics, const CarmenLimits& limits = {});
// The same on a log's bytes in memory (plain or gzip), `name` in the diagnostics.
bool parse_carmen_log(std::string_view bytes, const std::string& name, Dataset* dataset,
                      DiagnosticList& diagnostics, const CarmenLimits& limits = {});
bool read_imu_csv(const std::filesystem::path& path, Dataset* dataset, DiagnosticList& diagnostics);
bool read_stereo_csv(const std::filesystem::path& path, Dataset* dataset,
                     DiagnosticList& diagnostics);
bool read_calibration_yaml(const std::filesystem::path& path, Calibration* calibration,
                           DiagnosticList& diagnostics);
bool read_truth_csv(const std::filesystem::path& path, Dataset* dataset,
                    DiagnosticList& diagnostics);

// A whole dataset directory: dataset.yaml says which files are there.
std::optional<Dataset> read_dataset(const std::filesystem::path& directory,
                                    DiagnosticList& diagnostics, const CarmenLimits& limits = {});

// The files of a dataset directory that read_dataset reads (its manifest, the files the manifest
// names, the stereo frames' images): a command writes over none of them.
std::vector<std::filesystem::path> dataset_input_files(const std::filesystem::path& directory,
                                                       const Dataset& dataset);

}  // namespace storey
