// The simulator: a robot drives a world (a scene script) along one of its paths and records
// what its sensors would (docs/dataset-format.md): the laser by ray casting, odometry with
// drift, the IMU with noise and bias, and the stereo camera through the renderer. The robot's
// z, pitch and roll follow the ground under its tracks. Everything random is seeded.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "storey/core/diagnostic.hpp"
#include "storey/renderer/egl_context.hpp"
#include "storey/sim/config.hpp"

namespace storey::sim {

struct SimulateRequest {
  std::filesystem::path world;   // a scene script
  std::string path;              // a `navigate path` of the world: points, or a trajectory file
  std::filesystem::path output;  // the dataset directory (written whole, then renamed)
  unsigned long long seed = 1;
  SimOptions options;
  bool stereo = true;  // false: no camera (no EGL needed)
  renderer::EglOptions egl;
  std::function<void(double)> progress;  // fraction of the path driven
};

struct SimulateReport {
  double simulated_seconds = 0.0;
  double wall_seconds = 0.0;
  std::size_t laser_scans = 0, imu_readings = 0, stereo_frames = 0;
  std::uintmax_t bytes = 0;  // the dataset on disk
  double path_length = 0.0;  // m driven
};

bool simulate(const SimulateRequest& request, SimulateReport* report, DiagnosticList& diagnostics);

}  // namespace storey::sim
