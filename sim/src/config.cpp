#include "storey/sim/config.hpp"

#include "storey/core/angles.hpp"
#include "storey/core/yaml_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>

namespace storey::sim {
namespace {

// One setting: its place in the file, a unit factor (file value x factor = internal value),
// and where it lives.
struct Key {
  const char* section;
  const char* name;
  double factor;
  std::function<double&(SimSettings&)> field;
  bool any_sign = false;  // positions and angles may be negative
};

const std::vector<Key>& keys() {
  static const std::vector<Key> list = {
      {"robot", "speed", 1.0, [](SimSettings& s) -> double& { return s.robot.speed; }},
      {"robot", "turn_rate_deg", kRadiansPerDegree,
       [](SimSettings& s) -> double& { return s.robot.turn_rate; }},
      {"robot", "acceleration", 1.0,
       [](SimSettings& s) -> double& { return s.robot.acceleration; }},
      {"robot", "track_length", 1.0,
       [](SimSettings& s) -> double& { return s.robot.track_length; }},
      {"robot", "track_gauge", 1.0, [](SimSettings& s) -> double& { return s.robot.track_gauge; }},
      {"robot", "max_climb", 1.0, [](SimSettings& s) -> double& { return s.robot.max_climb; }},
      {"robot", "rate", 1.0, [](SimSettings& s) -> double& { return s.robot.rate; }},
      {"laser", "rate", 1.0, [](SimSettings& s) -> double& { return s.laser.rate; }},
      {"laser", "max_range", 1.0, [](SimSettings& s) -> double& { return s.laser.max_range; }},
      {"laser", "range_sigma", 1.0, [](SimSettings& s) -> double& { return s.laser.range_sigma; }},
      {"laser", "dropout", 1.0, [](SimSettings& s) -> double& { return s.laser.dropout; }},
      {"odometry", "translation_sigma", 1.0,
       [](SimSettings& s) -> double& { return s.odometry.translation_sigma; }},
      {"odometry", "rotation_sigma", 1.0,
       [](SimSettings& s) -> double& { return s.odometry.rotation_sigma; }},
      {"odometry", "drift_per_metre_deg", kRadiansPerDegree,
       [](SimSettings& s) -> double& { return s.odometry.drift_per_metre; }},
      {"odometry", "scale", 1.0, [](SimSettings& s) -> double& { return s.odometry.scale; }},
      {"imu", "rate", 1.0, [](SimSettings& s) -> double& { return s.imu.rate; }},
      {"imu", "angle_sigma_deg", kRadiansPerDegree,
       [](SimSettings& s) -> double& { return s.imu.angle_sigma; }},
      {"imu", "angle_bias_sigma_deg", kRadiansPerDegree,
       [](SimSettings& s) -> double& { return s.imu.angle_bias_sigma; }},
      {"imu", "yaw_drift_deg", kRadiansPerDegree,
       [](SimSettings& s) -> double& { return s.imu.yaw_drift; }},
      {"imu", "accel_sigma", 1.0, [](SimSettings& s) -> double& { return s.imu.accel_sigma; }},
      {"imu", "accel_bias_sigma", 1.0,
       [](SimSettings& s) -> double& { return s.imu.accel_bias_sigma; }},
      {"stereo", "rate", 1.0, [](SimSettings& s) -> double& { return s.stereo.rate; }},
      {"stereo", "disparity_sigma", 1.0,
       [](SimSettings& s) -> double& { return s.stereo.disparity_sigma; }},
      {"stereo", "min_disparity", 1.0,
       [](SimSettings& s) -> double& { return s.stereo.min_disparity; }},
      {"stereo", "max_disparity", 1.0,
       [](SimSettings& s) -> double& { return s.stereo.max_disparity; }},
      {"stereo", "texture_threshold", 1.0,
       [](SimSettings& s) -> double& { return s.stereo.texture_threshold; }},
      // The camera (its image size is camera.width and camera.height) and the sensor mounts.
      {"camera", "fx", 1.0, [](SimSettings& s) -> double& { return s.calibration.camera.fx; }},
      {"camera", "fy", 1.0, [](SimSettings& s) -> double& { return s.calibration.camera.fy; }},
      {"camera", "cx", 1.0, [](SimSettings& s) -> double& { return s.calibration.camera.cx; }},
      {"camera", "cy", 1.0, [](SimSettings& s) -> double& { return s.calibration.camera.cy; }},
      {"camera", "baseline", 1.0,
       [](SimSettings& s) -> double& { return s.calibration.camera.baseline; }},
      {"camera", "mount_x", 1.0,
       [](SimSettings& s) -> double& { return s.calibration.camera.camera_to_robot.x; }, true},
      {"camera", "mount_y", 1.0,
       [](SimSettings& s) -> double& { return s.calibration.camera.camera_to_robot.y; }, true},
      {"camera", "mount_z", 1.0,
       [](SimSettings& s) -> double& { return s.calibration.camera.camera_to_robot.z; }, true},
      {"camera", "mount_roll_deg", kRadiansPerDegree,
       [](SimSettings& s) -> double& { return s.calibration.camera.camera_to_robot.roll; }, true},
      {"camera", "mount_pitch_deg", kRadiansPerDegree,
       [](SimSettings& s) -> double& { return s.calibration.camera.camera_to_robot.pitch; }, true},
      {"camera", "mount_yaw_deg", kRadiansPerDegree,
       [](SimSettings& s) -> double& { return s.calibration.camera.camera_to_robot.yaw; }, true},
      {"laser_mount", "x", 1.0,
       [](SimSettings& s) -> double& { return s.calibration.laser_to_robot.x; }, true},
      {"laser_mount", "y", 1.0,
       [](SimSettings& s) -> double& { return s.calibration.laser_to_robot.y; }, true},
      {"laser_mount", "z", 1.0,
       [](SimSettings& s) -> double& { return s.calibration.laser_to_robot.z; }, true},
      {"laser_mount", "yaw_deg", kRadiansPerDegree,
       [](SimSettings& s) -> double& { return s.calibration.laser_to_robot.yaw; }, true},
  };
  return list;
}

}  // namespace

Calibration SimSettings::default_calibration() {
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

bool read_sim_settings(const std::filesystem::path& path, SimSettings* s,
                       DiagnosticList& diagnostics) {
  const std::string file = path.string();
  const std::optional<YAML::Node> loaded =
      detail::load_yaml(path, diagnostics, "cannot open: No such file or directory");
  if (!loaded) return false;
  const YAML::Node& root = *loaded;
  if (!root.IsMap() && !root.IsNull()) {
    diagnostics.error({file, 1, 1}, "expected sections robot, laser, odometry, imu, stereo");
    return false;
  }
  bool ok = true;
  for (const auto& section : root) {
    const std::string name = section.first.as<std::string>();
    const auto at = [&](const YAML::Node& n) {
      return SourceLocation{file, static_cast<std::uint32_t>(n.Mark().line + 1),
                            static_cast<std::uint32_t>(n.Mark().column + 1)};
    };
    if (!section.second.IsMap()) {
      diagnostics.error(at(section.first), fmt::format("'{}' must be a section", name));
      ok = false;
      continue;
    }
    for (const auto& entry : section.second) {
      const std::string key = entry.first.as<std::string>();
      const Key* found = nullptr;
      for (const Key& k : keys())
        if (name == k.section && key == k.name) found = &k;
      // The whole numbers: laser.readings, camera.width and camera.height.
      int* whole = name == "laser" && key == "readings"  ? &s->laser.readings
                   : name == "camera" && key == "width"  ? &s->calibration.camera.width
                   : name == "camera" && key == "height" ? &s->calibration.camera.height
                                                         : nullptr;
      if (whole != nullptr) {
        const int limit = key == "readings" ? 3600 : 8192;
        int v = 0;
        try {
          v = entry.second.as<int>();
        } catch (const YAML::Exception&) {
          v = 0;
        }
        if (v < 1 || v > limit) {
          diagnostics.error(at(entry.second), fmt::format("'{}.{}' must be a whole number in 1..{}",
                                                          name, key, limit));
          ok = false;
          continue;
        }
        *whole = v;
        continue;
      }
      if (found == nullptr) {
        diagnostics.error(at(entry.first), fmt::format("unknown setting '{}.{}'", name, key));
        ok = false;
        continue;
      }
      double v = 0;
      try {
        v = entry.second.as<double>();
      } catch (const YAML::Exception&) {
        diagnostics.error(at(entry.second), fmt::format("'{}.{}' must be a number", name, key));
        ok = false;
        continue;
      }
      if (!std::isfinite(v) || (!found->any_sign && !(v >= 0.0)) ||
          (std::string(key) == "rate" && v <= 0.0)) {
        diagnostics.error(at(entry.second),
                          fmt::format("'{}.{}' must be {}", name, key,
                                      std::string(key) == "rate" ? "positive" : "0 or more"));
        ok = false;
        continue;
      }
      found->field(*s) = v * found->factor;
    }
  }
  for (const auto& [value, what] :
       {std::pair{s->robot.speed, "robot.speed"}, std::pair{s->calibration.camera.fx, "camera.fx"},
        std::pair{s->calibration.camera.fy, "camera.fy"},
        std::pair{s->calibration.camera.baseline, "camera.baseline"}})
    if (!(value > 0)) {
      diagnostics.error({file, 0, 0}, fmt::format("{} must be positive", what));
      ok = false;
    }
  return ok;
}

std::string format_sim_settings(const SimSettings& settings) {
  SimSettings s = settings;
  std::string out = "# storey simulate settings (metres, seconds, degrees)\n";
  std::string section;
  for (const Key& k : keys()) {
    if (section != k.section) {
      section = k.section;
      out += section + ":\n";
      if (section == "laser") out += fmt::format("  readings: {}\n", s.laser.readings);
      if (section == "camera")
        out += fmt::format("  width: {}\n  height: {}\n", s.calibration.camera.width,
                           s.calibration.camera.height);
    }
    out += fmt::format("  {}: {}\n", k.name, detail::yaml_number(k.field(s) / k.factor));
  }
  return out;
}

}  // namespace storey::sim
