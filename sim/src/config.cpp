#include "storey/sim/config.hpp"

#include "storey/core/angles.hpp"
#include "storey/core/settings_table.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>

namespace storey::sim {
namespace {

using detail::kNoLimit;

// Every setting: its place in the file, its unit factor (file value x factor = the value in the
// code), its range and where it lives. The ranges are what a robot could be (a speed of 1 cm/s
// to 10 m/s, a simulation step of 1 to 100 ms, a stereo frame at most 30 times a second): a
// setting outside them made the simulator abort in Embree, hang or run out of memory. No comments:
// the file documents itself by its names (docs/dataset-format.md).
const std::vector<detail::SettingKey<SimOptions>>& keys() {
  static const std::vector<detail::SettingKey<SimOptions>> list = {
      {"robot", "speed", 1.0, 0.01, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.robot.speed}; }, ""},
      {"robot", "turn_rate_deg", kRadiansPerDegree, 1, 1000,
       [](SimOptions& s) { return detail::SettingRef{&s.robot.turn_rate}; }, ""},
      {"robot", "acceleration", 1.0, 0.01, 100,
       [](SimOptions& s) { return detail::SettingRef{&s.robot.acceleration}; }, ""},
      {"robot", "track_length", 1.0, 0.05, 5,
       [](SimOptions& s) { return detail::SettingRef{&s.robot.track_length}; }, ""},
      {"robot", "track_gauge", 1.0, 0.05, 5,
       [](SimOptions& s) { return detail::SettingRef{&s.robot.track_gauge}; }, ""},
      {"robot", "max_climb", 1.0, 0, 2,
       [](SimOptions& s) { return detail::SettingRef{&s.robot.max_climb}; }, ""},
      {"robot", "rate", 1.0, 10, 1000,
       [](SimOptions& s) { return detail::SettingRef{&s.robot.rate}; }, ""},
      {"laser", "readings", 1, 1, 3600,
       [](SimOptions& s) {
         return detail::SettingRef{nullptr, &s.laser.readings};
       },
       ""},
      {"laser", "rate", 1.0, 0.1, 100,
       [](SimOptions& s) { return detail::SettingRef{&s.laser.rate}; }, ""},
      {"laser", "max_range", 1.0, 0.5, 200,
       [](SimOptions& s) { return detail::SettingRef{&s.laser.max_range}; }, ""},
      {"laser", "range_sigma", 1.0, 0, 1,
       [](SimOptions& s) { return detail::SettingRef{&s.laser.range_sigma}; }, ""},
      {"laser", "dropout", 1.0, 0, 1,
       [](SimOptions& s) { return detail::SettingRef{&s.laser.dropout}; }, ""},
      {"odometry", "translation_sigma", 1.0, 0, 1,
       [](SimOptions& s) { return detail::SettingRef{&s.odometry.translation_sigma}; }, ""},
      {"odometry", "rotation_sigma", 1.0, 0, 1,
       [](SimOptions& s) { return detail::SettingRef{&s.odometry.rotation_sigma}; }, ""},
      {"odometry", "drift_per_metre_deg", kRadiansPerDegree, -10, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.odometry.drift_per_metre}; }, ""},
      {"odometry", "scale", 1.0, 0.5, 2,
       [](SimOptions& s) { return detail::SettingRef{&s.odometry.scale}; }, ""},
      {"imu", "rate", 1.0, 1, 1000, [](SimOptions& s) { return detail::SettingRef{&s.imu.rate}; },
       ""},
      {"imu", "angle_sigma_deg", kRadiansPerDegree, 0, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.imu.angle_sigma}; }, ""},
      {"imu", "angle_bias_sigma_deg", kRadiansPerDegree, 0, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.imu.angle_bias_sigma}; }, ""},
      {"imu", "yaw_drift_deg", kRadiansPerDegree, 0, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.imu.yaw_drift}; }, ""},
      {"imu", "accel_sigma", 1.0, 0, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.imu.accel_sigma}; }, ""},
      {"imu", "accel_bias_sigma", 1.0, 0, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.imu.accel_bias_sigma}; }, ""},
      {"stereo", "rate", 1.0, 0.01, 30,
       [](SimOptions& s) { return detail::SettingRef{&s.stereo.rate}; }, ""},
      {"stereo", "disparity_sigma", 1.0, 0, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.stereo.disparity_sigma}; }, ""},
      {"stereo", "min_disparity", 1.0, 0, 1024,
       [](SimOptions& s) { return detail::SettingRef{&s.stereo.min_disparity}; }, ""},
      {"stereo", "max_disparity", 1.0, 1, 1024,
       [](SimOptions& s) { return detail::SettingRef{&s.stereo.max_disparity}; }, ""},
      {"stereo", "texture_threshold", 1.0, 0, 255,
       [](SimOptions& s) { return detail::SettingRef{&s.stereo.texture_threshold}; }, ""},
      {"camera", "width", 1, 1, 8192,
       [](SimOptions& s) {
         return detail::SettingRef{nullptr, &s.calibration.camera.width};
       },
       ""},
      {"camera", "height", 1, 1, 8192,
       [](SimOptions& s) {
         return detail::SettingRef{nullptr, &s.calibration.camera.height};
       },
       ""},
      {"camera", "fx", 1.0, 1, 100000,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.fx}; }, ""},
      {"camera", "fy", 1.0, 1, 100000,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.fy}; }, ""},
      {"camera", "cx", 1.0, 0, 8192,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.cx}; }, ""},
      {"camera", "cy", 1.0, 0, 8192,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.cy}; }, ""},
      {"camera", "baseline", 1.0, 0.001, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.baseline}; }, ""},
      {"camera", "mount_x", 1.0, -10, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.camera_to_robot.x}; },
       ""},
      {"camera", "mount_y", 1.0, -10, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.camera_to_robot.y}; },
       ""},
      {"camera", "mount_z", 1.0, -10, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.camera_to_robot.z}; },
       ""},
      {"camera", "mount_roll_deg", kRadiansPerDegree, -180, 180,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.camera_to_robot.roll}; },
       ""},
      {"camera", "mount_pitch_deg", kRadiansPerDegree, -90, 90,
       [](SimOptions& s) {
         return detail::SettingRef{&s.calibration.camera.camera_to_robot.pitch};
       },
       ""},
      {"camera", "mount_yaw_deg", kRadiansPerDegree, -180, 180,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.camera.camera_to_robot.yaw}; },
       ""},
      {"laser_mount", "x", 1.0, -10, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.laser_to_robot.x}; }, ""},
      {"laser_mount", "y", 1.0, -10, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.laser_to_robot.y}; }, ""},
      {"laser_mount", "z", 1.0, -10, 10,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.laser_to_robot.z}; }, ""},
      {"laser_mount", "yaw_deg", kRadiansPerDegree, -180, 180,
       [](SimOptions& s) { return detail::SettingRef{&s.calibration.laser_to_robot.yaw}; }, ""},
  };
  return list;
}

}  // namespace

Calibration SimOptions::default_calibration() {
  Calibration c;
  c.camera.width = 640;
  c.camera.height = 480;
  c.camera.fx = c.camera.fy = 400.0;
  c.camera.cx = 319.5;
  c.camera.cy = 239.5;
  c.camera.baseline = 0.09;
  c.camera.camera_to_robot = {0.15, 0.045, 1.0, 0.0, 25.0 * kRadiansPerDegree, 0.0};
  c.laser_to_robot = {0.15, 0.0, 0.3, 0.0, 0.0, 0.0};
  c.laser_max_range = 30.0;
  return c;
}

bool read_sim_options(const std::filesystem::path& path, SimOptions* s,
                      DiagnosticList& diagnostics) {
  bool ok = detail::read_settings(path, keys(), s, diagnostics);
  // Settings that bound one another.
  const auto must = [&](bool holds, const std::string& what) {
    if (holds) return;
    diagnostics.error({path.string(), 0, 0}, what);
    ok = false;
  };
  must(s->stereo.min_disparity < s->stereo.max_disparity,
       "stereo.min_disparity must be below stereo.max_disparity");
  must(s->laser.rate <= s->robot.rate && s->imu.rate <= s->robot.rate &&
           s->stereo.rate <= s->robot.rate,
       "laser.rate, imu.rate and stereo.rate must be at most robot.rate (the simulation step)");
  must(s->calibration.camera.cx < s->calibration.camera.width &&
           s->calibration.camera.cy < s->calibration.camera.height,
       "camera.cx and camera.cy must lie inside the image (camera.width, camera.height)");
  return ok;
}

std::string format_sim_options(const SimOptions& options) {
  return detail::format_settings(keys(), options,
                                 "# storey simulate settings (metres, seconds, degrees)\n");
}

}  // namespace storey::sim
