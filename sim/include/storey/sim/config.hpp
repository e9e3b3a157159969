// Every setting of the simulated robot and its sensors, with the defaults of the papers'
// Pioneer 3 (a SICK laser, an XSens IMU, a Videre stereo head). Read from a YAML file whose
// keys are the names below (docs/dataset-format.md#simulator-settings); metres, seconds and
// degrees in the file.
#pragma once

#include <filesystem>
#include <string>

#include "storey/core/dataset.hpp"
#include "storey/core/diagnostic.hpp"
#include "storey/core/odometry_noise.hpp"

namespace storey::sim {

struct RobotOptions {
  double speed = 0.3;         // m/s, when the path gives none
  double turn_rate = 0.6;     // rad/s, at most
  double acceleration = 0.5;  // m/s^2, at most
  double track_length = 0.7;  // m: the robot rests on tracks of this length...
  double track_gauge = 0.38;  // m: ...this far apart
  double max_climb = 0.25;    // m: a higher step ahead is a wall
  double rate = 100.0;        // Hz, the internal simulation step
};

struct LaserOptions {
  double rate = 10.0;         // Hz
  int readings = 180;         // from -90 deg, spaced as CARMEN's (carmen_angular_step): 1 deg apart
  double max_range = 30.0;    // m: no return reads this
  double range_sigma = 0.01;  // m, Gaussian
  double dropout = 0.002;     // probability that a reading is lost (reads max_range)
};

// The odometry error model (storey/core/odometry_noise.hpp).
using OdometryOptions = OdometryNoise;

struct ImuOptions {
  double rate = 10.0;               // Hz
  double angle_sigma = 0.003;       // rad (about 0.2 deg)
  double angle_bias_sigma = 0.005;  // rad, a constant per run drawn from N(0, this)
  double yaw_drift = 0.0002;        // rad/s, the heading's drift
  double accel_sigma = 0.02;        // m/s^2
  double accel_bias_sigma = 0.01;   // m/s^2, a constant per run and axis
};

struct StereoOptions {
  double rate = 1.0;               // Hz
  double disparity_sigma = 0.1;    // pixels, Gaussian
  double min_disparity = 0.5;      // pixels; below: invalid (too far)
  double max_disparity = 96.0;     // pixels; above: invalid (too near)
  double texture_threshold = 3.0;  // mean grey gradient (levels per pixel) over a 9x9 window
                                   // below which stereo matching fails (a hole)
};

struct SimOptions {
  RobotOptions robot;
  LaserOptions laser;
  OdometryOptions odometry;
  ImuOptions imu;
  StereoOptions stereo;
  Calibration calibration = default_calibration();

  static Calibration default_calibration();
};

// Reads settings over the defaults; file:line errors for unknown keys and bad values.
bool read_sim_options(const std::filesystem::path& path, SimOptions* options,
                      DiagnosticList& diagnostics);
// The settings as YAML, every key present (read_sim_options reads it back).
std::string format_sim_options(const SimOptions& options);

}  // namespace storey::sim
